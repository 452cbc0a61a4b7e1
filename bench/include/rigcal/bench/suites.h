// The non-solver suites of `rigcal bench` (docs/benchmarks-suites.md): association, registration
// and pipeline, each against what a user would pick instead, timed pair by pair in one process.
//
//  - association: rigcal's voxel association vs a PCL k-d tree build + k-NN plane fit over the
//    same world points (what a point-to-plane ICP / LOAM-style calibrator does per iteration);
//  - registration: the closed-form solvers (FS3R, SVD/Umeyama, Cayley) on known correspondences,
//    and rigcal's ICP (point-to-point FS3R, point-to-plane) vs PCL GICP on pairs of sample scans;
//  - pipeline: calibrate()'s per-stage breakdown on sample_data, and the ICP-based calibration
//    baseline (GICP of every non-base scan to the base map, alternating with base pose
//    refinement against the map of all lidars) from the same start, errors against the truth.
//
// Times are medians of repeats that alternate the two methods of a pair; CPU time is the
// process's (every method here runs on one thread, so it equals thread time) and wall time is
// reported beside it (the machine is shared, CPU time is the fairer of the two).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "rigcal/core/se3.h"
#include "rigcal/search/gicp.h"
#include "rigcal/pipeline/capture.h"
#include "rigcal/pipeline/icp.h"

namespace rigcal::bench {

/// CPU and wall time of one measured span [s].
struct Timing {
  double cpu_s = 0.0;   ///< process CPU time [s]
  double wall_s = 0.0;  ///< steady-clock time [s]
};

/// Rotation [deg] and translation [m] distance of two transforms (|Log(A^-1 B)| split).
struct PoseError {
  double deg = 0.0;
  double m = 0.0;
};
PoseError poseError(const SE3& estimate, const SE3& truth);

// ---------------------------------------------------------------------------------------------
// association

struct AssociationSuiteSettings {
  int sample_stops = 24;      ///< stops of the sample sweep regenerated in-process (sample_data/README.md) [-]
  int synthetic_stops = 12;   ///< stops of the synthetic outdoor sweep [-]
  int repeats = 3;            ///< alternating timings per pair [-]
  int knn = 5;                ///< neighbours of the k-d tree baseline's plane fit [points]
  /// A neighbourhood is a plane when lambda_min / lambda_mid of its scatter is below this
  /// (rigcal's voxel plane test uses the same ratio on voxels) [-].
  double knn_planarity = 0.1;
};

struct AssociationCase {
  std::string name;            ///< "sample sweep" / "synthetic outdoor"
  int scans = 0;
  std::size_t points = 0;      ///< world points given to both methods
  Timing voxel;                ///< median of the repeats
  Timing kdtree;
  double ratio_cpu = 0.0;      ///< kdtree.cpu_s / voxel.cpu_s (> 1: rigcal faster)
  double ratio_wall = 0.0;
  int voxel_features = 0;
  std::size_t voxel_points_used = 0;
  double voxel_purity = -1.0;  ///< share of clustered points on their feature's majority plane (-1: no labels)
  std::size_t kdtree_planar = 0;  ///< points whose k-NN neighbourhood passed the plane test
  double kdtree_purity = -1.0; ///< share of planar neighbourhoods' points on the query point's plane (-1: no labels)
};

struct AssociationSuiteResult {
  std::vector<AssociationCase> cases;
  double total_s = 0.0;        ///< wall time of the suite [s]
};

AssociationSuiteResult runAssociationSuite(const AssociationSuiteSettings& settings);

// ---------------------------------------------------------------------------------------------
// registration

struct RegistrationSuiteSettings {
  int sample_stops = 24;          ///< stops of the regenerated sample sweep [-]
  int pairs_per_kind = 4;         ///< scan pairs of each kind (consecutive stops, lidar-to-base) [-]
  double start_error_deg = 3.0;   ///< start = truth perturbed by exactly this rotation [deg]
  double start_error_m = 0.1;     ///< ... and this translation, random directions [m]
  double voxel_m = 0.1;           ///< both scans of a pair downsampled on this grid for every method [m]
  int repeats = 3;                ///< alternating timings per pair [-]
  std::vector<int> solver_points = {100, 1000, 10000, 100000};  ///< correspondence counts of the solver table
  IcpSettings icp;                ///< rigcal ICP (method overwritten per run)
  GicpSettings gicp;
  unsigned seed = 9;
};

struct RegistrationMethodRun {
  std::string method;           ///< "icp_point_to_point_fs3r", "icp_point_to_plane", "pcl_gicp"
  Timing time;                  ///< median over repeats
  PoseError error;
  int iterations = 0;
  std::string status;
};

struct RegistrationPair {
  std::string name;             ///< e.g. "top 3->4" or "left->top @3"
  std::size_t source_points = 0, target_points = 0;
  PoseError start;
  std::vector<RegistrationMethodRun> methods;
};

struct SolverRun {
  std::string solver;           ///< "fs3r", "svd_umeyama", "cayley"
  int points = 0;
  double median_s = 0.0;        ///< CPU time of cross-covariance + solve [s]
  PoseError error;              ///< against the generating transform (noise 1 cm)
};

struct RegistrationSuiteResult {
  std::vector<SolverRun> solvers;
  std::vector<RegistrationPair> pairs;
  /// Per method over all pairs: median CPU time and largest error.
  struct Summary {
    std::string method;
    double median_cpu_s = 0.0;
    double max_error_deg = 0.0, max_error_m = 0.0;
    double median_error_deg = 0.0, median_error_m = 0.0;
  };
  std::vector<Summary> summary;
  double total_s = 0.0;
};

RegistrationSuiteResult runRegistrationSuite(const RegistrationSuiteSettings& settings);

// ---------------------------------------------------------------------------------------------
// pipeline: ICP-based calibration baseline

struct IcpCalibrationSettings {
  int max_rounds = 40;              ///< rounds of (extrinsic step, pose step) [-]
  double scan_voxel_m = 0.1;        ///< every scan downsampled on this grid before covariances [m]
  GicpCovarianceSettings covariance;
  GicpSettings gicp;
  /// Converged when no extrinsic and no pose moved more than this in a round [deg] / [m].
  double convergence_deg = 0.005;
  double convergence_m = 0.0005;
};

struct IcpCalibrationRound {
  double max_change_deg = 0.0, max_change_m = 0.0;
  Timing extrinsic_step, pose_step;
};

struct IcpCalibrationResult {
  std::vector<SE3> T_B_L;           ///< per lidar of the capture (base identity)
  std::vector<SE3> T_W_B;           ///< per keyframe
  std::vector<IcpCalibrationRound> rounds;
  bool converged = false;
  int gicp_calls = 0;
  Timing preprocessing;             ///< downsampling + covariances of every scan
  Timing total;
};

/// The ICP-based calibration baseline on a capture, from T_B_L_init and capture.T_W_B:
/// per round (1) each non-base scan (keyframe j, lidar k) registered with GICP to the map of all
/// base scans, T_B_L[k] = mean over j of T_W_B[j]^-1 T_W_L(j, k); (2) each base scan j (but the
/// gauge keyframe 0) registered to the map of every other keyframe's scans of all lidars.
IcpCalibrationResult icpCalibration(const KeyframedCapture& capture, const std::vector<SE3>& T_B_L_init,
                                    const IcpCalibrationSettings& settings);

struct PipelineSuiteSettings {
  std::string sample_dir;           ///< folder with config.yaml, ground_truth.yaml, sweep/
  int stop_stride = 1;              ///< use every n-th stop (quick: fewer keyframes) [-]
  int max_stops = 0;                ///< at most this many stops, 0 = all [-]
  int num_threads = 1;              ///< rigcal calibrate threads (the baseline is single-threaded) [-]
  IcpCalibrationSettings icp;
};

struct PipelineStage {
  std::string name;
  double wall_s = 0.0;
};

struct CalibrationErrors {
  std::vector<std::string> lidars;  ///< non-base lidars
  std::vector<PoseError> initial, final;
  double max_deg = 0.0, max_m = 0.0;
};

struct PipelineSuiteResult {
  int keyframes = 0;
  std::vector<std::string> lidars;
  std::vector<PipelineStage> stages;   ///< rigcal calibrate() breakdown, then writing the outputs
  std::vector<PipelineStage> ba_stages;  ///< each BA stage (its association + solve), inside the above
  Timing rigcal;                       ///< calibrate() as a whole
  Timing outputs;                      ///< writeOutputs() into a temporary folder
  std::string rigcal_status;
  int rigcal_iterations = 0;
  CalibrationErrors rigcal_errors;
  IcpCalibrationResult icp;
  CalibrationErrors icp_errors;
  double total_s = 0.0;
};

/// Throws rigcal::Error when the sample folder cannot be read.
PipelineSuiteResult runPipelineSuite(const PipelineSuiteSettings& settings);

/// One end-to-end run on a real sweep: reading the capture (io::loadCapture) and calibrate().
struct RealSweepRun {
  std::string name;                    ///< "config start" or "auto"
  std::vector<PipelineStage> stages;   ///< "read", then calibrate()'s runtime entries (parts included)
  Timing time;                         ///< read + calibrate()
  double peak_rss_bytes = -1.0;        ///< the process's peak resident memory during the run [bytes]; -1 unknown
  std::string status;
  int keyframes = 0;
  std::vector<std::string> lidars;     ///< non-base lidars
  std::vector<SE3> T_B_L;              ///< their results
};

/// Each run of a real sweep is repeated this many times, config start and auto alternating.
inline constexpr int kRealSweepRepetitions = 2;

/// A real sweep (a folder with config.yaml) calibrated in one process: from the config's initial
/// extrinsics, and with every non-base lidar's `initial_extrinsic: auto` (everything else, poses
/// included, as the config says), kRealSweepRepetitions times each, alternating, so that a drift
/// of the machine's speed over the minutes reaches both. Each run is its repetition with the least
/// CPU, the least disturbed by other load. The auto run's time against the config start's is the
/// cost of the automatic initial guess on real data.
struct RealSweepResult {
  std::string dir;
  int repetitions = 0;
  RealSweepRun from_config, from_auto;
  std::vector<PoseError> auto_vs_config;  ///< per non-base lidar: the auto result from the config's
  double cpu_ratio = 0.0;                 ///< from_auto.time.cpu_s / from_config.time.cpu_s [-]
};

/// Throws rigcal::Error when the folder's config cannot be read; `num_threads` as calibrate's.
RealSweepResult runRealSweep(const std::string& dir, int num_threads);

/// The real sweep of the pipeline suite: $RIGCAL_REAL_SWEEP, else ../shared/data/mlcc-scene2
/// beside the source tree of the running binary (build/bin/rigcal); "" when none has a config.yaml.
std::string findRealSweep();

/// sample_data: $RIGCAL_SAMPLE_DATA, else ./sample_data, else <dir of the running binary>/../../
/// sample_data (build/bin/rigcal in the source tree); "" when none has a config.yaml.
std::string findSampleData();

}  // namespace rigcal::bench
