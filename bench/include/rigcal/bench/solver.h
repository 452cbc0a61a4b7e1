// The solver suite's sample-sweep scene and the Ceres plane-adjustment baseline
// (docs/benchmarks.md "Solver"). No Ceres types here: the plane adjustment is behind a pimpl.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "rigcal/bench/baselines.h"

namespace rigcal::bench {

/// The sample sweep (sample_data/) as the bench scene: read with io::loadCapture and keyframeCapture, associated once with
/// the voxel associator at the start state (the config's initial extrinsics and the capture's
/// initial trajectory), with the point indices of every (feature, keyframe, lidar) kept so that
/// every method sees exactly the associated points.
struct SampleSceneSettings {
  std::string config_path;        ///< e.g. sample_data/config.yaml
  std::string ground_truth_path;  ///< e.g. sample_data/ground_truth.yaml (true extrinsics)
  int association_round = 0;      ///< round of the voxel schedule used (0: the coarse 2 m round) [-]
  int num_threads = 1;            ///< reading and association only (solves are single-threaded) [-]
};

struct SampleSceneInfo {
  int keyframes = 0;
  int lidars = 0;
  std::vector<std::string> lidar_names;  ///< base first
  std::vector<double> noise_sigma_m;     ///< per lidar, from the config (range sigma) [m]
  std::string trajectory_source;         ///< keyframeCapture's initial trajectory
  double points_read = 0.0;              ///< valid points in the capture [-]
  double read_s = 0.0, associate_s = 0.0;  ///< wall time [s]
  double start_max_error_deg = 0.0, start_max_error_m = 0.0;  ///< of the start extrinsics
};

/// Builds the scene. truth.T_B_L is from the ground truth (by lidar name, base first); truth.T_W_B
/// is the start trajectory (only extrinsic errors are scored). Throws rigcal::Error.
BenchScene makeSampleScene(const SampleSceneSettings& settings, SampleSceneInfo* info = nullptr);

/// Plane adjustment (the formulation BALM2 compares against): every feature's plane (unit normal
/// n on a sphere manifold, offset d) is an unknown, every point gives the residual
/// r = n . (T_W_B(j) T_B_Lk p_L) + d, poses and extrinsics are quaternion x translation product
/// manifolds, solved by Ceres LM with SPARSE_SCHUR eliminating the planes.
struct PlaneAdjustmentSettings {
  int max_iterations = 30;             ///< Ceres iterations (successful or not) [-]
  double function_tolerance = 1e-8;    ///< stop when |d cost| / cost < this [-] (rigcal: same)
  double parameter_tolerance = 1e-8;   ///< stop when |dx| / |x| < this [-]
  double gradient_tolerance = 1e-12;   ///< [-]
  int num_threads = 1;                 ///< Ceres threads [-] (1: same as every other method)
};

class PlaneAdjustment {
 public:
  /// Builds the Ceres problem (planes initialised by a fit to each feature's points at `start`).
  PlaneAdjustment(const PointFeatures& features, const RigState& start, int num_keyframes, int num_lidars,
                  PlaneAdjustmentSettings settings = {});
  ~PlaneAdjustment();
  PlaneAdjustment(const PlaneAdjustment&) = delete;
  PlaneAdjustment& operator=(const PlaneAdjustment&) = delete;

  /// Resets every block to the start and solves; errors against truth. Name "plane_adjustment".
  MethodRun solve(const RigState& truth);
  /// Thread CPU time of one Ceres iteration from the start (Solve with max_num_iterations = 1 on
  /// the prebuilt problem, blocks reset first; includes Ceres' per-solve preprocessing) [s].
  double timeOneIteration();
  int residuals() const;         ///< points [-]
  int parameterBlocks() const;   ///< planes + free poses + free extrinsics [-]

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rigcal::bench
