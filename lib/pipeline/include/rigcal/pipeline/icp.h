// Pairwise ICP on the core solvers: point-to-point with FS3R (weighted, closed form per
// iteration) or point-to-plane (Gauss-Newton on the [+] tangent), over a k-d tree of the target,
// with robust rejection: a correspondence distance gate plus Huber re-weighting or trimming.
//
// Frames: T_target_source maps source points into the target frame (DESIGN.md). Units: metres,
// radians.
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "rigcal/core/se3.h"

namespace rigcal {

enum class IcpMethod {
  kPointToPointFs3r,  ///< minimise sum w |q - T p|^2; each iteration solved by FS3R
  kPointToPlane,      ///< minimise sum w (n_q^T (T p - q))^2; target normals by PCA
};

enum class IcpRobustKernel {
  kNone,     ///< every gated correspondence weight 1
  kHuber,    ///< w = min(1, huber_delta_m / |r|)
  kTrimmed,  ///< keep the trimmed_fraction with the smallest residuals, weight 1
};

struct IcpSettings {
  IcpMethod method = IcpMethod::kPointToPointFs3r;
  IcpRobustKernel kernel = IcpRobustKernel::kHuber;
  int max_iterations = 60;                       ///< [iterations]
  double max_correspondence_distance_m = 1.0;    ///< gate on |q - T p| [m]
  /// Per iteration the gate shrinks to max(min_correspondence_distance_m, gate_rmse_factor *
  /// rmse of the previous iteration) (0 disables the shrinking) [-].
  double gate_rmse_factor = 0.0;
  double min_correspondence_distance_m = 0.0;    ///< lower bound of the shrinking gate [m]
  double huber_delta_m = 0.05;                   ///< Huber threshold on |r| [m]
  double trimmed_fraction = 0.9;                 ///< kept share for kTrimmed [-]
  int normal_neighbors = 12;                     ///< k of the target normal PCA [points]
  double source_voxel_m = 0.0;                   ///< source voxel-grid downsampling, 0 = off [m]
  double convergence_rotation_rad = 1e-7;        ///< stop when an update rotates less [rad]
  double convergence_translation_m = 1e-7;       ///< ... and translates less [m]
  std::size_t min_correspondences = 10;          ///< fewer is status kTooFewCorrespondences
};

enum class IcpStatus {
  kConverged,
  kMaxIterations,           ///< ran out of iterations; the result is the last estimate
  kTooFewCorrespondences,
  kSolverFailure,           ///< the per-iteration solve was degenerate or non-finite
  kInvalidInput,
};
const char* toString(IcpStatus status);

struct IcpResult {
  SE3 T_target_source = SE3::Identity();
  bool converged = false;
  int iterations = 0;
  std::size_t inliers = 0;        ///< gated correspondences of the last iteration
  double rmse_m = 0.0;            ///< RMS residual of the inliers (point or plane distance) [m]
  IcpStatus status = IcpStatus::kInvalidInput;
  std::string message;
};

/// The target side, built once and reusable across many ICP calls: k-d tree and (for
/// point-to-plane) normals.
class IcpTarget {
 public:
  IcpTarget(const Eigen::Matrix3Xf& points, bool with_normals, int normal_neighbors = 12);
  ~IcpTarget();
  IcpTarget(IcpTarget&&) noexcept;
  IcpTarget& operator=(IcpTarget&&) noexcept;

  std::size_t size() const;
  bool hasNormals() const;
  struct Impl;
  const Impl& impl() const { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

IcpResult icp(const Eigen::Matrix3Xf& source, const IcpTarget& target, const SE3& T_target_source_init,
              const IcpSettings& settings = {});
IcpResult icp(const Eigen::Matrix3Xf& source, const Eigen::Matrix3Xf& target,
              const SE3& T_target_source_init, const IcpSettings& settings = {});

/// Voxel-grid downsampling: the centroid of the points of each occupied voxel, in voxel order
/// (deterministic) [m].
Eigen::Matrix3Xf voxelDownsample(const Eigen::Matrix3Xf& points, double voxel_m);

}  // namespace rigcal
