// Generalized ICP (Segal, Haehnel, Thrun, RSS 2009) through PCL's GeneralizedIterativeClosestPoint,
// as the pairwise-registration baseline of `rigcal bench` (docs/benchmarks-suites.md). PCL stays in
// gicp.cpp: this header has Eigen and std types only.
//
// Each point carries the plane-regularised covariance of its k nearest neighbours (GICP eq. 2 with
// the "plane-to-plane" choice of section III-B: singular values replaced by (1, 1, epsilon)), the
// same construction PCL uses internally. Computing them once per cloud (gicpCloud) and rotating
// them with the cloud (transformed) lets a map merged from many scans be re-used without PCL
// recomputing neighbourhoods over the whole map on every call.
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "rigcal/core/se3.h"

namespace rigcal {

/// Points [m] and their GICP covariances [m^2, regularised, unit-less scale] in the same frame.
struct GicpCloud {
  Eigen::Matrix3Xf points;
  std::vector<Eigen::Matrix3d> covariances;  ///< one per column of points
  std::size_t size() const { return static_cast<std::size_t>(points.cols()); }
};

struct GicpCovarianceSettings {
  int neighbors = 20;       ///< k of the neighbourhood covariance (PCL's CorrespondenceRandomness) [points]
  double epsilon = 1e-3;    ///< smallest singular value after regularisation (PCL's gicp_epsilon) [-]
  /// True when neighbors >= 1 and epsilon > 0 (finite); else false with the field and the value in *why.
  bool isValid(std::string* why = nullptr) const;
};

/// Covariances of every point from its k nearest neighbours in the same cloud (k-d tree). Clouds
/// smaller than k + 1 points get isotropic covariances. gicpCloud, GicpTarget::align and gicp
/// throw rigcal::Error (kUsage, "invalid settings: ...") when their settings are not valid.
GicpCloud gicpCloud(const Eigen::Matrix3Xf& points, const GicpCovarianceSettings& settings = {});

/// The cloud in another frame: points T p, covariances R C R^T.
GicpCloud transformed(const GicpCloud& cloud, const SE3& T);

/// Appends b to a (same frame).
void append(GicpCloud* a, const GicpCloud& b);

struct GicpSettings {
  int max_iterations = 30;                    ///< outer iterations (correspondence updates) [-]
  int max_optimizer_iterations = 20;          ///< BFGS iterations per outer iteration [-]
  double max_correspondence_distance_m = 1.0; ///< correspondence gate [m]
  double transformation_epsilon = 5e-4;       ///< stop when the translation update is below [m]
  double rotation_epsilon = 2e-3;             ///< ... and the rotation update below [rad, as 1 - cos]
  /// True when both iteration limits are >= 1, the gate is > 0 and the epsilons are >= 0 (all
  /// finite); else false with the field and the value in *why.
  bool isValid(std::string* why = nullptr) const;
};

enum class GicpStatus { kConverged, kMaxIterations, kTooFewPoints, kFailed };
const char* toString(GicpStatus status);

struct GicpResult {
  SE3 T_target_source = SE3::Identity();
  GicpStatus status = GicpStatus::kFailed;
  int iterations = 0;       ///< outer iterations used
  double fitness_m2 = 0.0;  ///< mean squared distance of gated nearest neighbours (PCL's fitness score) [m^2]
  bool ok() const { return status == GicpStatus::kConverged || status == GicpStatus::kMaxIterations; }
};

/// The target side built once (k-d tree, covariances) and registered against many times. align()
/// is const and may run concurrently from several threads.
class GicpTarget {
 public:
  explicit GicpTarget(GicpCloud cloud);
  ~GicpTarget();
  GicpTarget(GicpTarget&&) noexcept;
  GicpTarget& operator=(GicpTarget&&) noexcept;
  GicpTarget(const GicpTarget&) = delete;
  GicpTarget& operator=(const GicpTarget&) = delete;

  std::size_t size() const;
  /// Registers source (with its covariances) onto the target from T_target_source_init.
  GicpResult align(const GicpCloud& source, const SE3& T_target_source_init, const GicpSettings& settings = {}) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Plain PCL GICP on two point sets, PCL computing every covariance itself (what a user of PCL
/// writes): setInputSource / setInputTarget / align.
GicpResult gicp(const Eigen::Matrix3Xf& source, const Eigen::Matrix3Xf& target, const SE3& T_target_source_init,
                const GicpSettings& settings = {}, const GicpCovarianceSettings& covariance = {});

}  // namespace rigcal
