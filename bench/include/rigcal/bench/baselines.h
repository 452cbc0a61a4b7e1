// Solver baselines for `rigcal bench --suite solver` (docs/benchmarks.md "Solver"), written from
// the published descriptions in BALM2 (sections III-F and VI) so that rigcal's joint iteration
// can be timed against them on exactly the same associations and start:
//  - per-point: the same eigenvalue cost c = N sum_l lambda_l(A) (eq. 16, 22), but J and H found
//    by the chain rule through every point of the feature (BALM, BALM2 section III-F): O(N) for J
//    and O(N^2) for H per feature, against rigcal's O(V^2) from the cluster coordinates;
//  - 4-point (mlcc-style): the per-point baseline on each (keyframe, lidar, feature) reduced to 4
//    averaged points.
// The baselines keep raw points per observation; rigcal itself only ever sees their clusters.
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

#include "rigcal/core/observations.h"
#include "rigcal/core/rig.h"
#include "rigcal/core/solver.h"

namespace rigcal::bench {

/// The points of one feature seen in one (keyframe, lidar) scan, in that lidar's frame [m].
struct PointObservation {
  int keyframe = 0;
  int lidar = 0;
  Eigen::Matrix3Xd points_L;
};

struct PointFeature {
  FeatureKind kind = FeatureKind::kPlane;
  std::vector<PointObservation> observations;  ///< sorted by (keyframe, lidar), non-empty
};

using PointFeatures = std::vector<PointFeature>;

/// Cost, gradient and dense Hessian of one feature w.r.t. left perturbations of its V poses.
struct DenseFeatureDerivatives {
  double cost = 0.0;   ///< N sum_l lambda_l [m^2]
  Eigen::VectorXd J;   ///< 6V
  Eigen::MatrixXd H;   ///< 6V x 6V
};

/// Eigenvalue cost of a feature from all its world points (each block one observation) [m^2].
double perPointFeatureCost(FeatureKind kind, const std::vector<Eigen::Matrix3Xd>& world_points);

/// The per-point (BALM) derivatives: d lambda / d p_i and d^2 lambda / d p_i d p_j for every
/// point pair, chained to the left perturbation of the pose that observed each point.
/// Must equal featureDerivatives() of the same points' clusters (tests/unit/test_bench_baselines).
DenseFeatureDerivatives perPointFeatureDerivatives(FeatureKind kind,
                                                   const std::vector<Eigen::Matrix3Xd>& world_points);

/// Each observation reduced to `groups` averaged points (mlcc-style; groups = 4 or 1): the points
/// are split into quadrants about their mean along the two main in-cluster axes, each quadrant
/// replaced by its mean (empty quadrants dropped).
PointFeatures reduceToAveragedPoints(const PointFeatures& features, int groups = 4);

/// The cluster coordinates of the same observations (what rigcal optimises over).
Features clusterFeatures(const PointFeatures& features);

/// Total points in the features.
double countPoints(const PointFeatures& features);

/// The rig problem of rigcal (same parameter layout as RigProblem with every block free, no
/// robust weights), linearised with the per-point derivatives.
class PerPointRigProblem {
 public:
  PerPointRigProblem(const PointFeatures& features, int num_keyframes, int num_lidars,
                     int gauge_keyframe = 0, int num_threads = 1);
  int numParameters() const { return 6 * num_blocks_; }
  double cost(const RigState& state) const;
  void linearize(const RigState& state, double* cost, Eigen::VectorXd* J, Eigen::MatrixXd* H) const;
  RigState plus(const RigState& state, const Eigen::VectorXd& dx) const;

 private:
  std::vector<Eigen::Matrix3Xd> worldPoints(const RigState& state, int feature) const;

  const PointFeatures& features_;
  int num_keyframes_;
  int num_lidars_;
  int num_threads_;
  std::vector<int> pose_block_;
  std::vector<int> ext_block_;
  int num_blocks_ = 0;
};

class PerPointObjective : public LmObjective {
 public:
  PerPointObjective(const PerPointRigProblem& problem, RigState initial)
      : problem_(problem), state_(std::move(initial)) {}
  int numParameters() const override { return problem_.numParameters(); }
  void linearize(double* cost, Eigen::VectorXd* J, Eigen::MatrixXd* H) override {
    problem_.linearize(state_, cost, J, H);
  }
  double costAfter(const Eigen::VectorXd& dx) override { return problem_.cost(problem_.plus(state_, dx)); }
  void accept(const Eigen::VectorXd& dx) override { state_ = problem_.plus(state_, dx); }
  const RigState& state() const { return state_; }

 private:
  const PerPointRigProblem& problem_;
  RigState state_;
};

/// A synthetic rig with planes and the raw points of every observation (ground truth known).
struct BenchSceneSpec {
  int keyframes = 12;
  int lidars = 4;
  int planes = 100;
  int points_per_cluster = 20;      ///< points per (keyframe, lidar, plane) [-]
  double noise_m = 0.02;            ///< isotropic point noise sigma [m]
  double observe_probability = 0.5; ///< chance that a (keyframe, lidar) sees a plane [-]
  double patch_half_size_m = 1.0;   ///< half side of each square plane patch [m]
  double start_pose_deg = 0.5, start_pose_m = 0.05;  ///< start perturbation of the poses
  double start_ext_deg = 2.0, start_ext_m = 0.05;    ///< start perturbation of the extrinsics
  unsigned seed = 1;
};

struct BenchScene {
  RigState truth;
  RigState start;
  PointFeatures features;
};

BenchScene makeBenchScene(const BenchSceneSpec& spec);

/// Largest rotation [deg] and translation [m] error of the non-base extrinsics against the truth.
struct ExtrinsicErrors {
  std::vector<double> deg, m;  ///< per lidar (0 for the base)
  double max_deg = 0.0, max_m = 0.0;
};
ExtrinsicErrors extrinsicErrors(const RigState& estimate, const RigState& truth);

/// One method's run of the solver suite.
struct MethodRun {
  std::string name;            ///< "rigcal", "per_point", "4point"
  LmResult lm;
  double points = 0.0;         ///< points the method enumerates per iteration (rigcal: clusters' N)
  double mean_iteration_s = 0.0;     ///< wall time per LM iteration (solver's clock) [s]
  double total_s = 0.0;              ///< wall time of the solve [s]
  double total_cpu_s = 0.0;          ///< thread CPU time of the solve [s]
  double cpu_per_iteration_s = 0.0;  ///< total_cpu_s / iterations [s]
  ExtrinsicErrors errors;
};

/// One joint iteration timed pair by pair: rigcal and the baseline alternately at the start state
/// (linearise + damped solve + one cost evaluation), repeated; medians of thread CPU time [s].
struct PairTiming {
  std::string baseline;
  int repeats = 0;
  double rigcal_median_s = 0.0;
  double baseline_median_s = 0.0;
  double speedup = 0.0;        ///< baseline_median_s / rigcal_median_s
};

/// CPU time of one feature's J/H against points per feature N (BALM2 Fig. 9 g-i, first panel).
struct ScalingPoint {
  int points_per_feature = 0;
  int clusters = 0;
  double rigcal_s = 0.0;
  double per_point_s = -1.0;   ///< -1 when skipped (too slow for the budget)
};

/// Time of one joint iteration (linearise + damped solve + one cost) of each method on a
/// synthetic scene of the given size (BALM2 Fig. 9 h, i). -1: skipped (over the budget).
struct SizeScalingPoint {
  int keyframes = 0;
  int planes = 0;                ///< planes generated [-]
  int features = 0;              ///< of them seen by >= 2 scans [-]
  double points = 0.0;           ///< raw points [-]
  int parameters = 0;
  double rigcal_s = -1.0, per_point_s = -1.0, four_point_s = -1.0, plane_adjustment_s = -1.0;  ///< CPU [s]
};

struct SolverSuiteSettings {
  BenchSceneSpec scene;                 ///< the synthetic scene (when sample_config is empty)
  /// The sample sweep as the scene instead (bench_solver.h makeSampleScene): config and truth.
  std::string sample_config, sample_ground_truth;
  int sample_association_round = 0;     ///< voxel schedule round of the one association [-]
  int num_threads = 1;                  ///< reading + association only; every solve is 1 thread
  LmSettings lm;
  int pair_repeats = 5;                 ///< alternating timings per pair [-]
  bool plane_adjustment = true;         ///< run the Ceres plane-adjustment baseline
  /// The per-point baseline's full solve is skipped when sum over features of N_f^2 (its O(N^2)
  /// Hessian work per iteration) exceeds this; its pair timing still runs [-].
  double per_point_solve_max_pairs = 2e9;
  std::vector<int> scaling_points = {10, 100, 1000, 10000};
  int scaling_clusters = 8;             ///< V of the scaling feature [-]
  int scaling_max_per_point = 10000;    ///< largest N the per-point baseline is timed at [-]
  std::vector<int> scaling_keyframes = {10, 20, 40, 80, 160};  ///< at scaling_size_scene's planes
  std::vector<int> scaling_planes = {10, 20, 40, 80, 160, 320, 640};  ///< at its keyframes
  BenchSceneSpec scaling_size_scene;    ///< base scene of the keyframe / feature scaling
  double scaling_max_pairs = 1e8;       ///< per-point / 4-point timed only below this sum N_f^2 [-]
  double scaling_max_plane_points = 1e6;  ///< plane adjustment timed only below this many points [-]
};

struct SolverSuiteResult {
  std::string scene_name;               ///< "synthetic" or "sample_sweep"
  BenchSceneSpec scene;                 ///< the synthetic spec (keyframes, lidars set for both)
  int parameters = 0;
  int features = 0;
  double points = 0.0;                  ///< raw associated points [-]
  double sum_sq_points = 0.0;           ///< sum over features of N_f^2 [-]
  std::vector<std::string> lidar_names; ///< sample sweep: base first
  double start_max_error_deg = 0.0, start_max_error_m = 0.0;
  double scene_build_s = 0.0;           ///< read + association (sample) or generation [s]
  std::vector<MethodRun> methods;       ///< rigcal, per_point (unless skipped), 4point, plane_adjustment
  std::vector<std::string> skipped;     ///< what was not run and why
  std::vector<PairTiming> pairs;        ///< per_point, 4point, plane_adjustment
  std::vector<ScalingPoint> scaling;
  std::vector<SizeScalingPoint> scaling_keyframes, scaling_planes;
  double total_s = 0.0;
};

/// sum over features of N_f^2: the per-point Hessian's work per iteration up to a constant [-].
double sumSquaredPoints(const PointFeatures& features);

SolverSuiteResult runSolverSuite(const SolverSuiteSettings& settings);

}  // namespace rigcal::bench
