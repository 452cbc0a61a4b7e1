#include "rigcal/bench/baselines.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <limits>
#include <chrono>
#include <cmath>
#include <memory>
#include <random>

#include <time.h>

#include "rigcal/core/cost.h"
#include "rigcal/core/parallel.h"
#include "rigcal/bench/solver.h"

namespace rigcal::bench {

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// CPU time of the calling thread [s]: on a machine shared with other builds the wall clock
// measures the load as much as the code; every method here runs on one thread.
double threadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

int numCostEigenvalues(FeatureKind kind) { return kind == FeatureKind::kPlane ? 1 : 2; }

struct PointStats {
  double N = 0.0;
  Vec3 mean = Vec3::Zero();
  Mat3 A = Mat3::Zero();  // (1/N) sum q q^T, q = p - mean (eq. 16)
};

PointStats pointStats(const std::vector<Eigen::Matrix3Xd>& pts) {
  PointStats s;
  for (const auto& m : pts) {
    s.N += static_cast<double>(m.cols());
    s.mean += m.rowwise().sum();
  }
  if (s.N <= 0.0) return s;
  s.mean /= s.N;
  for (const auto& m : pts) {
    const Eigen::Matrix3Xd q = m.colwise() - s.mean;
    s.A.noalias() += q * q.transpose();
  }
  s.A /= s.N;
  return s;
}

}  // namespace

double perPointFeatureCost(FeatureKind kind, const std::vector<Eigen::Matrix3Xd>& world_points) {
  const PointStats s = pointStats(world_points);
  if (s.N <= 0.0) return 0.0;
  const Vec3 lambda = Eigen::SelfAdjointEigenSolver<Mat3>(s.A, Eigen::EigenvaluesOnly).eigenvalues();
  double sum = 0.0;
  for (int l = 0; l < numCostEigenvalues(kind); ++l) sum += lambda(l);
  return s.N * sum;  // eq. 22
}

DenseFeatureDerivatives perPointFeatureDerivatives(FeatureKind kind,
                                                   const std::vector<Eigen::Matrix3Xd>& world_points) {
  // BALM's chain rule through each point (BALM2 section III-F). With q_i = p_i - mean,
  // A = (1/N) sum q q^T and eigenvalues ascending (u_l, lambda_l), for c = N sum_{l in S} lambda_l:
  //   dc/dp_i = 2 sum_l u_l (u_l . q_i)                                             (O(N))
  //   d^2c/dp_i dp_j = N sum_l [2 (delta_ij/N - 1/N^2) u_l u_l^T
  //                    + sum_{k not in S} 2/(lambda_l - lambda_k) F_kl,i F_kl,j^T]  (O(N^2))
  // with F_kl,i = (1/N)((u_k . q_i) u_l + (u_l . q_i) u_k) = d(u_k^T A u_l)/dp_i. Each point moves
  // with its pose's left perturbation, p -> Exp(phi) p + t: dp/d(phi, t) = D_i = [-[p_i]x, I], and
  // the second order of Exp(phi) p adds (g_i p_i^T + p_i g_i^T)/2 - (g_i . p_i) I to H_phi,phi.
  const int V = static_cast<int>(world_points.size());
  DenseFeatureDerivatives out;
  out.J = Eigen::VectorXd::Zero(6 * V);
  out.H = Eigen::MatrixXd::Zero(6 * V, 6 * V);
  const PointStats s = pointStats(world_points);
  if (s.N <= 0.0) return out;
  const double N = s.N;
  Eigen::SelfAdjointEigenSolver<Mat3> es(s.A);
  const Vec3 lambda = es.eigenvalues();
  const Mat3 u = es.eigenvectors();
  const int nS = numCostEigenvalues(kind);
  for (int l = 0; l < nS; ++l) out.cost += N * lambda(l);

  Mat3 UUt = Mat3::Zero();
  for (int l = 0; l < nS; ++l) UUt += u.col(l) * u.col(l).transpose();
  const double gap_floor = kRepeatedEigenvalueGap * std::max(std::abs(lambda(2)), 1e-300);
  struct Gap {
    int l, k;
    double weight;
  };
  std::vector<Gap> gaps;
  for (int l = 0; l < nS; ++l)
    for (int k = nS; k < 3; ++k)
      if (lambda(k) - lambda(l) > gap_floor) gaps.push_back({l, k, 2.0 * N / (lambda(l) - lambda(k))});
  const int ng = static_cast<int>(gaps.size());

  // Per point: D_i^T (6x3), g_i and the F vectors of each gap pair.
  using Mat63 = Eigen::Matrix<double, 6, 3>;
  std::vector<int> first(V + 1, 0);
  for (int v = 0; v < V; ++v) first[v + 1] = first[v] + static_cast<int>(world_points[v].cols());
  const int n_pts = first[V];
  std::vector<Mat63> Dt(n_pts);
  std::vector<Eigen::Matrix3Xd> F(ng, Eigen::Matrix3Xd(3, n_pts));
  for (int v = 0; v < V; ++v) {
    for (int c = 0; c < world_points[v].cols(); ++c) {
      const int i = first[v] + c;
      const Vec3 p = world_points[v].col(c);
      const Vec3 q = p - s.mean;
      Dt[i].topRows<3>() = hat(p);  // (-[p]x)^T
      Dt[i].bottomRows<3>().setIdentity();
      Vec3 g = Vec3::Zero();
      for (int l = 0; l < nS; ++l) g += 2.0 * u.col(l) * u.col(l).dot(q);
      out.J.segment<6>(6 * v) += Dt[i] * g;
      Mat3 S2 = 0.5 * (g * p.transpose() + p * g.transpose()) - g.dot(p) * Mat3::Identity();
      out.H.block<3, 3>(6 * v, 6 * v) += S2;
      for (int a = 0; a < ng; ++a) {
        const Vec3 ul = u.col(gaps[a].l), uk = u.col(gaps[a].k);
        F[a].col(i) = (uk.dot(q) * ul + ul.dot(q) * uk) / N;
      }
    }
  }

  // Every point pair (i <= j), chained to the poses of the two points.
  const double diag_w = 2.0 * N * (1.0 / N - 1.0 / (N * N));
  const double off_w = -2.0 * N / (N * N);
  for (int v = 0; v < V; ++v) {
    for (int w = v; w < V; ++w) {
      Mat6 B = Mat6::Zero();
      for (int i = first[v]; i < first[v + 1]; ++i) {
        for (int j = (v == w ? i : first[w]); j < first[w + 1]; ++j) {
          Mat3 Hij = (i == j ? diag_w : off_w) * UUt;
          for (int a = 0; a < ng; ++a) Hij.noalias() += gaps[a].weight * F[a].col(i) * F[a].col(j).transpose();
          const Mat6 b = Dt[i] * Hij * Dt[j].transpose();
          B += b;
          if (v == w && j != i) B += b.transpose();
        }
      }
      out.H.block<6, 6>(6 * v, 6 * w) += B;
      if (w != v) out.H.block<6, 6>(6 * w, 6 * v) += B.transpose();
    }
  }
  return out;
}

PointFeatures reduceToAveragedPoints(const PointFeatures& features, int groups) {
  PointFeatures out = features;
  for (auto& f : out) {
    for (auto& o : f.observations) {
      const Eigen::Matrix3Xd& P = o.points_L;
      if (P.cols() <= groups) continue;
      const Vec3 mean = P.rowwise().mean();
      if (groups <= 1) {
        o.points_L = mean;
        continue;
      }
      const Eigen::Matrix3Xd q = P.colwise() - mean;
      Eigen::SelfAdjointEigenSolver<Mat3> es(q * q.transpose());
      const Vec3 a = es.eigenvectors().col(2), b = es.eigenvectors().col(1);
      Eigen::Matrix<double, 3, 4> sum = Eigen::Matrix<double, 3, 4>::Zero();
      Eigen::Vector4d count = Eigen::Vector4d::Zero();
      for (Eigen::Index c = 0; c < P.cols(); ++c) {
        const int quadrant = (a.dot(q.col(c)) >= 0.0 ? 1 : 0) + (b.dot(q.col(c)) >= 0.0 ? 2 : 0);
        sum.col(quadrant) += P.col(c);
        count(quadrant) += 1.0;
      }
      Eigen::Matrix3Xd reduced(3, (count.array() > 0.0).count());
      int n = 0;
      for (int g = 0; g < 4; ++g)
        if (count(g) > 0.0) reduced.col(n++) = sum.col(g) / count(g);
      o.points_L = reduced;
    }
  }
  return out;
}

Features clusterFeatures(const PointFeatures& features) {
  Features out;
  out.reserve(features.size());
  for (const auto& f : features) {
    Feature g;
    g.kind = f.kind;
    for (const auto& o : f.observations) {
      ClusterObservation c;
      c.keyframe = o.keyframe;
      c.lidar = o.lidar;
      c.cluster = PointCluster::fromPoints(o.points_L);
      g.observations.push_back(c);
    }
    out.push_back(std::move(g));
  }
  return out;
}

double countPoints(const PointFeatures& features) {
  double n = 0.0;
  for (const auto& f : features)
    for (const auto& o : f.observations) n += static_cast<double>(o.points_L.cols());
  return n;
}

PerPointRigProblem::PerPointRigProblem(const PointFeatures& features, int num_keyframes,
                                       int num_lidars, int gauge_keyframe, int num_threads)
    : features_(features), num_keyframes_(num_keyframes), num_lidars_(num_lidars),
      num_threads_(std::max(1, num_threads)) {
  // The layout of RigProblem with every block free: poses (not the gauge), then extrinsics 1..K-1.
  pose_block_.assign(num_keyframes_, -1);
  ext_block_.assign(num_lidars_, -1);
  for (int j = 0; j < num_keyframes_; ++j)
    if (j != gauge_keyframe) pose_block_[j] = num_blocks_++;
  for (int k = 1; k < num_lidars_; ++k) ext_block_[k] = num_blocks_++;
}

std::vector<Eigen::Matrix3Xd> PerPointRigProblem::worldPoints(const RigState& state, int i) const {
  std::vector<Eigen::Matrix3Xd> out;
  out.reserve(features_[i].observations.size());
  for (const auto& o : features_[i].observations) {
    const SE3 G = state.T_W_B[o.keyframe] * state.T_B_L[o.lidar];  // eq. 54
    out.push_back((G.linear() * o.points_L).colwise() + G.translation());
  }
  return out;
}

double PerPointRigProblem::cost(const RigState& state) const {
  const int nf = static_cast<int>(features_.size());
  std::vector<double> part(kReductionParts, 0.0);
  parallelRanges(nf, kReductionParts, num_threads_, [&](int p, int b, int e) {
    for (int i = b; i < e; ++i)
      if (features_[i].observations.size() >= 2)
        part[p] += perPointFeatureCost(features_[i].kind, worldPoints(state, i));
  });
  double total = 0.0;
  for (double v : part) total += v;
  return total;
}

void PerPointRigProblem::linearize(const RigState& state, double* cost, Eigen::VectorXd* J,
                                   Eigen::MatrixXd* H) const {
  const int n = numParameters();
  const int nf = static_cast<int>(features_.size());
  struct Partial {
    double cost = 0.0;
    Eigen::VectorXd J;
    Eigen::MatrixXd H;
  };
  const int num_parts = std::max(1, std::min(kReductionParts, nf / 8));
  std::vector<Partial> parts(num_parts);
  parallelRanges(nf, num_parts, num_threads_, [&](int p, int b, int e) {
    Partial& out = parts[p];
    out.J = Eigen::VectorXd::Zero(n);
    out.H = Eigen::MatrixXd::Zero(n, n);
    for (int i = b; i < e; ++i) {
      const PointFeature& f = features_[i];
      if (f.observations.size() < 2) continue;
      const DenseFeatureDerivatives d = perPointFeatureDerivatives(f.kind, worldPoints(state, i));
      out.cost += d.cost;
      const int V = static_cast<int>(f.observations.size());
      // Chain each virtual pose G(j,k) = T_W_B(j) T_B_Lk to its pose and extrinsic blocks
      // (DESIGN.md "Chain to the rig state", as RigProblem::linearize): d_G = I d_pose and
      // d_G = M_j e, with the second-order terms of the extrinsic chain from the gradient.
      struct Link {
        int index;  // global parameter index
        Mat6 T;     // d_G = T * block
      };
      std::vector<std::vector<Link>> links(V);
      for (int v = 0; v < V; ++v) {
        const auto& o = f.observations[v];
        if (pose_block_[o.keyframe] >= 0) links[v].push_back({6 * pose_block_[o.keyframe], Mat6::Identity()});
        if (ext_block_[o.lidar] >= 0)
          links[v].push_back({6 * ext_block_[o.lidar], extrinsicChainJacobian(state.T_W_B[o.keyframe])});
      }
      for (int v = 0; v < V; ++v) {
        const Vec6 g = d.J.segment<6>(6 * v);
        for (const Link& a : links[v]) out.J.segment<6>(a.index) += a.T.transpose() * g;
        for (int w = 0; w < V; ++w) {
          const Mat6 Hvw = d.H.block<6, 6>(6 * v, 6 * w);
          for (const Link& a : links[v])
            for (const Link& c : links[w])
              out.H.block<6, 6>(a.index, c.index) += a.T.transpose() * Hvw * c.T;
        }
        const auto& o = f.observations[v];
        const int eb = ext_block_[o.lidar];
        if (eb < 0) continue;
        const Mat3& R = state.T_W_B[o.keyframe].linear();
        const Vec3 t = state.T_W_B[o.keyframe].translation();
        const Vec3 g_r = g.head<3>(), g_t = g.tail<3>();
        const Mat3 S2 = -0.5 * (t * g_t.transpose() + g_t * t.transpose()) + g_t.dot(t) * Mat3::Identity();
        out.H.block<3, 3>(6 * eb, 6 * eb) += R.transpose() * S2 * R;
        const int pb = pose_block_[o.keyframe];
        if (pb < 0) continue;
        Mat6 Hpe = Mat6::Zero();
        Hpe.topLeftCorner<3, 3>() = -0.5 * hat(g_r) * R - hat(g_t) * hat(t) * R;
        Hpe.topRightCorner<3, 3>() = -hat(g_t) * R;
        out.H.block<6, 6>(6 * pb, 6 * eb) += Hpe;
        out.H.block<6, 6>(6 * eb, 6 * pb) += Hpe.transpose();
      }
    }
  });
  *cost = 0.0;
  *J = Eigen::VectorXd::Zero(n);
  *H = Eigen::MatrixXd::Zero(n, n);
  for (const auto& p : parts) {
    *cost += p.cost;
    if (p.J.size() == n) {
      *J += p.J;
      *H += p.H;
    }
  }
}

RigState PerPointRigProblem::plus(const RigState& state, const Eigen::VectorXd& dx) const {
  return plusFreeBlocks(state, pose_block_, ext_block_, dx);
}

namespace {

SE3 randomPerturbation(std::mt19937& rng, double angle_rad, double dist_m) {
  std::normal_distribution<double> n(0.0, 1.0);
  const Vec3 a(n(rng), n(rng), n(rng)), b(n(rng), n(rng), n(rng));
  return makeSE3(expSO3(angle_rad * a.normalized()), dist_m * b.normalized());
}

}  // namespace

BenchScene makeBenchScene(const BenchSceneSpec& spec) {
  std::mt19937 rng(spec.seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  BenchScene scene;
  // Extrinsics spread around a vehicle roof; lidar 0 is the base.
  scene.truth.T_B_L = {SE3::Identity()};
  for (int k = 1; k < spec.lidars; ++k) {
    const double yaw = 2.0 * M_PI * k / spec.lidars;
    scene.truth.T_B_L.push_back(makeSE3(rotationFromRpy(Vec3(0.3 * std::sin(k), 0.4 * std::cos(k), yaw)),
                                        Vec3(1.2 * std::cos(yaw), 0.8 * std::sin(yaw), -0.3 + 0.1 * k)));
  }
  // Turntable sweep with wobble (a full turn), W = the first base pose.
  std::vector<SE3> T_A_B;
  for (int j = 0; j < spec.keyframes; ++j) {
    const double yaw = 2.0 * M_PI * j / std::max(1, spec.keyframes);
    const double w = 10.0 * M_PI / 180.0;
    const Mat3 R = rotationFromRpy(Vec3(w * std::sin(3.0 * yaw + 0.5), w * std::cos(2.0 * yaw), yaw));
    T_A_B.push_back(makeSE3(R, R * Vec3(1.0, 0.0, 0.0)));
  }
  const SE3 T_W_A = T_A_B[0].inverse();
  for (const auto& T : T_A_B) scene.truth.T_W_B.push_back(T_W_A * T);

  for (int i = 0; i < spec.planes; ++i) {
    const Vec3 dir = Vec3(n01(rng), n01(rng), 0.5 * n01(rng)).normalized();
    const Vec3 centre = (2.0 + 28.0 * u01(rng)) * dir;
    const Vec3 normal = Vec3(n01(rng), n01(rng), n01(rng)).normalized();
    const Vec3 e1 = normal.unitOrthogonal(), e2 = normal.cross(e1);
    PointFeature f;
    for (int j = 0; j < spec.keyframes; ++j) {
      for (int k = 0; k < spec.lidars; ++k) {
        if (u01(rng) > spec.observe_probability) continue;
        const SE3 G_inv = (scene.truth.T_W_B[j] * scene.truth.T_B_L[k]).inverse();
        PointObservation o;
        o.keyframe = j;
        o.lidar = k;
        o.points_L.resize(3, spec.points_per_cluster);
        for (int p = 0; p < spec.points_per_cluster; ++p) {
          const Vec3 p_W = centre + spec.patch_half_size_m *
                                        ((2.0 * u01(rng) - 1.0) * e1 + (2.0 * u01(rng) - 1.0) * e2);
          o.points_L.col(p) = G_inv * p_W + spec.noise_m * Vec3(n01(rng), n01(rng), n01(rng));
        }
        f.observations.push_back(std::move(o));
      }
    }
    if (f.observations.size() >= 2) scene.features.push_back(std::move(f));
  }
  scene.start = scene.truth;
  for (int j = 1; j < spec.keyframes; ++j)
    scene.start.T_W_B[j] =
        randomPerturbation(rng, spec.start_pose_deg * M_PI / 180.0, spec.start_pose_m) * scene.start.T_W_B[j];
  for (int k = 1; k < spec.lidars; ++k)
    scene.start.T_B_L[k] =
        randomPerturbation(rng, spec.start_ext_deg * M_PI / 180.0, spec.start_ext_m) * scene.start.T_B_L[k];
  return scene;
}

ExtrinsicErrors extrinsicErrors(const RigState& estimate, const RigState& truth) {
  ExtrinsicErrors e;
  for (std::size_t k = 0; k < truth.T_B_L.size(); ++k) {
    e.deg.push_back(rotationDistance(estimate.T_B_L[k], truth.T_B_L[k]) * 180.0 / M_PI);
    e.m.push_back(translationDistance(estimate.T_B_L[k], truth.T_B_L[k]));
    e.max_deg = std::max(e.max_deg, e.deg.back());
    e.max_m = std::max(e.max_m, e.m.back());
  }
  return e;
}

namespace {

// One joint iteration of Algorithm 1 at a state: linearise, solve the damped system, evaluate
// the cost at the step. The same work for every method; only the J/H evaluation differs.
template <typename Linearize, typename Cost>
double timeIteration(const Linearize& linearize, const Cost& cost_after) {
  const double t0 = threadCpuSeconds();
  double c = 0.0;
  Eigen::VectorXd J;
  Eigen::MatrixXd H;
  linearize(&c, &J, &H);
  Eigen::MatrixXd A = H;
  A.diagonal() += 1e-2 * H.diagonal().cwiseAbs().cwiseMax(1e-6);
  const Eigen::VectorXd dx = A.ldlt().solve(-J);
  volatile double c_new = cost_after(dx);  // volatile: the evaluation is part of the iteration
  (void)c_new;
  return threadCpuSeconds() - t0;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

template <typename Objective>
MethodRun runMethod(const std::string& name, Objective& objective, const LmSettings& lm,
                    const RigState& truth, double points) {
  MethodRun r;
  r.name = name;
  r.points = points;
  const auto t0 = Clock::now();
  const double c0 = threadCpuSeconds();
  r.lm = solveLm(objective, lm);
  r.total_s = secondsSince(t0);
  r.total_cpu_s = threadCpuSeconds() - c0;
  r.cpu_per_iteration_s = r.lm.iterations > 0 ? r.total_cpu_s / r.lm.iterations : 0.0;
  double sum = 0.0;
  for (double t : r.lm.iteration_time_s) sum += t;
  r.mean_iteration_s = r.lm.iteration_time_s.empty() ? 0.0 : sum / r.lm.iteration_time_s.size();
  r.errors = extrinsicErrors(objective.state(), truth);
  return r;
}

// Times f until at least min_s has passed; seconds per call.
template <typename F>
double timePerCall(const F& f, double min_s, int max_calls) {
  const double t0 = threadCpuSeconds();
  int calls = 0;
  do {
    f();
    ++calls;
  } while (threadCpuSeconds() - t0 < min_s && calls < max_calls);
  return (threadCpuSeconds() - t0) / calls;
}

}  // namespace

double sumSquaredPoints(const PointFeatures& features) {
  double sum = 0.0;
  for (const auto& f : features) {
    double n = 0.0;
    for (const auto& o : f.observations) n += static_cast<double>(o.points_L.cols());
    sum += n * n;
  }
  return sum;
}

namespace {

RigProblemSettings plainRigSettings() {
  RigProblemSettings rs;
  rs.robust.kernel = RobustKernel::kNone;  // the baselines have no robust weights either
  return rs;
}

// Median CPU time of one joint iteration of the problem at the state [s].
template <typename Problem>
double medianIteration(const Problem& problem, const RigState& state, int repeats) {
  std::vector<double> t;
  for (int r = 0; r < std::max(1, repeats); ++r)
    t.push_back(timeIteration([&](double* c, Eigen::VectorXd* J, Eigen::MatrixXd* H) { problem.linearize(state, c, J, H); },
                              [&](const Eigen::VectorXd& dx) { return problem.cost(problem.plus(state, dx)); }));
  return median(t);
}

SizeScalingPoint sizeScalingPoint(const BenchSceneSpec& spec, const SolverSuiteSettings& settings) {
  SizeScalingPoint sp;
  sp.keyframes = spec.keyframes;
  sp.planes = spec.planes;
  const BenchScene scene = makeBenchScene(spec);
  const Features clusters = clusterFeatures(scene.features);
  const PointFeatures four = reduceToAveragedPoints(scene.features, 4);
  sp.features = static_cast<int>(clusters.size());
  sp.points = countPoints(scene.features);
  RigProblem rig(clusters, spec.keyframes, spec.lidars, plainRigSettings());
  sp.parameters = rig.numParameters();
  sp.rigcal_s = medianIteration(rig, scene.start, 3);
  if (sumSquaredPoints(scene.features) <= settings.scaling_max_pairs) {
    const PerPointRigProblem p(scene.features, spec.keyframes, spec.lidars);
    sp.per_point_s = medianIteration(p, scene.start, 1);
  }
  if (sumSquaredPoints(four) <= settings.scaling_max_pairs) {
    const PerPointRigProblem p(four, spec.keyframes, spec.lidars);
    sp.four_point_s = medianIteration(p, scene.start, 1);
  }
  if (settings.plane_adjustment && sp.points <= settings.scaling_max_plane_points) {
    PlaneAdjustment pa(scene.features, scene.start, spec.keyframes, spec.lidars);
    sp.plane_adjustment_s = pa.timeOneIteration();
  }
  return sp;
}

}  // namespace

SolverSuiteResult runSolverSuite(const SolverSuiteSettings& settings) {
  const auto t_suite = Clock::now();
  SolverSuiteResult res;
  res.scene = settings.scene;
  BenchScene scene;
  if (!settings.sample_config.empty()) {
    SampleSceneSettings ss;
    ss.config_path = settings.sample_config;
    ss.ground_truth_path = settings.sample_ground_truth;
    ss.association_round = settings.sample_association_round;
    ss.num_threads = settings.num_threads;
    SampleSceneInfo info;
    scene = makeSampleScene(ss, &info);
    res.scene_name = "sample_sweep";
    res.scene.keyframes = info.keyframes;
    res.scene.lidars = info.lidars;
    res.scene.points_per_cluster = 0;
    res.scene.planes = 0;
    res.scene.noise_m = info.noise_sigma_m.empty() ? 0.0 : info.noise_sigma_m.back();
    res.lidar_names = info.lidar_names;
  } else {
    scene = makeBenchScene(settings.scene);
    res.scene_name = "synthetic";
  }
  res.scene_build_s = secondsSince(t_suite);
  {
    const ExtrinsicErrors e = extrinsicErrors(scene.start, scene.truth);
    res.start_max_error_deg = e.max_deg;
    res.start_max_error_m = e.max_m;
  }
  const int M = res.scene.keyframes, K = res.scene.lidars;
  const Features clusters = clusterFeatures(scene.features);
  const PointFeatures four = reduceToAveragedPoints(scene.features, 4);
  res.features = static_cast<int>(clusters.size());
  res.points = countPoints(scene.features);
  res.sum_sq_points = sumSquaredPoints(scene.features);

  RigProblem rig(clusters, M, K, plainRigSettings());
  const PerPointRigProblem per_point(scene.features, M, K);
  const PerPointRigProblem four_point(four, M, K);
  res.parameters = rig.numParameters();

  {
    RigObjective obj(rig, scene.start);
    res.methods.push_back(runMethod("rigcal", obj, settings.lm, scene.truth, res.points));
  }
  if (res.sum_sq_points <= settings.per_point_solve_max_pairs) {
    PerPointObjective obj(per_point, scene.start);
    res.methods.push_back(runMethod("per_point", obj, settings.lm, scene.truth, res.points));
  } else {
    res.skipped.push_back("per_point full solve: sum N_f^2 = " + std::to_string(res.sum_sq_points) +
                          " over the budget " + std::to_string(settings.per_point_solve_max_pairs) +
                          " (its J/H equal rigcal's, tests/unit/test_bench_baselines.cpp; pair timing run)");
  }
  {
    PerPointObjective obj(four_point, scene.start);
    res.methods.push_back(runMethod("4point", obj, settings.lm, scene.truth, countPoints(four)));
  }
  std::unique_ptr<PlaneAdjustment> plane;
  if (settings.plane_adjustment) {
    plane = std::make_unique<PlaneAdjustment>(scene.features, scene.start, M, K);
    res.methods.push_back(plane->solve(scene.truth));
  }

  // Pair by pair: rigcal and the baseline alternately at the same start state.
  const auto rig_lin = [&](double* c, Eigen::VectorXd* J, Eigen::MatrixXd* H) {
    rig.linearize(scene.start, c, J, H);
  };
  const auto rig_cost = [&](const Eigen::VectorXd& dx) { return rig.cost(rig.plus(scene.start, dx)); };
  const bool per_point_heavy = res.sum_sq_points > settings.per_point_solve_max_pairs;
  const std::pair<const char*, const PerPointRigProblem*> baselines[] = {{"per_point", &per_point},
                                                                          {"4point", &four_point}};
  for (const auto& [name, problem] : baselines) {
    PairTiming p;
    p.baseline = name;
    p.repeats = std::max(1, (problem == &per_point && per_point_heavy) ? 1 : settings.pair_repeats);
    std::vector<double> t_rig, t_base;
    const auto base_lin = [&](double* c, Eigen::VectorXd* J, Eigen::MatrixXd* H) {
      problem->linearize(scene.start, c, J, H);
    };
    const auto base_cost = [&](const Eigen::VectorXd& dx) {
      return problem->cost(problem->plus(scene.start, dx));
    };
    for (int r = 0; r < p.repeats; ++r) {
      t_rig.push_back(timeIteration(rig_lin, rig_cost));
      t_base.push_back(timeIteration(base_lin, base_cost));
    }
    p.rigcal_median_s = median(t_rig);
    p.baseline_median_s = median(t_base);
    p.speedup = p.rigcal_median_s > 0.0 ? p.baseline_median_s / p.rigcal_median_s : 0.0;
    res.pairs.push_back(p);
  }
  if (plane) {
    PairTiming p;
    p.baseline = "plane_adjustment";
    p.repeats = std::max(1, settings.pair_repeats);
    std::vector<double> t_rig, t_base;
    for (int r = 0; r < p.repeats; ++r) {
      t_rig.push_back(timeIteration(rig_lin, rig_cost));
      t_base.push_back(plane->timeOneIteration());
    }
    p.rigcal_median_s = median(t_rig);
    p.baseline_median_s = median(t_base);
    p.speedup = p.rigcal_median_s > 0.0 ? p.baseline_median_s / p.rigcal_median_s : 0.0;
    res.pairs.push_back(p);
  }
  plane.reset();

  // Scaling: one plane seen by V clusters, N points in all (BALM2 Fig. 9 g).
  for (int n_total : settings.scaling_points) {
    const int V = std::max(2, settings.scaling_clusters);
    std::mt19937 rng(7);
    std::normal_distribution<double> n01(0.0, 1.0);
    std::uniform_real_distribution<double> u01(-1.0, 1.0);
    std::vector<Eigen::Matrix3Xd> pts(V);
    std::vector<PointCluster> world(V);
    for (int v = 0; v < V; ++v) {
      const int n = std::max(1, n_total / V);
      pts[v].resize(3, n);
      for (int c = 0; c < n; ++c) pts[v].col(c) = Vec3(10.0 + u01(rng), u01(rng), 0.02 * n01(rng));
      world[v] = PointCluster::fromPoints(pts[v]);
    }
    ScalingPoint sp;
    sp.points_per_feature = n_total;
    sp.clusters = V;
    volatile double sink = 0.0;
    // The fastest of 5 repeats: the work per call is fixed, so anything above the minimum is the
    // shared machine (preemption, cache eviction), not the method.
    sp.rigcal_s = std::numeric_limits<double>::infinity();
    for (int r = 0; r < 5; ++r)
      sp.rigcal_s = std::min(sp.rigcal_s, timePerCall([&] {
        sink = sink + featureDerivatives(FeatureKind::kPlane, world).cost;
      }, 0.02, 100000));
    if (n_total <= settings.scaling_max_per_point)
      sp.per_point_s =
          timePerCall([&] { sink = sink + perPointFeatureDerivatives(FeatureKind::kPlane, pts).cost; }, 0.05, 1000);
    res.scaling.push_back(sp);
  }
  // Scaling against keyframes and features (BALM2 Fig. 9 h, i): one joint iteration each.
  for (int m : settings.scaling_keyframes) {
    BenchSceneSpec spec = settings.scaling_size_scene;
    spec.keyframes = m;
    res.scaling_keyframes.push_back(sizeScalingPoint(spec, settings));
  }
  for (int f : settings.scaling_planes) {
    BenchSceneSpec spec = settings.scaling_size_scene;
    spec.planes = f;
    res.scaling_planes.push_back(sizeScalingPoint(spec, settings));
  }
  res.total_s = secondsSince(t_suite);
  return res;
}

}  // namespace rigcal::bench
