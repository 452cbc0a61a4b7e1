#include "rigcal/pipeline/initial_guess.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "rigcal/core/registration/se_n_map.h"
#include "rigcal/core/error.h"
#include "rigcal/search/nearest_neighbors.h"

namespace rigcal {

namespace {

constexpr double kDeg = M_PI / 180.0;

Eigen::Matrix3Xf transformed(const SE3& T, const Eigen::Matrix3Xf& p) { return T.cast<float>() * p; }

Eigen::Matrix3Xf concat(const Eigen::Matrix3Xf& a, const Eigen::Matrix3Xf& b) {
  Eigen::Matrix3Xf m(3, a.cols() + b.cols());
  m << a, b;
  return m;
}

bool usable(const IcpResult& r) {
  return r.status == IcpStatus::kConverged || r.status == IcpStatus::kMaxIterations;
}

}  // namespace

// ------------------------------------------------------------------------------------------------
// Odometry

OdometryResult scanToMapOdometry(const std::vector<Scan>& scans, const OdometrySettings& s, const LogFn& log,
                                 const std::string& label) {
  OdometryResult out;
  if (scans.empty()) {
    out.message = "no scans";
    return out;
  }
  out.T_0_i = {SE3::Identity()};
  out.rmse_m = {0.0};
  out.inlier_share = {1.0};
  Eigen::Matrix3Xf map = voxelDownsample(scans[0].points, s.map_voxel_m);
  for (std::size_t i = 1; i < scans.size(); ++i) {
    const IcpTarget target(map, true, s.icp.normal_neighbors);
    const std::size_t n_src =
        std::max<std::size_t>(1, static_cast<std::size_t>(s.icp.source_voxel_m > 0.0
                                                              ? voxelDownsample(scans[i].points, s.icp.source_voxel_m).cols()
                                                              : scans[i].points.cols()));
    const bool check_angle = i < s.expected_step_angle_rad.size();
    auto angleOk = [&](const SE3& T) {
      if (!check_angle) return true;
      const double a = Eigen::AngleAxisd((out.T_0_i[i - 1].inverse() * T).linear()).angle();
      return std::abs(a - s.expected_step_angle_rad[i]) <= s.step_angle_tolerance_deg * kDeg;
    };
    std::vector<SE3> guesses;
    if (i == 1) {
      guesses.push_back(SE3::Identity());
    } else {
      // Constant-velocity prediction: the last step repeated (turntables and loops move evenly);
      // the previous pose as the fallback (stop-and-go with an irregular stop).
      guesses.push_back(out.T_0_i[i - 1] * (out.T_0_i[i - 2].inverse() * out.T_0_i[i - 1]));
      guesses.push_back(out.T_0_i[i - 1]);
    }
    IcpResult best;
    double best_share = -1.0;
    bool best_angle_ok = false;
    std::string last_failure;
    auto tryGuesses = [&](const std::vector<SE3>& list, bool stop_early) {
      for (std::size_t g = 0; g < list.size(); ++g) {
        const IcpResult r = icp(scans[i].points, target, list[g], s.icp);
        if (!usable(r)) {
          last_failure = std::string(toString(r.status)) + ": " + r.message;
          continue;
        }
        const double share = static_cast<double>(r.inliers) / static_cast<double>(n_src);
        const bool angle_ok = angleOk(r.T_target_source);
        // A consistent angle first; then a clearly larger inlier share; within 2 % the lower rmse.
        const bool better = best_share < 0.0 || (angle_ok && !best_angle_ok) ||
                            (angle_ok == best_angle_ok &&
                             (share > best_share + 0.02 || (share > best_share - 0.02 && r.rmse_m < best.rmse_m)));
        if (better) {
          best = r;
          best_share = share;
          best_angle_ok = angle_ok;
        }
        if (stop_early && angle_ok && share >= 0.5) return;  // the prediction worked
      }
    };
    tryGuesses(guesses, i >= 2);
    if (!best_angle_ok || best_share < 0.5) {
      // The candidates (with this step's expected angle where one is known), first each a short
      // coarse ICP; the few best by (consistent angle, inlier share) then the full one.
      struct Quick {
        SE3 start;
        bool angle_ok;
        double share;
      };
      std::vector<Quick> quick;
      IcpSettings coarse = s.icp;
      coarse.source_voxel_m = std::max(0.3, s.icp.source_voxel_m);
      coarse.max_iterations = s.candidate_iterations;
      const double n_coarse =
          static_cast<double>(std::max<Eigen::Index>(1, voxelDownsample(scans[i].points, coarse.source_voxel_m).cols()));
      for (const auto& c : s.first_step_candidates) {
        const Eigen::AngleAxisd aa(c.linear());
        const SE3 step = check_angle ? makeSE3(expSO3(aa.axis() * s.expected_step_angle_rad[i]), c.translation()) : c;
        const SE3 start = out.T_0_i[i - 1] * step;
        const IcpResult r = icp(scans[i].points, target, start, coarse);
        if (!usable(r)) continue;
        quick.push_back({start, angleOk(r.T_target_source), static_cast<double>(r.inliers) / n_coarse});
      }
      std::stable_sort(quick.begin(), quick.end(), [](const Quick& a, const Quick& b) {
        return a.angle_ok != b.angle_ok ? a.angle_ok : a.share > b.share;
      });
      std::vector<SE3> more;
      for (std::size_t q = 0; q < quick.size() && static_cast<int>(q) < s.candidates_refined; ++q)
        more.push_back(quick[q].start);
      tryGuesses(more, false);
    }
    if (best_share < 0.0 || best_share < s.min_inlier_share) {
      out.failed_scan = static_cast<int>(i);
      out.message = label + ": ICP of scan " + std::to_string(i) + " to the map failed (" +
                    (best_share < 0.0 ? last_failure
                                      : "inlier share " + std::to_string(best_share).substr(0, 4)) +
                    ")";
      return out;
    }
    out.T_0_i.push_back(best.T_target_source);
    out.rmse_m.push_back(best.rmse_m);
    out.inlier_share.push_back(best_share);
    map = voxelDownsample(concat(map, transformed(best.T_target_source, scans[i].points)), s.map_voxel_m);
    if (log && (i % 8 == 0 || i + 1 == scans.size()))
      log(label + ": " + std::to_string(i + 1) + "/" + std::to_string(scans.size()) +
          " scans registered (rmse " + std::to_string(best.rmse_m * 1000.0).substr(0, 5) + " mm)");
  }
  out.ok = true;
  return out;
}

// ------------------------------------------------------------------------------------------------
// Hand-eye

const char* toString(HandEyeStatus status) {
  switch (status) {
    case HandEyeStatus::kOk: return "ok";
    case HandEyeStatus::kTooFewPairs: return "too few motion pairs";
    case HandEyeStatus::kDegenerate: return "degenerate";
    case HandEyeStatus::kFailed: return "failed";
  }
  return "?";
}

std::vector<MotionPair> motionPairs(const std::vector<SE3>& T_W_B, const std::vector<std::optional<SE3>>& T_0_L,
                                    const HandEyeSettings& s) {
  std::vector<MotionPair> all;
  const std::size_t n = std::min(T_W_B.size(), T_0_L.size());
  for (std::size_t i = 0; i < n; ++i) {
    if (!T_0_L[i]) continue;
    for (std::size_t j = i + 1; j < n; ++j) {
      if (!T_0_L[j]) continue;
      const SE3 A = T_W_B[i].inverse() * T_W_B[j];
      const double angle = Eigen::AngleAxisd(A.linear()).angle();
      if (angle < s.min_pair_rotation_deg * kDeg || angle > s.max_pair_rotation_deg * kDeg) continue;
      all.push_back(MotionPair{A, T_0_L[i]->inverse() * *T_0_L[j]});
    }
  }
  if (all.size() <= s.max_pairs || s.max_pairs == 0) return all;
  std::vector<MotionPair> kept;
  const double stride = static_cast<double>(all.size()) / static_cast<double>(s.max_pairs);
  for (std::size_t p = 0; p < s.max_pairs; ++p) kept.push_back(all[static_cast<std::size_t>(p * stride)]);
  return kept;
}

namespace {

void residualStats(const std::vector<MotionPair>& pairs, HandEyeResult* r) {
  double sr = 0.0, st = 0.0;
  const Mat3 Rx = r->X.linear();
  const Vec3 tx = r->X.translation();
  for (const auto& p : pairs) {
    const Mat3 E = p.A.linear() * Rx * (Rx * p.B.linear()).transpose();
    sr += std::pow(Eigen::AngleAxisd(E).angle(), 2);
    st += ((p.A.linear() - Mat3::Identity()) * tx + p.A.translation() - Rx * p.B.translation()).squaredNorm();
  }
  const double n = std::max<std::size_t>(1, pairs.size());
  r->rotation_rms_deg = std::sqrt(sr / n) / kDeg;
  r->translation_rms_m = std::sqrt(st / n);
}

// Translation of A X = X B for a known R_X: (R_A - I) t_X = R_X t_B - t_A, linear least squares,
// with a weak pull (ridge) toward t_prior for the direction the rotation axes leave free.
Vec3 handEyeTranslation(const std::vector<MotionPair>& pairs, const Mat3& Rx, const Vec3& t_prior) {
  Mat3 N = Mat3::Zero();
  Vec3 b = Vec3::Zero();
  for (const auto& p : pairs) {
    const Mat3 C = p.A.linear() - Mat3::Identity();
    N += C.transpose() * C;
    b += C.transpose() * (Rx * p.B.translation() - p.A.translation());
  }
  const double ridge = 1e-9 * std::max(N.trace(), 1e-12);
  return (N + ridge * Mat3::Identity()).ldlt().solve(b + ridge * t_prior);
}

double axisSpread(const std::vector<MotionPair>& pairs) {
  Mat3 S = Mat3::Zero();
  for (const auto& p : pairs) {
    const Eigen::AngleAxisd aa(p.A.linear());
    S += aa.axis() * aa.axis().transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Mat3> es(S);
  return es.eigenvalues()(2) > 0.0 ? es.eigenvalues()(0) / es.eigenvalues()(2) : 0.0;
}

// Rotation-only linear hand-eye in SO(3): the null vector of sum_i K_i^T K_i with
// K_i = I (x) R_A - R_B^T (x) I (vec(R_A Y - Y R_B) = K_i vec(Y)), orthonormalised. Used as the
// yardstick of the SO(4) solution (the better of the two by rotation residual is kept).
Mat3 rotationHandEyeSO3(const std::vector<MotionPair>& pairs) {
  Eigen::Matrix<double, 9, 9> N = Eigen::Matrix<double, 9, 9>::Zero();
  for (const auto& p : pairs) {
    Eigen::Matrix<double, 9, 9> K;
    const Mat3 Ra = p.A.linear(), Rb = p.B.linear();
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < 3; ++r) K.block<3, 3>(3 * r, 3 * c) = (r == c ? Ra : Mat3::Zero()) - Rb(c, r) * Mat3::Identity();
    N += K.transpose() * K;
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>> es(N);
  Eigen::Matrix<double, 9, 1> y = es.eigenvectors().col(0);
  Mat3 Y = Eigen::Map<Mat3>(y.data());
  if (Y.determinant() < 0.0) Y = -Y;
  const auto o = registration::orthonormalise(Y);
  return o.X.rows() == 3 ? Mat3(o.X) : Mat3::Identity();
}

}  // namespace

HandEyeResult solveHandEye(const std::vector<MotionPair>& pairs, const HandEyeSettings& s) {
  HandEyeResult out;
  out.pairs = static_cast<int>(pairs.size());
  if (pairs.size() < 2) {
    out.status = HandEyeStatus::kTooFewPairs;
    out.message = std::to_string(pairs.size()) + " motion pairs with " + std::to_string(s.min_pair_rotation_deg) +
                  "-" + std::to_string(s.max_pair_rotation_deg) + " deg of rotation (need 2 with different axes)";
    return out;
  }
  out.axis_spread = axisSpread(pairs);
  // eq. 48 scale: eps |t| <= eps_times_translation for every motion.
  double t_max = 1e-3;
  for (const auto& p : pairs) t_max = std::max({t_max, p.A.translation().norm(), p.B.translation().norm()});
  const double eps = s.eps_times_translation / t_max;

  // SO(4): F(A) Y = Y F(B) (the images of A X = X B under eq. 48-51, exact to O(eps^2 |t|^2)),
  // vec(F(A) Y - Y F(B)) = (I (x) F(A) - F(B)^T (x) I) vec(Y); Y is the null vector of the stacked
  // system (smallest eigenvector of its normal matrix), orthonormalised by eq. 49-51.
  Eigen::Matrix<double, 16, 16> N = Eigen::Matrix<double, 16, 16>::Zero();
  for (const auto& p : pairs) {
    const Eigen::Matrix4d Fa = registration::seToSo(p.A.linear(), p.A.translation(), eps);
    const Eigen::Matrix4d Fb = registration::seToSo(p.B.linear(), p.B.translation(), eps);
    Eigen::Matrix<double, 16, 16> K;
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r)
        K.block<4, 4>(4 * r, 4 * c) = (r == c ? Fa : Eigen::Matrix4d::Zero()) - Fb(c, r) * Eigen::Matrix4d::Identity();
    N += K.transpose() * K;
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 16, 16>> es(N);
  Eigen::Matrix<double, 16, 1> y = es.eigenvectors().col(0);
  Eigen::Matrix4d Y = Eigen::Map<Eigen::Matrix4d>(y.data());
  if (Y(3, 3) < 0.0) Y = -Y;  // F(X) has F_44 = 1: the sign of the null vector
  const registration::Orthonormalised o = registration::orthonormalise(Y);
  Mat3 Rx = Mat3::Identity();
  Vec3 t_so4 = Vec3::Zero();
  bool so4_ok = o.X.rows() == 4 && o.status == registration::Status::kOk;
  if (so4_ok) {
    const registration::SePose se = registration::soToSe(o.X, eps);
    Rx = se.R;
    t_so4 = se.t;
    so4_ok = Rx.allFinite() && t_so4.allFinite() && Rx.determinant() > 0.5;
  }
  // The SO(4) null space is well separated only when eps t is not tiny against the rotation
  // part; compare with the SO(3) rotation-only solution and keep the better rotation.
  const Mat3 R3 = rotationHandEyeSO3(pairs);
  HandEyeResult a, b;
  a.X = makeSE3(so4_ok ? Rx : R3, Vec3::Zero());
  b.X = makeSE3(R3, Vec3::Zero());
  residualStats(pairs, &a);
  residualStats(pairs, &b);
  const bool use_so4 = so4_ok && a.rotation_rms_deg <= b.rotation_rms_deg * 1.05;
  const Mat3 R = use_so4 ? Rx : R3;
  out.X = makeSE3(R, handEyeTranslation(pairs, R, use_so4 ? t_so4 : Vec3::Zero()));
  out.X_closed_form = out.X;
  residualStats(pairs, &out);
  out.status = out.axis_spread < s.min_axis_spread ? HandEyeStatus::kDegenerate : HandEyeStatus::kOk;
  out.message = std::string(use_so4 ? "SO(4) linear rotation" : "SO(3) linear rotation (SO(4) residual larger)") +
                ", " + std::to_string(pairs.size()) + " pairs";
  if (out.status == HandEyeStatus::kDegenerate)
    out.message += "; the motions rotate about one axis only (rotation about it and translation along it are free)";
  return out;
}

namespace {

// Residuals of A X = X B with X = (Exp(d) R0, t): rotation Log(R_A R_X R_B^T R_X^T) / sigma_r and
// translation (R_A t_X + t_A - R_X t_B - t_X) / sigma_t.
struct HandEyeRotationResidual {
  Mat3 Ra, Rb, R0;
  double inv_sigma;
  template <typename T>
  bool operator()(const T* d, T* res) const {
    T Rd[9];
    ceres::AngleAxisToRotationMatrix(d, Rd);  // column-major
    Eigen::Map<const Eigen::Matrix<T, 3, 3>> Md(Rd);
    const Eigen::Matrix<T, 3, 3> Rx = Md * R0.cast<T>();
    const Eigen::Matrix<T, 3, 3> E = Ra.cast<T>() * Rx * Rb.cast<T>().transpose() * Rx.transpose();
    T aa[3];
    ceres::RotationMatrixToAngleAxis(E.data(), aa);
    for (int i = 0; i < 3; ++i) res[i] = aa[i] * T(inv_sigma);
    return true;
  }
};

struct HandEyeTranslationResidual {
  Mat3 Ra, R0;
  Vec3 ta, tb;
  double inv_sigma;
  template <typename T>
  bool operator()(const T* d, const T* t, T* res) const {
    T Rd[9];
    ceres::AngleAxisToRotationMatrix(d, Rd);
    Eigen::Map<const Eigen::Matrix<T, 3, 3>> Md(Rd);
    const Eigen::Matrix<T, 3, 3> Rx = Md * R0.cast<T>();
    Eigen::Map<const Eigen::Matrix<T, 3, 1>> tx(t);
    const Eigen::Matrix<T, 3, 1> r = Ra.cast<T>() * tx + ta.cast<T>() - Rx * tb.cast<T>() - tx;
    for (int i = 0; i < 3; ++i) res[i] = r(i) * T(inv_sigma);
    return true;
  }
};

}  // namespace

HandEyeResult refineHandEye(const std::vector<MotionPair>& pairs, const SE3& initial, const HandEyeSettings& s) {
  HandEyeResult out;
  out.pairs = static_cast<int>(pairs.size());
  out.X_closed_form = initial;
  out.X = initial;
  out.axis_spread = pairs.empty() ? 0.0 : axisSpread(pairs);
  if (pairs.size() < 2) {
    out.status = HandEyeStatus::kTooFewPairs;
    out.message = "too few motion pairs";
    return out;
  }
  double d[3] = {0, 0, 0};
  double t[3] = {initial.translation().x(), initial.translation().y(), initial.translation().z()};
  const Mat3 R0 = initial.linear();
  ceres::Problem problem;
  for (const auto& p : pairs) {
    // Huber on the normalised residual norm: threshold 1 = huber_*_ of the settings.
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<HandEyeRotationResidual, 3, 3>(
                                 new HandEyeRotationResidual{p.A.linear(), p.B.linear(), R0,
                                                             1.0 / (s.huber_rotation_deg * kDeg)}),
                             new ceres::HuberLoss(1.0), d);
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<HandEyeTranslationResidual, 3, 3, 3>(
                                 new HandEyeTranslationResidual{p.A.linear(), R0, p.A.translation(),
                                                                p.B.translation(), 1.0 / s.huber_translation_m}),
                             new ceres::HuberLoss(1.0), d, t);
  }
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = s.max_iterations;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  const Vec3 dv(d[0], d[1], d[2]);
  const Vec3 tv(t[0], t[1], t[2]);
  if (!summary.IsSolutionUsable() || !dv.allFinite() || !tv.allFinite()) {
    out.status = HandEyeStatus::kFailed;
    out.message = "Ceres: " + summary.message;
    return out;
  }
  out.X = makeSE3(expSO3(dv) * R0, tv);
  residualStats(pairs, &out);
  out.status = out.axis_spread < s.min_axis_spread ? HandEyeStatus::kDegenerate : HandEyeStatus::kOk;
  out.message = "Ceres " + std::to_string(summary.iterations.size()) + " iterations (Huber)";
  return out;
}

// ------------------------------------------------------------------------------------------------
// Overlap refinement against the base map

namespace {

struct BaseMap {
  Eigen::Matrix3Xf points;
  Eigen::Matrix3Xd normals;  // zero column: no valid normal
  std::unique_ptr<NearestNeighbors> tree;
};

// PCA normal of each point's k-neighbourhood where it is planar (the smallest spread well below
// the middle one); a zero column elsewhere.
Eigen::Matrix3Xd planarNormals(const Eigen::Matrix3Xf& points, const NearestNeighbors& tree, int k) {
  Eigen::Matrix3Xd normals = Eigen::Matrix3Xd::Zero(3, points.cols());
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    const auto nb = tree.knn(points.col(i).cast<double>(), k);
    if (nb.size() < 5) continue;
    Vec3 c = Vec3::Zero();
    for (const auto& n : nb) c += points.col(n.index).cast<double>();
    c /= static_cast<double>(nb.size());
    Mat3 S = Mat3::Zero();
    for (const auto& n : nb) {
      const Vec3 d = points.col(n.index).cast<double>() - c;
      S += d * d.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Mat3> es(S);
    if (es.eigenvalues()(0) < 0.1 * es.eigenvalues()(1)) normals.col(i) = es.eigenvectors().col(0);
  }
  return normals;
}

BaseMap buildBaseMap(const KeyframedCapture& cap, double voxel_m, int normal_neighbors) {
  BaseMap m;
  const KeyframedLidar& base = cap.lidars[0];
  Eigen::Matrix3Xf all(3, 0);
  for (std::size_t i = 0; i < base.scans.size(); ++i)
    all = voxelDownsample(concat(all, transformed(cap.T_W_B[base.keyframe[i]], base.scans[i].points)), voxel_m);
  m.points = all;
  m.tree = std::make_unique<NearestNeighbors>(m.points);
  m.normals = planarNormals(m.points, *m.tree, normal_neighbors);
  return m;
}

struct OverlapResult {
  SE3 X = SE3::Identity();
  double share = 0.0;  ///< source points within score_distance of the map after the fit [-]
  double rmse_m = 0.0; ///< point-to-plane rmse of the gated inliers [m]
  int inliers = 0;
  bool ok = false;
};

// Joint point-to-plane Gauss-Newton over X with every scan j at T_W_B(j) X: residual
// n^T (T_W_B(j) X p - q), X perturbed by the left [+] in B, so d(T_W_B X p) = R_j (-[X p]x d_r + d_t).
// Huber weights, a gate that shrinks with the rmse.
OverlapResult overlapFit(const std::vector<Eigen::Matrix3Xd>& sources, const std::vector<SE3>& poses,
                         const BaseMap& map, const SE3& X0, int iterations, double gate_m, double min_gate_m,
                         double huber_m, double score_distance_m) {
  OverlapResult out;
  out.X = X0;
  double gate = gate_m;
  for (int it = 0; it <= iterations; ++it) {
    Mat6 H = Mat6::Zero();
    Vec6 g = Vec6::Zero();
    double sum_sq = 0.0;
    int n_in = 0, n_close = 0, n_all = 0;
    for (std::size_t j = 0; j < sources.size(); ++j) {
      const SE3 G = poses[j] * out.X;
      const Mat3 Rj = poses[j].linear();
      for (Eigen::Index c = 0; c < sources[j].cols(); ++c) {
        ++n_all;
        const Vec3 y = out.X * sources[j].col(c).eval();
        const Vec3 w = G * sources[j].col(c).eval();
        const Neighbor nb = map.tree->nearest(w, std::max(gate, score_distance_m));
        if (nb.index < 0) continue;
        const double dist = std::sqrt(nb.squared_distance);
        if (dist < score_distance_m) ++n_close;
        if (dist > gate) continue;
        const Vec3 n = map.normals.col(nb.index);
        if (n.squaredNorm() < 0.5) continue;
        const double r = n.dot(w - map.points.col(nb.index).cast<double>());
        const double wgt = std::abs(r) <= huber_m ? 1.0 : huber_m / std::abs(r);
        Eigen::Matrix<double, 1, 6> J;
        J.head<3>() = -(n.transpose() * Rj * hat(y));
        J.tail<3>() = n.transpose() * Rj;
        H += wgt * J.transpose() * J;
        g += wgt * J.transpose() * r;
        sum_sq += r * r;
        ++n_in;
      }
    }
    out.inliers = n_in;
    out.share = n_all > 0 ? static_cast<double>(n_close) / n_all : 0.0;
    out.rmse_m = n_in > 0 ? std::sqrt(sum_sq / n_in) : 0.0;
    if (it == iterations || n_in < 12) break;
    const Eigen::LDLT<Mat6> ldlt(H + 1e-9 * Mat6::Identity() * std::max(1.0, H.trace()));
    const Vec6 d = -ldlt.solve(g);
    if (!d.allFinite()) break;
    out.X = boxplus(out.X, d);
    gate = std::max(min_gate_m, std::min(gate, 3.0 * out.rmse_m + min_gate_m));
    if (d.head<3>().norm() < 1e-7 && d.tail<3>().norm() < 1e-7) break;
  }
  out.ok = out.inliers >= 12 && out.X.matrix().allFinite();
  return out;
}

std::vector<Eigen::Matrix3Xd> downsampledScans(const KeyframedLidar& l, const std::vector<std::size_t>& which,
                                               double voxel_m, Eigen::Index max_points) {
  std::vector<Eigen::Matrix3Xd> out;
  for (const std::size_t i : which) {
    const Eigen::Matrix3Xf d = voxelDownsample(l.scans[i].points, voxel_m);
    const Eigen::Index stride = std::max<Eigen::Index>(1, (d.cols() + max_points - 1) / std::max<Eigen::Index>(1, max_points));
    Eigen::Matrix3Xd p(3, (d.cols() + stride - 1) / stride);
    for (Eigen::Index c = 0; c < p.cols(); ++c) p.col(c) = d.col(c * stride).cast<double>();
    out.push_back(p);
  }
  return out;
}

std::vector<std::size_t> spread(std::size_t n, int count) {
  std::vector<std::size_t> out;
  if (n == 0) return out;
  const std::size_t m = std::min<std::size_t>(n, static_cast<std::size_t>(std::max(1, count)));
  for (std::size_t i = 0; i < m; ++i) out.push_back(m == 1 ? 0 : i * (n - 1) / (m - 1));
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

std::string fmt(double v, int digits = 3) {
  std::string s = std::to_string(v);
  const auto dot = s.find('.');
  return dot == std::string::npos ? s : s.substr(0, dot + 1 + digits);
}

// Keyframe scans `which` of lidar k with their base poses T_W_B(j).
struct PlacedScans {
  std::vector<Eigen::Matrix3Xd> coarse, fine;
  std::vector<SE3> poses;
};

PlacedScans placedScans(const KeyframedCapture& cap, int k, int keyframes, double fine_voxel_m, Eigen::Index fine_points) {
  const KeyframedLidar& l = cap.lidars[k];
  const std::vector<std::size_t> which = spread(l.scans.size(), keyframes);
  PlacedScans out;
  for (const auto i : which) out.poses.push_back(cap.T_W_B[l.keyframe[i]]);
  out.coarse = downsampledScans(l, which, 0.3, 1500);
  out.fine = downsampledScans(l, which, fine_voxel_m, fine_points);
  return out;
}

struct SearchResult {
  OverlapResult best;       ///< after the coarse refinement (share within 0.1 m); share < 0: none
  std::size_t winner = 0;   ///< index of the winning candidate
  double best_coarse_share = 0.0;
};

// Scores every candidate X by a short overlap fit of the coarse scans (share within
// static_score_distance_m), refines the best static_refine_candidates (and `always`, if given)
// at 0.3 m then 0.1 m voxels, and returns the refined candidate with the largest share within
// 0.1 m; with `always`, within 0.01 of it the lower candidate index wins (the caller's preferred
// candidate first).
SearchResult searchCandidates(const std::vector<SE3>& candidates, const PlacedScans& scans, const BaseMap& map,
                              const InitialGuessSettings& s, std::optional<std::size_t> always,
                              double coarse_gate_m = 1.0) {
  struct Scored {
    OverlapResult fit;
    std::size_t index;
  };
  std::vector<Scored> scored;
  for (std::size_t c = 0; c < candidates.size(); ++c)
    scored.push_back({overlapFit(scans.coarse, scans.poses, map, candidates[c], s.static_candidate_iterations,
                                 coarse_gate_m, 0.2, 0.1, s.static_score_distance_m),
                      c});
  std::stable_sort(scored.begin(), scored.end(),
                   [](const Scored& x, const Scored& y) { return x.fit.share > y.fit.share; });
  SearchResult out;
  out.best.share = -1.0;
  out.best_coarse_share = scored.empty() ? 0.0 : scored[0].fit.share;
  const int refine = std::min<int>(s.static_refine_candidates, static_cast<int>(scored.size()));
  for (std::size_t r = 0; r < scored.size(); ++r) {
    if (static_cast<int>(r) >= refine && (!always || scored[r].index != *always)) continue;
    OverlapResult f = overlapFit(scans.coarse, scans.poses, map, scored[r].fit.X, 30, 0.5, 0.1, 0.05, 0.1);
    f = overlapFit(scans.fine, scans.poses, map, f.X, 30, 0.3, 0.05, 0.05, 0.1);
    if (!f.ok) continue;
    const bool better = out.best.share < 0.0 || f.share > out.best.share + 0.01 ||
                        (always && f.share > out.best.share - 0.01 && scored[r].index < out.winner);
    if (better) {
      out.best = f;
      out.winner = scored[r].index;
    }
  }
  return out;
}

LidarInitialGuess staticSearch(const KeyframedCapture& cap, int k, const std::optional<SE3>& prior,
                               const InitialGuessSettings& s, const BaseMap& map, const LogFn& log) {
  LidarInitialGuess out;
  out.name = cap.lidars[k].name;
  const PlacedScans scans = placedScans(cap, k, 1, 0.1, 20000);
  const SE3 X0 = prior.value_or(SE3::Identity());
  const double radius = (prior ? s.static_search_radius_deg : 180.0) * kDeg;
  const double step = s.static_search_step_deg * kDeg;
  const int n = static_cast<int>(std::floor(radius / step));
  std::vector<SE3> candidates;
  for (int a = -n; a <= n; ++a)
    for (int b = -n; b <= n; ++b)
      for (int c = -n; c <= n; ++c) {
        const Vec3 v = Vec3(a, b, c) * step;
        if (v.norm() <= radius + 1e-9) candidates.push_back(makeSE3(expSO3(v) * X0.linear(), X0.translation()));
      }
  const SearchResult found = searchCandidates(candidates, scans, map, s, std::nullopt);
  if (log)
    log("initial guess " + out.name + ": static search over " + std::to_string(candidates.size()) +
        " rotations, best inlier share " + fmt(found.best_coarse_share));
  out.method = "static search + ICP";
  if (found.best.share < 0.0) {
    out.message = "no rotation candidate converged against the base scan (do the lidars overlap?)";
    return out;
  }
  out.ok = true;
  out.T_B_L = found.best.X;
  out.score = found.best.share;
  out.overlap_rmse_m = found.best.rmse_m;
  out.overlap_scans = static_cast<int>(scans.poses.size());
  out.message = "inlier share " + fmt(found.best.share) + " within 0.1 m, rmse " + fmt(found.best.rmse_m * 1000, 1) +
                " mm";
  return out;
}

// Occupied directions of a set of unit normals (either sign): a latitude-longitude grid of
// `cell_deg` cells, each occupied cell dilated by one cell.
class DirectionSet {
 public:
  DirectionSet(const Eigen::Matrix3Xd& normals, double cell_deg) : cell_(cell_deg * kDeg) {
    rows_ = static_cast<int>(std::ceil(M_PI / cell_));
    cols_ = static_cast<int>(std::ceil(2.0 * M_PI / cell_));
    std::vector<char> hit(static_cast<std::size_t>(rows_ * cols_), 0);
    for (Eigen::Index i = 0; i < normals.cols(); ++i) {
      if (normals.col(i).squaredNorm() < 0.5) continue;
      hit[cell(normals.col(i))] = 1;
      hit[cell(-normals.col(i))] = 1;
    }
    occupied_.assign(hit.size(), 0);
    for (int r = 0; r < rows_; ++r)
      for (int c = 0; c < cols_; ++c) {
        if (!hit[static_cast<std::size_t>(r * cols_ + c)]) continue;
        for (int dr = -1; dr <= 1; ++dr)
          for (int dc = -1; dc <= 1; ++dc) {
            const int rr = std::clamp(r + dr, 0, rows_ - 1), cc = (c + dc + cols_) % cols_;
            occupied_[static_cast<std::size_t>(rr * cols_ + cc)] = 1;
          }
      }
  }
  bool contains(const Vec3& n) const { return occupied_[cell(n)] != 0; }

 private:
  std::size_t cell(const Vec3& n) const {
    const int r = std::clamp(static_cast<int>(std::acos(std::clamp(n.z(), -1.0, 1.0)) / cell_), 0, rows_ - 1);
    const int c = std::clamp(static_cast<int>((std::atan2(n.y(), n.x()) + M_PI) / cell_), 0, cols_ - 1);
    return static_cast<std::size_t>(r * cols_ + c);
  }
  double cell_;
  int rows_ = 0, cols_ = 0;
  std::vector<char> occupied_;
};

// Rotation candidates for X when the motions cannot give one (the lidar's own odometry slipped):
// surface normals do not depend on the translation, so every rotation R of a cubic grid over all
// of SO(3) is scored by the share of the lidar's planar normals, from keyframes spread over the
// sweep and turned into the world by R_W_B(j) R, that point along a direction the base map has
// (DirectionSet). A room's normals are symmetric under some turns, so the best `count` local
// maxima at least `separation_deg` apart are returned, for the overlap fit to tell apart.
std::vector<Mat3> normalRotationCandidates(const KeyframedCapture& cap, int k, const BaseMap& map,
                                           const InitialGuessSettings& s) {
  const KeyframedLidar& l = cap.lidars[k];
  const DirectionSet base(map.normals, s.normal_search_cell_deg);
  std::vector<Vec3> local;     // lidar normals, lidar frame
  std::vector<Mat3> to_world;  // R_W_B(j) of the keyframe each came from
  for (const std::size_t i : spread(l.scans.size(), s.normal_search_keyframes)) {
    const Eigen::Matrix3Xf pts = voxelDownsample(l.scans[i].points, 0.2);
    const NearestNeighbors tree(pts);
    const Eigen::Matrix3Xd n = planarNormals(pts, tree, 12);
    const Eigen::Index stride = std::max<Eigen::Index>(1, n.cols() / 300);
    for (Eigen::Index c = 0; c < n.cols(); c += stride) {
      if (n.col(c).squaredNorm() < 0.5) continue;
      local.push_back(n.col(c));
      to_world.push_back(cap.T_W_B[l.keyframe[i]].linear());
    }
  }
  struct Scored {
    double score;
    Mat3 R;
  };
  std::vector<Scored> scored;
  const double step = s.normal_search_step_deg * kDeg;
  const int n = static_cast<int>(std::floor(M_PI / step));
  for (int a = -n; a <= n; ++a)
    for (int b = -n; b <= n; ++b)
      for (int c = -n; c <= n; ++c) {
        const Vec3 v = Vec3(a, b, c) * step;
        if (v.norm() > M_PI + 1e-9) continue;
        const Mat3 R = expSO3(v);
        int hits = 0;
        for (std::size_t q = 0; q < local.size(); ++q) hits += base.contains(to_world[q] * (R * local[q]));
        scored.push_back({local.empty() ? 0.0 : static_cast<double>(hits) / local.size(), R});
      }
  std::stable_sort(scored.begin(), scored.end(), [](const Scored& x, const Scored& y) { return x.score > y.score; });
  std::vector<Mat3> out;
  for (const Scored& c : scored) {
    if (static_cast<int>(out.size()) >= s.normal_search_candidates) break;
    bool far = true;
    for (const Mat3& R : out) far = far && Eigen::AngleAxisd(R.transpose() * c.R).angle() >= s.normal_search_separation_deg * kDeg;
    if (far) out.push_back(c.R);
  }
  return out;
}

// The dominant axis of a sequence of rotations: the largest eigenvector of sum w w^T over their
// rotation vectors w = Log(R), signed along their sum; nullopt when they barely rotate.
std::optional<Vec3> principalAxis(const std::vector<Mat3>& rotations) {
  Mat3 S = Mat3::Zero();
  for (const Mat3& R : rotations) {
    const Vec3 w = logSO3(R);
    S += w * w.transpose();
  }
  if (S.trace() < std::pow(1.0 * kDeg, 2)) return std::nullopt;
  const Eigen::SelfAdjointEigenSolver<Mat3> es(S);
  const Vec3 e = es.eigenvectors().col(2);
  double along = 0.0;
  for (const Mat3& R : rotations) along += e.dot(logSO3(R));
  return along < 0.0 ? Vec3(-e) : e;
}

}  // namespace

LidarInitialGuess estimateInitialExtrinsic(const KeyframedCapture& cap, int k, const std::optional<SE3>& prior,
                                           const InitialGuessSettings& s, const LogFn& log) {
  LidarInitialGuess out;
  if (k <= 0 || k >= static_cast<int>(cap.lidars.size())) {
    out.message = "lidar index out of range";
    return out;
  }
  const KeyframedLidar& l = cap.lidars[k];
  out.name = l.name;
  if (l.scans.empty()) {
    out.message = "no scans joined a keyframe";
    return out;
  }
  const BaseMap map = buildBaseMap(cap, s.base_map_voxel_m, s.overlap_icp.normal_neighbors);
  if (cap.T_W_B.size() <= 1 || l.scans.size() <= 1) return staticSearch(cap, k, prior, s, map, log);

  // 1. The lidar's own odometry over its keyframe scans. The first step's rotation has the base
  // step's angle (A X = X B conjugates A and B) about an unknown axis: candidates along 26 axes.
  OdometrySettings od = s.odometry;
  od.expected_step_angle_rad.assign(1, 0.0);
  for (std::size_t i = 1; i < l.scans.size(); ++i)
    od.expected_step_angle_rad.push_back(
        Eigen::AngleAxisd((cap.T_W_B[l.keyframe[i - 1]].inverse() * cap.T_W_B[l.keyframe[i]]).linear()).angle());
  {
    const double angle = od.expected_step_angle_rad[1];
    if (angle > 1.0 * kDeg) {
      for (int a = -1; a <= 1; ++a)
        for (int b = -1; b <= 1; ++b)
          for (int c = -1; c <= 1; ++c) {
            if (a == 0 && b == 0 && c == 0) continue;
            od.first_step_candidates.push_back(makeSE3(expSO3(Vec3(a, b, c).normalized() * angle), Vec3::Zero()));
          }
    }
  }
  const OdometryResult odo = scanToMapOdometry(l.scans, od, log, "odometry " + l.name);
  out.odometry_scans = static_cast<int>(odo.T_0_i.size());
  std::vector<SE3> T_W_B;
  std::vector<std::optional<SE3>> T_0_L;
  for (std::size_t i = 0; i < l.scans.size(); ++i) {
    T_W_B.push_back(cap.T_W_B[l.keyframe[i]]);
    T_0_L.push_back(i < odo.T_0_i.size() ? std::optional<SE3>(odo.T_0_i[i]) : std::nullopt);
  }
  // 2. Hand-eye, closed form then robust refinement.
  const std::vector<MotionPair> pairs = motionPairs(T_W_B, T_0_L, s.hand_eye);
  const HandEyeResult closed = solveHandEye(pairs, s.hand_eye);
  if (closed.status == HandEyeStatus::kTooFewPairs || closed.status == HandEyeStatus::kFailed) {
    out.message = "hand-eye: " + closed.message + (odo.ok ? "" : "; " + odo.message);
    out.hand_eye = closed;
    // With overlap, the static search over the scans still works.
    LidarInitialGuess st = staticSearch(cap, k, prior, s, map, log);
    st.message = out.message + "; fell back to the static search: " + st.message;
    return st;
  }
  HandEyeResult refined = refineHandEye(pairs, closed.X, s.hand_eye);
  if (refined.status == HandEyeStatus::kFailed) refined = closed;
  refined.X_closed_form = closed.X;
  out.hand_eye = refined;
  out.T_B_L = refined.X;
  if (log)
    log("initial guess " + l.name + ": hand-eye over " + std::to_string(pairs.size()) + " motion pairs, residual " +
        fmt(refined.rotation_rms_deg) + " deg / " + fmt(refined.translation_rms_m * 1000, 1) + " mm (" +
        closed.message + ")");

  // 3. Candidates. A turntable (or a vehicle on a plane) turns about one axis a, and A X = X B
  // then fixes the rotation about a only through the wobble and the translations, which can be
  // weak (mid100-avia: units 6 cm apart) or wrong where the lidar's odometry slipped: the hand-eye
  // may land anywhere on the circle R_a(phi) R_0, R_0 the smallest rotation taking the lidar's
  // sweep axis b onto a (A = X B X^-1 gives Log R_A = R_X Log R_B). So every phi on a grid is a
  // candidate beside the hand-eye result (candidate 0, preferred on ties), translation from the
  // hand-eye equations for that rotation; each is scored by how well the lidar's keyframe scans,
  // placed through T_W_B(j) X, fit the base map (searchCandidates).
  std::vector<SE3> candidates = {refined.X};
  std::vector<std::string> origin = {"hand-eye"};
  std::vector<Mat3> steps_A, steps_B;
  for (std::size_t i = 1; i < odo.T_0_i.size(); ++i) {
    steps_A.push_back((T_W_B[i - 1].inverse() * T_W_B[i]).linear());
    steps_B.push_back((odo.T_0_i[i - 1].inverse() * odo.T_0_i[i]).linear());
  }
  const std::optional<Vec3> axis_a = principalAxis(steps_A), axis_b = principalAxis(steps_B);
  if (axis_a && axis_b) {
    const Mat3 R0 = Eigen::Quaterniond::FromTwoVectors(*axis_b, *axis_a).toRotationMatrix();
    const int n = std::max(1, static_cast<int>(std::lround(360.0 / s.axis_search_step_deg)));
    for (int q = 0; q < n; ++q) {
      const Mat3 R = expSO3(*axis_a * (2.0 * M_PI * q / n)) * R0;
      Vec3 t = handEyeTranslation(pairs, R, Vec3::Zero());
      if (!t.allFinite() || t.norm() > s.max_rig_extent_m) t = Vec3::Zero();
      candidates.push_back(makeSE3(R, t));
      origin.push_back("sweep-axis search");
    }
  }
  // Odometry that slipped leaves a large hand-eye residual: then also the rotations whose normals
  // fit the base map's (translation from zero; the overlap fit's gate reaches the lever arm).
  const bool slipped = refined.rotation_rms_deg > s.max_hand_eye_rotation_rms_deg;
  if (slipped) {
    const std::vector<Mat3> by_normals = normalRotationCandidates(cap, k, map, s);
    for (const Mat3& R : by_normals) {
      candidates.push_back(makeSE3(R, Vec3::Zero()));
      origin.push_back("surface-normal search");
    }
    if (log)
      log("initial guess " + l.name + ": hand-eye residual " + fmt(refined.rotation_rms_deg) +
          " deg (the lidar's odometry slipped): " + std::to_string(by_normals.size()) +
          " rotations from the surface normals added");
  }
  const PlacedScans scans =
      placedScans(cap, k, s.overlap_keyframes, std::max(0.05, s.overlap_icp.source_voxel_m), 4000);
  const SearchResult found =
      searchCandidates(candidates, scans, map, s, std::size_t{0}, slipped ? 0.5 * s.max_rig_extent_m : 1.0);
  if (found.best.share < 0.0) {
    out.method = "hand-eye";
    out.ok = true;
    out.message = refined.message + "; " + closed.message + "; no overlap fit converged against the base map";
    return out;
  }
  // 4. The full overlap ICP from the winner (finer gate, more iterations).
  const SE3 start = found.best.X;
  const OverlapResult fit =
      overlapFit(scans.fine, scans.poses, map, start, s.overlap_icp.max_iterations,
                 s.overlap_icp.max_correspondence_distance_m, s.overlap_icp.min_correspondence_distance_m,
                 s.overlap_icp.huber_delta_m, 0.1);
  const bool keep_fit = fit.ok && fit.share >= found.best.share - 0.01 &&
                        rotationDistance(fit.X, start) < s.overlap_max_rotation_deg * kDeg &&
                        translationDistance(fit.X, start) < s.overlap_max_translation_m;
  const OverlapResult& final_fit = keep_fit ? fit : found.best;
  const bool from_hand_eye = found.winner == 0;
  out.method = from_hand_eye ? "hand-eye + overlap ICP" : "hand-eye + " + origin[found.winner] + " + overlap ICP";
  out.T_B_L = final_fit.X;
  out.overlap_rmse_m = final_fit.rmse_m;
  out.overlap_scans = static_cast<int>(scans.poses.size());
  out.score = final_fit.share;
  out.ok = true;
  out.message = refined.message + "; " + closed.message + "; " +
                (from_hand_eye ? std::string("hand-eye result fits best")
                               : "rotation from the " + origin[found.winner] + " (" +
                                     fmt(rotationDistance(found.best.X, refined.X) / kDeg, 1) +
                                     " deg from the hand-eye result, best of " + std::to_string(candidates.size()) +
                                     " candidates)") +
                "; overlap ICP over " + std::to_string(scans.poses.size()) + " scans, rmse " +
                fmt(final_fit.rmse_m * 1000, 1) + " mm, inlier share " + fmt(final_fit.share);
  if (refined.status == HandEyeStatus::kDegenerate) out.message += "; " + closed.message;
  return out;
}

std::vector<SE3> initialExtrinsics(const KeyframedCapture& cap, const InitialGuessSettings& s,
                                   const LogFn& log, std::vector<LidarInitialGuess>* details) {
  std::vector<SE3> out;
  const bool single_keyframe = cap.T_W_B.size() <= 1;
  for (std::size_t k = 0; k < cap.lidars.size(); ++k) {
    if (k == 0) {
      out.push_back(SE3::Identity());
      continue;
    }
    const std::optional<SE3>& prior = cap.lidars[k].initial_extrinsic;
    if (prior && !single_keyframe) {
      out.push_back(*prior);
      continue;
    }
    const LidarInitialGuess g = estimateInitialExtrinsic(cap, static_cast<int>(k), prior, s, log);
    if (!g.ok)
      throw Error(ErrorKind::kData, cap.source,
                  "lidars." + cap.lidars[k].name + ": the automatic initial guess failed: " + g.message +
                      "; give the CAD extrinsic {translation_m, rpy_deg}");
    if (log) log("initial guess " + g.name + " (" + g.method + "): " + g.message);
    if (details) details->push_back(g);
    out.push_back(g.T_B_L);
  }
  return out;
}

}  // namespace rigcal
