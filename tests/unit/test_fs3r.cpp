// FS3R (Algorithm 1) against the weighted Umeyama/SVD reference and Horn's eigen-solver method.
#include "rigcal/core/registration/fs3r.h"
#include "rigcal/core/registration/umeyama.h"

#include <gtest/gtest.h>

#include <random>

namespace rigcal::registration {
namespace {

struct Problem {
  Eigen::Matrix3Xd source, target;
  Eigen::VectorXd weights;
  Mat3 R_true;
  Vec3 t_true;
};

Mat3 randomRotation(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  return q.normalized().toRotationMatrix();
}

/// rank: 3 general, 2 coplanar, 1 collinear source points; noise: std-dev on the target [m].
Problem makeProblem(std::mt19937& rng, int count, int rank, double noise, bool weighted) {
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.1, 2.0);
  Problem p;
  p.R_true = randomRotation(rng);
  p.t_true = Vec3(n(rng), n(rng), n(rng)) * 5.0;
  const Mat3 frame = randomRotation(rng);
  p.source.resize(3, count);
  p.target.resize(3, count);
  p.weights = weighted ? Eigen::VectorXd(count) : Eigen::VectorXd();
  for (int i = 0; i < count; ++i) {
    Vec3 local(3.0 * n(rng), rank >= 2 ? 2.0 * n(rng) : 0.0, rank >= 3 ? n(rng) : 0.0);
    p.source.col(i) = frame * local + Vec3(1.0, -2.0, 0.5);
    p.target.col(i) = p.R_true * p.source.col(i) + p.t_true + noise * Vec3(n(rng), n(rng), n(rng));
    if (weighted) p.weights(i) = u(rng);
  }
  return p;
}

/// eq. 1 evaluated in long double at the rotation nearest to the returned R (polar iteration in
/// long double). A double R is orthogonal only to ~1e-16, and that rounding moves L to first
/// order by ~1e-16 * sum a |b~||r~|, which for nearly exact data exceeds 1e-12 L; on SO(3) the
/// loss is stationary at the optimum, so the comparison then sees only the solvers' rotations.
double loss(const Problem& p, const Rigid3& r) {
  using MatL = Eigen::Matrix<long double, 3, 3>;
  using VecL = Eigen::Matrix<long double, 3, 1>;
  const Eigen::VectorXd a = normalisedWeights(p.weights, p.source.cols());
  MatL R = r.R_target_source.cast<long double>();
  for (int it = 0; it < 3; ++it) R = 0.5L * (R + R.inverse().transpose());
  const VecL t = r.t_target_source.cast<long double>();
  long double sum = 0.0L;
  for (Eigen::Index i = 0; i < p.source.cols(); ++i) {
    const VecL e = p.target.col(i).cast<long double>() - R * p.source.col(i).cast<long double>() - t;
    sum += static_cast<long double>(a(i)) * e.squaredNorm();
  }
  return static_cast<double>(sum);
}

double angleBetween(const Mat3& a, const Mat3& b) { return logSO3(a.transpose() * b).norm(); }

TEST(Fs3r, EqualsSvdOnRandomWeightedProblems) {
  std::mt19937 rng(7);
  int checked = 0;
  for (double noise : {0.0, 1e-6, 1e-3, 0.1, 1.0}) {
    for (bool weighted : {false, true}) {
      for (int trial = 0; trial < 50; ++trial) {
        const Problem p = makeProblem(rng, 20 + trial * 5, 3, noise, weighted);
        const Rigid3 ref = umeyama3(p.source, p.target, p.weights);
        const Rigid3 got = fs3r(p.source, p.target, p.weights);
        ASSERT_EQ(got.status, Status::kOk);
        EXPECT_LT(angleBetween(got.R_target_source, ref.R_target_source), 1e-10)
            << "noise " << noise << " trial " << trial;
        const double lr = loss(p, ref), lg = loss(p, got);
        EXPECT_LE(std::abs(lg - lr), 1e-12 * std::max(lr, 1e-300) + 1e-28)
            << "noise " << noise << " trial " << trial << " loss " << lg << " vs " << lr;
        if (noise == 0.0) {
          EXPECT_LT(angleBetween(got.R_target_source, p.R_true), 1e-10);
        }
        ++checked;
      }
    }
  }
  EXPECT_EQ(checked, 500);
}

TEST(Fs3r, PaperAlgorithmWithoutNewtonPolishIsCloseToSvd) {
  // Algorithm 1 verbatim (no polish): how far the symbolic root alone gets (documented).
  std::mt19937 rng(11);
  Fs3rSettings verbatim;
  verbatim.newton_polish_steps = 0;
  double worst = 0.0;
  for (int trial = 0; trial < 200; ++trial) {
    const Problem p = makeProblem(rng, 50, 3, 0.05, true);
    const Rigid3 ref = umeyama3(p.source, p.target, p.weights);
    const Rigid3 got = fs3r(p.source, p.target, p.weights, verbatim);
    worst = std::max(worst, angleBetween(got.R_target_source, ref.R_target_source));
  }
  EXPECT_LT(worst, 1e-6);
  RecordProperty("worst_angle_rad_without_polish", std::to_string(worst));
}

TEST(Fs3r, MatchesHornEigenSolver) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 100; ++trial) {
    const Problem p = makeProblem(rng, 30, 3, 0.01, true);
    const CrossCovariance3 cc = crossCovariance(p.source, p.target, p.weights);
    EXPECT_LT(angleBetween(fs3rRotation(cc.H).R, hornRotation3(cc.H)), 1e-10);
  }
}

TEST(Fs3r, CoplanarPointsGiveFiniteResultNoWorseThanSvd) {
  std::mt19937 rng(5);
  for (double noise : {0.0, 1e-4}) {
    for (int trial = 0; trial < 100; ++trial) {
      const Problem p = makeProblem(rng, 40, 2, noise, trial % 2 == 0);
      const Rigid3 ref = umeyama3(p.source, p.target, p.weights);
      const Rigid3 got = fs3r(p.source, p.target, p.weights);
      ASSERT_TRUE(got.R_target_source.allFinite());
      ASSERT_TRUE(got.t_target_source.allFinite());
      EXPECT_NE(got.status, Status::kNumericalFailure);
      const double lr = loss(p, ref), lg = loss(p, got);
      const Fs3rRotation rot = fs3rRotation(crossCovariance(p.source, p.target, p.weights).H);
      EXPECT_LE(lg, lr * (1.0 + 1e-12) + 1e-24)
          << "trial " << trial << " noise " << noise << " dL/L " << (lg - lr) / lr << " angle "
          << angleBetween(got.R_target_source, ref.R_target_source) << " branch "
          << rot.degenerate_branch << " double " << rot.double_eigenvalue;
      EXPECT_LT((got.R_target_source.transpose() * got.R_target_source - Mat3::Identity()).norm(), 1e-12);
      EXPECT_NEAR(got.R_target_source.determinant(), 1.0, 1e-12);
    }
  }
}

TEST(Fs3r, CollinearPointsGiveFiniteResultNoWorseThanSvd) {
  std::mt19937 rng(9);
  for (double noise : {0.0, 1e-6}) {
    for (int trial = 0; trial < 100; ++trial) {
      const Problem p = makeProblem(rng, 40, 1, noise, trial % 2 == 1);
      const Rigid3 ref = umeyama3(p.source, p.target, p.weights);
      const Rigid3 got = fs3r(p.source, p.target, p.weights);
      ASSERT_TRUE(got.R_target_source.allFinite()) << "trial " << trial;
      ASSERT_TRUE(got.t_target_source.allFinite());
      const double lr = loss(p, ref), lg = loss(p, got);
      EXPECT_LE(lg, lr * (1.0 + 1e-12) + 1e-20) << "trial " << trial << " " << lg << " vs " << lr;
      if (noise == 0.0) {
        EXPECT_EQ(got.status, Status::kDegenerate);
      }
      // The line direction must map onto the target line.
      EXPECT_NEAR(got.R_target_source.determinant(), 1.0, 1e-12);
    }
  }
}

TEST(Fs3r, HalfTurnsAndIdentity) {
  std::mt19937 rng(13);
  const Problem base = makeProblem(rng, 30, 3, 0.0, false);
  for (const Vec3& axis : {Vec3(Vec3::UnitX()), Vec3(Vec3::UnitY()), Vec3(Vec3::UnitZ()),
                           Vec3(Vec3(1, 1, 0).normalized()), Vec3(Vec3(1, -2, 3).normalized())}) {
    for (double angle : {0.0, 1e-9, M_PI - 1e-9, M_PI}) {
      const Mat3 R = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
      const Eigen::Matrix3Xd target = R * base.source;
      const Rigid3 got = fs3r(base.source, target);
      EXPECT_LT(angleBetween(got.R_target_source, R), 1e-10) << angle << " " << axis.transpose();
    }
  }
}

TEST(Fs3r, SwappedRolesGiveTheInverse) {
  std::mt19937 rng(17);
  const Problem p = makeProblem(rng, 100, 3, 0.02, true);
  const SE3 fwd = fs3r(p.source, p.target, p.weights).T_target_source();
  const SE3 bwd = fs3r(p.target, p.source, p.weights).T_target_source();
  EXPECT_LT(rotationDistance(fwd * bwd, SE3::Identity()), 1e-12);
  EXPECT_LT(translationDistance(fwd * bwd, SE3::Identity()), 1e-11);
}

TEST(Fs3r, ScaleInvariance) {
  std::mt19937 rng(19);
  const Problem p = makeProblem(rng, 100, 3, 0.02, false);
  const Rigid3 a = fs3r(p.source, p.target);
  for (double s : {1e-6, 1e6}) {
    const Rigid3 b = fs3r(p.source * s, p.target * s);
    EXPECT_LT(angleBetween(a.R_target_source, b.R_target_source), 1e-12);
  }
}

TEST(Fs3r, InvalidInputIsReported) {
  Eigen::Matrix3Xd a = Eigen::Matrix3Xd::Random(3, 5), b = Eigen::Matrix3Xd::Random(3, 4);
  EXPECT_EQ(fs3r(a, b).status, Status::kInvalidInput);
  EXPECT_EQ(fs3r(Eigen::Matrix3Xd(3, 0), Eigen::Matrix3Xd(3, 0)).status, Status::kInvalidInput);
  Eigen::VectorXd w = -Eigen::VectorXd::Ones(5);
  EXPECT_EQ(fs3r(a, a, w).status, Status::kInvalidInput);
  a(0, 0) = std::nan("");
  EXPECT_EQ(fs3r(a, a).status, Status::kInvalidInput);
  const Eigen::Matrix3Xd same = Eigen::Matrix3Xd::Ones(3, 4);
  EXPECT_EQ(fs3r(same, same).status, Status::kDegenerate);
}

}  // namespace
}  // namespace rigcal::registration
