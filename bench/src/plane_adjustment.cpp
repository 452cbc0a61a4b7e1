// Plane adjustment baseline of the solver suite (bench_solver.h): planes as unknowns, one
// point-to-plane residual per point, Ceres LM with SPARSE_SCHUR.
//
// Why the planes are eliminated (ordering group 0) and not the poses: the plane blocks are many
// (one per feature, 4 ambient / 3 tangent parameters) and never share a residual with each other,
// so their block of the normal equations is block diagonal and inverts block by block; what is
// left, the reduced system over the M-1 free poses and K-1 free extrinsics, is small (6 (M+K-2))
// and dense. Eliminating the poses instead would leave a system over all planes, which is larger
// and (planes sharing poses) dense. This is the points-first ordering of visual BA.
#include <ceres/ceres.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <array>
#include <chrono>
#include <time.h>

#include "rigcal/bench/solver.h"

namespace rigcal::bench {

namespace {

double threadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

using Block7 = std::array<double, 7>;  // [qx qy qz qw tx ty tz] (Eigen quaternion order), m

Block7 toBlock(const SE3& T) {
  const Eigen::Quaterniond q(T.linear());
  return {q.x(), q.y(), q.z(), q.w(), T.translation().x(), T.translation().y(), T.translation().z()};
}

SE3 fromBlock(const Block7& b) {
  const Eigen::Quaterniond q(b[3], b[0], b[1], b[2]);
  return makeSE3(q.normalized().toRotationMatrix(), Vec3(b[4], b[5], b[6]));
}

// All points of one (keyframe, lidar) observation of a feature: r_i = n . (R p_i + t) + d with
// (R, t) = T_W_B(j) T_B_Lk, written as (R^T n) . p_i + (n . t + d) so that each point costs one
// 3-vector dot product of jets.
struct ObservationResidual {
  const Eigen::Matrix3Xd* points_L;
  template <typename T>
  bool operator()(const T* pose, const T* ext, const T* plane, T* r) const {
    using V3 = Eigen::Matrix<T, 3, 1>;
    const Eigen::Map<const Eigen::Quaternion<T>> q_j(pose), q_k(ext);
    const Eigen::Map<const V3> t_j(pose + 4), t_k(ext + 4), n(plane);
    const Eigen::Quaternion<T> q = q_j * q_k;
    const V3 t = q_j * t_k + t_j;
    const V3 a = q.conjugate() * n;
    const T b = n.dot(t) + plane[3];
    const Eigen::Matrix3Xd& P = *points_L;
    for (Eigen::Index i = 0; i < P.cols(); ++i)
      r[i] = a.x() * P(0, i) + a.y() * P(1, i) + a.z() * P(2, i) + b;
    return true;
  }
};

using PoseManifold = ceres::ProductManifold<ceres::EigenQuaternionManifold, ceres::EuclideanManifold<3>>;
// [n, d]: one block, so that the planes form an independent set for the Schur elimination.
using PlaneManifold = ceres::ProductManifold<ceres::SphereManifold<3>, ceres::EuclideanManifold<1>>;

}  // namespace

struct PlaneAdjustment::Impl {
  const PointFeatures& features;
  RigState start;
  int M = 0, K = 0;
  PlaneAdjustmentSettings settings;
  std::vector<Block7> pose, ext;
  std::vector<std::array<double, 4>> plane, plane0;  // [nx ny nz d]
  std::unique_ptr<ceres::Problem> problem;
  int residuals = 0, blocks = 0;

  Impl(const PointFeatures& f, const RigState& s, int m, int k, PlaneAdjustmentSettings st)
      : features(f), start(s), M(m), K(k), settings(st) {}

  void reset() {
    for (int j = 0; j < M; ++j) pose[j] = toBlock(start.T_W_B[j]);
    for (int k = 0; k < K; ++k) ext[k] = toBlock(start.T_B_L[k]);
    plane = plane0;
  }

  void build() {
    pose.resize(M);
    ext.resize(K);
    const std::size_t F = features.size();
    plane0.resize(F);
    // Plane start: the least-squares plane of the feature's points at the start state.
    for (std::size_t i = 0; i < F; ++i) {
      Vec3 sum = Vec3::Zero();
      Mat3 S = Mat3::Zero();
      double N = 0.0;
      for (const auto& o : features[i].observations) {
        const SE3 G = start.T_W_B[o.keyframe] * start.T_B_L[o.lidar];
        const Eigen::Matrix3Xd p = (G.linear() * o.points_L).colwise() + G.translation();
        sum += p.rowwise().sum();
        S.noalias() += p * p.transpose();
        N += static_cast<double>(p.cols());
      }
      const Vec3 mean = sum / N;
      const Eigen::SelfAdjointEigenSolver<Mat3> es(S / N - mean * mean.transpose());
      const Vec3 n = es.eigenvectors().col(0);
      plane0[i] = {n.x(), n.y(), n.z(), -n.dot(mean)};
    }
    reset();

    ceres::Problem::Options po;
    problem = std::make_unique<ceres::Problem>(po);
    auto* pose_manifold = new PoseManifold();
    auto* plane_manifold = new PlaneManifold();
    for (int j = 0; j < M; ++j) problem->AddParameterBlock(pose[j].data(), 7, pose_manifold);
    for (int k = 0; k < K; ++k) problem->AddParameterBlock(ext[k].data(), 7, pose_manifold);
    for (std::size_t i = 0; i < F; ++i) problem->AddParameterBlock(plane[i].data(), 4, plane_manifold);
    problem->SetParameterBlockConstant(pose[0].data());  // gauge (Theorem 3)
    problem->SetParameterBlockConstant(ext[0].data());   // base lidar
    for (std::size_t i = 0; i < F; ++i) {
      for (const auto& o : features[i].observations) {
        const int n = static_cast<int>(o.points_L.cols());
        if (n == 0) continue;
        auto* cost = new ceres::AutoDiffCostFunction<ObservationResidual, ceres::DYNAMIC, 7, 7, 4>(
            new ObservationResidual{&o.points_L}, n);
        problem->AddResidualBlock(cost, nullptr, pose[o.keyframe].data(), ext[o.lidar].data(), plane[i].data());
        residuals += n;
      }
    }
    blocks = static_cast<int>(F) + (M - 1) + (K - 1);
  }

  ceres::Solver::Options options(int max_iterations) const {
    ceres::Solver::Options o;
    o.minimizer_type = ceres::TRUST_REGION;
    o.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
    o.linear_solver_type = ceres::SPARSE_SCHUR;
    auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
    for (const auto& p : plane) ordering->AddElementToGroup(const_cast<double*>(p.data()), 0);
    for (int j = 0; j < M; ++j) ordering->AddElementToGroup(const_cast<double*>(pose[j].data()), 1);
    for (int k = 0; k < K; ++k) ordering->AddElementToGroup(const_cast<double*>(ext[k].data()), 1);
    o.linear_solver_ordering = ordering;
    o.max_num_iterations = max_iterations;
    o.function_tolerance = settings.function_tolerance;
    o.parameter_tolerance = settings.parameter_tolerance;
    o.gradient_tolerance = settings.gradient_tolerance;
    o.num_threads = settings.num_threads;
    o.logging_type = ceres::SILENT;
    o.minimizer_progress_to_stdout = false;
    return o;
  }
};

PlaneAdjustment::PlaneAdjustment(const PointFeatures& features, const RigState& start, int num_keyframes,
                                 int num_lidars, PlaneAdjustmentSettings settings)
    : impl_(std::make_unique<Impl>(features, start, num_keyframes, num_lidars, settings)) {
  impl_->build();
}

PlaneAdjustment::~PlaneAdjustment() = default;

int PlaneAdjustment::residuals() const { return impl_->residuals; }
int PlaneAdjustment::parameterBlocks() const { return impl_->blocks; }

MethodRun PlaneAdjustment::solve(const RigState& truth) {
  Impl& s = *impl_;
  s.reset();
  MethodRun r;
  r.name = "plane_adjustment";
  r.points = s.residuals;
  ceres::Solver::Summary summary;
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = threadCpuSeconds();
  ceres::Solve(s.options(s.settings.max_iterations), s.problem.get(), &summary);
  r.total_cpu_s = threadCpuSeconds() - c0;
  r.total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.lm.iterations = summary.num_successful_steps + summary.num_unsuccessful_steps;
  r.lm.accepted_steps = summary.num_successful_steps;
  r.lm.initial_cost = 2.0 * summary.initial_cost;  // Ceres minimises 1/2 sum r^2
  r.lm.final_cost = 2.0 * summary.final_cost;
  r.lm.message = summary.message + " | " + summary.BriefReport();
  r.lm.status = summary.termination_type == ceres::CONVERGENCE      ? LmStatus::kConvergedCost
                : summary.termination_type == ceres::NO_CONVERGENCE ? LmStatus::kMaxIterations
                                                                    : LmStatus::kNonFinite;
  double sum = 0.0;
  for (const auto& it : summary.iterations)
    if (it.iteration > 0) {
      r.lm.iteration_time_s.push_back(it.iteration_time_in_seconds);
      sum += it.iteration_time_in_seconds;
    }
  r.mean_iteration_s = r.lm.iteration_time_s.empty() ? 0.0 : sum / r.lm.iteration_time_s.size();
  r.cpu_per_iteration_s = r.lm.iterations > 0 ? r.total_cpu_s / r.lm.iterations : 0.0;
  RigState est = s.start;
  for (int j = 0; j < s.M; ++j) est.T_W_B[j] = fromBlock(s.pose[j]);
  for (int k = 0; k < s.K; ++k) est.T_B_L[k] = fromBlock(s.ext[k]);
  r.errors = extrinsicErrors(est, truth);
  return r;
}

double PlaneAdjustment::timeOneIteration() {
  Impl& s = *impl_;
  s.reset();
  ceres::Solver::Summary summary;
  const double c0 = threadCpuSeconds();
  ceres::Solve(s.options(1), s.problem.get(), &summary);
  return threadCpuSeconds() - c0;
}

}  // namespace rigcal::bench
