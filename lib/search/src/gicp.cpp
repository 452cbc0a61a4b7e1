// GCC 12 reports a false -Warray-bounds in Eigen's umeyama (an SSE load of a Vector3f),
// instantiated here through PCL's registration headers. The warning is located in the SSE header
// that Eigen/Core pulls in, so it is switched off before the first include of this file.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Warray-bounds"
#endif

#include "rigcal/search/gicp.h"

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/gicp.h>
#include <pcl/search/kdtree.h>

#include <Eigen/SVD>

#include <algorithm>
#include <cmath>

#include "rigcal/core/error.h"
#include "rigcal/core/settings/settings_check.h"
#include "rigcal/search/nearest_neighbors.h"

namespace rigcal {

namespace {

using Point = pcl::PointXYZ;
using Cloud = pcl::PointCloud<Point>;
using PclGicp = pcl::GeneralizedIterativeClosestPoint<Point, Point>;
using MatricesVector = PclGicp::MatricesVector;
using Tree = pcl::search::KdTree<Point>;

/// PCL keeps the outer iteration count protected; this exposes it.
class CountingGicp : public PclGicp {
 public:
  int iterations() const { return nr_iterations_; }
};

Cloud::Ptr toCloud(const Eigen::Matrix3Xf& points) {
  Cloud::Ptr c(new Cloud);
  c->reserve(static_cast<std::size_t>(points.cols()));
  for (Eigen::Index i = 0; i < points.cols(); ++i) c->push_back(Point(points(0, i), points(1, i), points(2, i)));
  return c;
}

std::shared_ptr<MatricesVector> toMatrices(const std::vector<Eigen::Matrix3d>& covariances) {
  auto m = std::make_shared<MatricesVector>(covariances.begin(), covariances.end());
  return m;
}

void configure(PclGicp* g, const GicpSettings& s) {
  g->setMaximumIterations(s.max_iterations);
  g->setMaximumOptimizerIterations(s.max_optimizer_iterations);
  g->setMaxCorrespondenceDistance(s.max_correspondence_distance_m);
  g->setTransformationEpsilon(s.transformation_epsilon);
  g->setRotationEpsilon(s.rotation_epsilon);
}

GicpResult run(CountingGicp* g, const SE3& init, const GicpSettings& s) {
  Cloud aligned;
  g->align(aligned, init.matrix().cast<float>());
  GicpResult r;
  r.iterations = g->iterations();
  const Eigen::Matrix4d T = g->getFinalTransformation().cast<double>();
  if (!T.allFinite() || r.iterations == 0) {
    r.status = GicpStatus::kFailed;
    return r;
  }
  // Re-orthonormalise the float result.
  Eigen::JacobiSVD<Mat3> svd(T.topLeftCorner<3, 3>(), Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 R = svd.matrixU() * svd.matrixV().transpose();
  if (R.determinant() < 0.0) {
    Mat3 U = svd.matrixU();
    U.col(2) *= -1.0;
    R = U * svd.matrixV().transpose();
  }
  r.T_target_source = makeSE3(R, T.topRightCorner<3, 1>());
  r.status = r.iterations >= s.max_iterations ? GicpStatus::kMaxIterations : GicpStatus::kConverged;
  r.fitness_m2 = g->getFitnessScore(s.max_correspondence_distance_m * s.max_correspondence_distance_m);
  return r;
}

// Settings out of range are a caller's error, refused before PCL sees them.
template <typename S>
void requireValid(const S& settings) {
  if (std::string why; !settings.isValid(&why)) throw Error(ErrorKind::kUsage, "invalid settings: " + why);
}

}  // namespace

const char* toString(GicpStatus status) {
  switch (status) {
    case GicpStatus::kConverged: return "converged";
    case GicpStatus::kMaxIterations: return "max_iterations";
    case GicpStatus::kTooFewPoints: return "too_few_points";
    case GicpStatus::kFailed: return "failed";
  }
  return "unknown";
}

bool GicpCovarianceSettings::isValid(std::string* why) const {
  return detail::SettingsCheck(why)
      .require(neighbors >= 1, "neighbors", ">= 1", neighbors)
      .require(epsilon > 0.0 && std::isfinite(epsilon), "epsilon", "> 0", epsilon)
      .ok();
}

bool GicpSettings::isValid(std::string* why) const {
  const auto non_negative = [](double v) { return v >= 0.0 && std::isfinite(v); };
  return detail::SettingsCheck(why)
      .require(max_iterations >= 1, "max_iterations", ">= 1", max_iterations)
      .require(max_optimizer_iterations >= 1, "max_optimizer_iterations", ">= 1", max_optimizer_iterations)
      .require(max_correspondence_distance_m > 0.0 && std::isfinite(max_correspondence_distance_m),
               "max_correspondence_distance_m", "> 0", max_correspondence_distance_m)
      .require(non_negative(transformation_epsilon), "transformation_epsilon", ">= 0", transformation_epsilon)
      .require(non_negative(rotation_epsilon), "rotation_epsilon", ">= 0", rotation_epsilon)
      .ok();
}

GicpCloud gicpCloud(const Eigen::Matrix3Xf& points, const GicpCovarianceSettings& settings) {
  requireValid(settings);
  GicpCloud out;
  out.points = points;
  const Eigen::Index n = points.cols();
  out.covariances.assign(static_cast<std::size_t>(n), Mat3::Identity());
  const int k = std::max(settings.neighbors, 3);
  if (n < k + 1) return out;
  const NearestNeighbors tree(points);
  for (Eigen::Index i = 0; i < n; ++i) {
    const std::vector<Neighbor> nn = tree.knn(points.col(i).cast<double>(), k);
    Vec3 mean = Vec3::Zero();
    Mat3 S = Mat3::Zero();
    for (const Neighbor& q : nn) {
      const Vec3 p = points.col(q.index).cast<double>();
      mean += p;
      S += p * p.transpose();
    }
    const double m = static_cast<double>(nn.size());
    mean /= m;
    const Mat3 C = S / m - mean * mean.transpose();
    // GICP section III-B (plane-to-plane): keep the eigenvectors, replace the singular values by
    // (1, 1, epsilon) so that each point is a small plane patch.
    Eigen::JacobiSVD<Mat3> svd(C, Eigen::ComputeFullU);
    const Mat3 U = svd.matrixU();
    out.covariances[static_cast<std::size_t>(i)] =
        U * Vec3(1.0, 1.0, settings.epsilon).asDiagonal() * U.transpose();
  }
  return out;
}

GicpCloud transformed(const GicpCloud& cloud, const SE3& T) {
  GicpCloud out;
  const Eigen::Isometry3f Tf = T.cast<float>();
  out.points = Tf * cloud.points;
  const Mat3 R = T.linear();
  out.covariances.reserve(cloud.covariances.size());
  for (const Mat3& C : cloud.covariances) out.covariances.push_back(R * C * R.transpose());
  return out;
}

void append(GicpCloud* a, const GicpCloud& b) {
  const Eigen::Index n = a->points.cols();
  a->points.conservativeResize(3, n + b.points.cols());
  a->points.rightCols(b.points.cols()) = b.points;
  a->covariances.insert(a->covariances.end(), b.covariances.begin(), b.covariances.end());
}

struct GicpTarget::Impl {
  Cloud::Ptr cloud;
  Tree::Ptr tree{new Tree};
  std::shared_ptr<MatricesVector> covariances;
};

GicpTarget::GicpTarget(GicpCloud cloud) : impl_(std::make_unique<Impl>()) {
  impl_->cloud = toCloud(cloud.points);
  impl_->covariances = toMatrices(cloud.covariances);
  if (!impl_->cloud->empty()) impl_->tree->setInputCloud(impl_->cloud);
}
GicpTarget::~GicpTarget() = default;
GicpTarget::GicpTarget(GicpTarget&&) noexcept = default;
GicpTarget& GicpTarget::operator=(GicpTarget&&) noexcept = default;

std::size_t GicpTarget::size() const { return impl_->cloud->size(); }

GicpResult GicpTarget::align(const GicpCloud& source, const SE3& T_target_source_init,
                             const GicpSettings& settings) const {
  requireValid(settings);
  GicpResult r;
  if (source.size() < 4 || impl_->cloud->size() < 4 || source.covariances.size() != source.size()) {
    r.status = GicpStatus::kTooFewPoints;
    return r;
  }
  CountingGicp g;
  configure(&g, settings);
  g.setInputTarget(impl_->cloud);
  g.setSearchMethodTarget(impl_->tree, true);  // built once in the constructor
  g.setTargetCovariances(impl_->covariances);
  g.setInputSource(toCloud(source.points));
  g.setSearchMethodSource(Tree::Ptr(new Tree), true);  // source covariances are given: no source tree
  g.setSourceCovariances(toMatrices(source.covariances));
  return run(&g, T_target_source_init, settings);
}

GicpResult gicp(const Eigen::Matrix3Xf& source, const Eigen::Matrix3Xf& target, const SE3& T_target_source_init,
                const GicpSettings& settings, const GicpCovarianceSettings& covariance) {
  requireValid(settings);
  requireValid(covariance);
  GicpResult r;
  const auto k = static_cast<Eigen::Index>(std::max(covariance.neighbors, 3));
  if (source.cols() <= k || target.cols() <= k) {
    r.status = GicpStatus::kTooFewPoints;
    return r;
  }
  CountingGicp g;
  configure(&g, settings);
  g.setCorrespondenceRandomness(static_cast<int>(k));
  g.setInputTarget(toCloud(target));
  g.setInputSource(toCloud(source));
  return run(&g, T_target_source_init, settings);
}

}  // namespace rigcal
