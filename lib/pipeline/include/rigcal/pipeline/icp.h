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
#include "rigcal/core/settings/icp_settings.h"

namespace rigcal {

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
