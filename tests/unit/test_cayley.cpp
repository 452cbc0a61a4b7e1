// Cayley n-D registration (eq. 10-17) against the SVD reference, its pseudo-inverse branch and
// its covariance (eq. 30-41) against Monte Carlo.
#include "rigcal/core/registration/cayley.h"
#include "rigcal/core/registration/umeyama.h"

#include <gtest/gtest.h>

#include <Eigen/QR>

#include <random>

namespace rigcal::registration {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

MatrixXd randomRotation(std::mt19937& rng, int n) {
  std::normal_distribution<double> g(0.0, 1.0);
  MatrixXd A(n, n);
  for (int i = 0; i < n * n; ++i) A(i) = g(rng);
  const Eigen::HouseholderQR<MatrixXd> qr(A);
  MatrixXd Q = qr.householderQ();
  const MatrixXd Rr = qr.matrixQR().triangularView<Eigen::Upper>();
  for (int i = 0; i < n; ++i)
    if (Rr(i, i) < 0) Q.col(i) *= -1.0;  // Haar-uniform on O(n)
  if (Q.determinant() < 0) Q.col(0) *= -1.0;
  return Q;
}

MatrixXd gaussian(std::mt19937& rng, int rows, int cols, double stddev) {
  std::normal_distribution<double> g(0.0, stddev);
  MatrixXd A(rows, cols);
  for (int i = 0; i < rows * cols; ++i) A(i) = g(rng);
  return A;
}

/// eq. 3 in long double at the rotation nearest to R (polar iteration in long double), so that
/// the 1e-16 non-orthogonality of a double R does not move the loss to first order.
double lossAtRotation(const MatrixXd& src, const MatrixXd& dst, const VectorXd& wts, const MatrixXd& R_in) {
  using MatL = Eigen::Matrix<long double, Eigen::Dynamic, Eigen::Dynamic>;
  MatL R = R_in.cast<long double>();
  for (int it = 0; it < 3; ++it) R = 0.5L * (R + MatL(R.inverse().transpose()));
  const VectorXd w = normalisedWeights(wts, src.cols());
  const MatL s = src.cast<long double>(), t = dst.cast<long double>();
  const Eigen::Matrix<long double, Eigen::Dynamic, 1> wl = w.cast<long double>();
  const auto mb = (t * wl).eval(), mr = (s * wl).eval();
  const MatL e = (t.colwise() - mb) - R * (s.colwise() - mr);  // optimal t for this R
  long double sum = 0.0L;
  for (Eigen::Index i = 0; i < e.cols(); ++i) sum += wl(i) * e.col(i).squaredNorm();
  return static_cast<double>(sum);
}

struct NdProblem {
  MatrixXd source, target, R;
  VectorXd t, weights;
};

/// The paper's simulation (eq. 42): b_i = R r_i + t + eps_i, eps ~ N(0, density I) (density is a
/// variance, as in Tables I-VI).
NdProblem makeProblem(std::mt19937& rng, int n, int count, double density, bool weighted) {
  NdProblem p;
  p.R = randomRotation(rng, n);
  p.t = gaussian(rng, n, 1, 3.0);
  p.source = gaussian(rng, n, count, 1.0);
  p.target = (p.R * p.source).colwise() + p.t;
  p.target += gaussian(rng, n, count, std::sqrt(density));
  if (weighted) {
    std::uniform_real_distribution<double> u(0.2, 2.0);
    p.weights.resize(count);
    for (int i = 0; i < count; ++i) p.weights(i) = u(rng);
  }
  return p;
}

TEST(Cayley, SkewAndPMatricesFollowEq12And20) {
  std::mt19937 rng(1);
  for (int n = 2; n <= 7; ++n) {
    const VectorXd g = gaussian(rng, n * (n - 1) / 2, 1, 1.0);
    const VectorXd x = gaussian(rng, n, 1, 1.0);
    const MatrixXd G = skewFromVector(g, n);
    EXPECT_LT((G + G.transpose()).norm(), 1e-15);
    EXPECT_LT((G * x - cayleyP(x) * g).norm(), 1e-13);
    EXPECT_LT((vectorFromSkew(G) - g).norm(), 1e-15);
    const MatrixXd R = cayleyRotation(G);
    EXPECT_LT((R.transpose() * R - MatrixXd::Identity(n, n)).norm(), 1e-12);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
  }
}

TEST(Cayley, MatchesSvdLossForPaperDimensionsAndNoise) {
  std::mt19937 rng(42);
  double worst = 0.0;
  for (double density : {1e-15, 1e-11, 1e-8, 1e-5, 1e-2}) {
    for (int n = 3; n <= 30; ++n) {
      const NdProblem p = makeProblem(rng, n, 4 * n * n + 50, density, n % 2 == 0);
      const RigidN ref = umeyama(p.source, p.target, p.weights);
      const CayleyResult got = cayleyRegistration(p.source, p.target, p.weights);
      ASSERT_EQ(got.status, Status::kOk) << "n " << n;
      const double lr = lossAtRotation(p.source, p.target, p.weights, ref.R);
      const double lg = lossAtRotation(p.source, p.target, p.weights, got.R);
      const double rel = (lg - lr) / lr;
      worst = std::max(worst, std::abs(rel));
      EXPECT_LT(std::abs(rel), 1e-9) << "n " << n << " density " << density << " refinements "
                                     << got.refinements;
      EXPECT_LT((got.t - ref.t).norm(), 1e-6 * (1.0 + ref.t.norm()) + 10.0 * std::sqrt(density));
    }
  }
  RecordProperty("worst_relative_loss_difference", std::to_string(worst));
}

TEST(Cayley, DenseNormalEquationsEqualLyapunovSolve) {
  std::mt19937 rng(4);
  CayleySettings dense;
  dense.solve = CayleySolve::kDenseNormalEquations;
  for (int n : {2, 3, 4, 6, 10}) {
    const NdProblem p = makeProblem(rng, n, 200, 1e-3, true);
    const CayleyResult a = cayleyRegistration(p.source, p.target, p.weights);
    const CayleyResult b = cayleyRegistration(p.source, p.target, p.weights, dense);
    EXPECT_LT((a.R - b.R).norm(), 1e-10) << n;
    // One-shot (the paper's eq. 15-17) also agree between the two solves.
    CayleySettings one = dense;
    one.max_refinements = 0;
    CayleySettings one_l;
    one_l.max_refinements = 0;
    EXPECT_LT((cayleyRegistration(p.source, p.target, p.weights, one).g -
               cayleyRegistration(p.source, p.target, p.weights, one_l).g).norm(), 1e-9) << n;
  }
}

TEST(Cayley, OneShotSolutionIsExactWithoutNoiseAndRefinementOnlyImproves) {
  std::mt19937 rng(8);
  CayleySettings one;
  one.max_refinements = 0;
  for (int n : {3, 5, 8}) {
    NdProblem p = makeProblem(rng, n, 100, 0.0, false);
    const CayleyResult exact = cayleyRegistration(p.source, p.target, {}, one);
    EXPECT_LT((exact.R - p.R).norm(), 1e-8 * n) << n;  // (I+G) may be ill-conditioned for random R
    p = makeProblem(rng, n, 100, 1e-2, false);
    const double l_one = lossAtRotation(p.source, p.target, {}, cayleyRegistration(p.source, p.target, {}, one).R);
    const double l_ref = lossAtRotation(p.source, p.target, {}, cayleyRegistration(p.source, p.target).R);
    const double l_svd = lossAtRotation(p.source, p.target, {}, umeyama(p.source, p.target).R);
    EXPECT_GE(l_one, l_svd * (1.0 - 1e-12));
    EXPECT_LE(l_ref, l_one * (1.0 + 1e-12));
  }
}

TEST(Cayley, RotationOnlyModeFitsAboutTheOrigin) {
  std::mt19937 rng(12);
  const MatrixXd R = randomRotation(rng, 5);
  const MatrixXd src = gaussian(rng, 5, 50, 1.0);
  CayleySettings s;
  s.estimate_translation = false;
  const CayleyResult got = cayleyRegistration(src, R * src, {}, s);
  EXPECT_LT((got.R - R).norm(), 1e-10);
  EXPECT_LT(got.t.norm(), 1e-15);
}

TEST(Cayley, SingularHUsesThePseudoInverseAndStaysFinite) {
  std::mt19937 rng(5);
  // n = 4 with all points in a 2-D subspace: M has two zero eigenvalues, H one zero eigenvalue.
  const MatrixXd R = randomRotation(rng, 4);
  MatrixXd src = MatrixXd::Zero(4, 30);
  src.topRows(2) = gaussian(rng, 2, 30, 1.0);
  const MatrixXd dst = R * src;
  for (CayleySolve solve : {CayleySolve::kLyapunov, CayleySolve::kDenseNormalEquations}) {
    CayleySettings s;
    s.solve = solve;
    const CayleyResult got = cayleyRegistration(src, dst, {}, s);
    ASSERT_TRUE(got.R.allFinite());
    EXPECT_TRUE(got.pseudo_inverse);
    EXPECT_EQ(got.status, Status::kDegenerate);
    EXPECT_LT((got.R.transpose() * got.R - MatrixXd::Identity(4, 4)).norm(), 1e-10);
    EXPECT_LT(((got.R * src).colwise() + got.t - dst).norm(), 1e-9);  // data still fitted
  }
  // Two points in 3-D: collinear after centring.
  const MatrixXd two = gaussian(rng, 3, 2, 1.0);
  const CayleyResult got = cayleyRegistration(two, randomRotation(rng, 3) * two);
  EXPECT_TRUE(got.R.allFinite());
  EXPECT_EQ(got.status, Status::kDegenerate);
}

TEST(Cayley, InvalidInputIsReported) {
  EXPECT_EQ(cayleyRegistration(MatrixXd::Ones(3, 4), MatrixXd::Ones(3, 5)).status, Status::kInvalidInput);
  EXPECT_EQ(cayleyRegistration(MatrixXd::Ones(1, 4), MatrixXd::Ones(1, 4)).status, Status::kInvalidInput);
  CayleyPointCovariance bad;
  bad.target = {MatrixXd::Identity(2, 2)};
  EXPECT_EQ(cayleyRegistration(MatrixXd::Random(3, 4), MatrixXd::Random(3, 4), {}, {}, &bad).status,
            Status::kInvalidInput);
}

/// Left-tangent error [w; d_t] of an estimate against the nominal one (R = Exp(W) R_nom).
VectorXd tangentError(const CayleyResult& est, const CayleyResult& nom) {
  const int n = static_cast<int>(nom.R.rows());
  const int m = n * (n - 1) / 2;
  const MatrixXd D = est.R * nom.R.transpose();
  // First-order log on SO(n) is enough for errors of 1e-3: W = (D - D^T) / 2.
  const MatrixXd W = 0.5 * (D - D.transpose());
  VectorXd e(m + n);
  e.head(m) = vectorFromSkew(W);
  e.tail(n) = est.t - (MatrixXd::Identity(n, n) + W) * nom.t;
  return e;
}

void checkCovarianceAgainstMonteCarlo(int n, int count, int runs, std::uint32_t seed) {
  std::mt19937 rng(seed);
  const MatrixXd R = randomRotation(rng, n);
  const VectorXd t = gaussian(rng, n, 1, 2.0);
  // Anisotropic, off-centre source cloud; per-point anisotropic noise on both sets.
  MatrixXd src = gaussian(rng, n, count, 1.0);
  for (int k = 0; k < n; ++k) src.row(k) *= 0.5 + k;
  src.colwise() += VectorXd::LinSpaced(n, 1.0, 3.0);
  const MatrixXd dst = (R * src).colwise() + t;
  std::uniform_real_distribution<double> u(0.5, 2.0);
  VectorXd wts(count);
  for (int i = 0; i < count; ++i) wts(i) = u(rng);
  CayleyPointCovariance cov;
  std::vector<MatrixXd> Lb, Lr;
  for (int i = 0; i < count; ++i) {
    const MatrixXd Ab = gaussian(rng, n, n, 0.01), Ar = gaussian(rng, n, n, 0.005);
    cov.target.push_back(Ab * Ab.transpose() + 1e-5 * MatrixXd::Identity(n, n));
    cov.source.push_back(Ar * Ar.transpose() + 1e-5 * MatrixXd::Identity(n, n));
    Lb.push_back(cov.target.back().llt().matrixL());
    Lr.push_back(cov.source.back().llt().matrixL());
  }
  const CayleyResult nominal = cayleyRegistration(src, dst, wts, {}, &cov);
  ASSERT_EQ(nominal.status, Status::kOk);
  const int m = n * (n - 1) / 2;
  MatrixXd emp = MatrixXd::Zero(m + n, m + n);
  MatrixXd emp_R = MatrixXd::Zero(n, n);
  for (int run = 0; run < runs; ++run) {
    MatrixXd s = src, d = dst;
    for (int i = 0; i < count; ++i) {
      s.col(i) += Lr[i] * gaussian(rng, n, 1, 1.0);
      d.col(i) += Lb[i] * gaussian(rng, n, 1, 1.0);
    }
    const CayleyResult est = cayleyRegistration(s, d, wts);
    const VectorXd e = tangentError(est, nominal);
    emp += e * e.transpose();
    const MatrixXd dR = est.R - nominal.R;
    emp_R += dR * dR.transpose();
  }
  emp /= runs;
  emp_R /= runs;
  const MatrixXd& pred = nominal.cov_tangent;
  const double err_rot = (emp.topLeftCorner(m, m) - pred.topLeftCorner(m, m)).norm() /
                         pred.topLeftCorner(m, m).norm();
  const double err_t = (emp.bottomRightCorner(n, n) - pred.bottomRightCorner(n, n)).norm() /
                       pred.bottomRightCorner(n, n).norm();
  const double err_all = (emp - pred).norm() / pred.norm();
  const double err_R_paper = (emp_R - nominal.cov_R_paper).norm() / nominal.cov_R_paper.norm();
  EXPECT_LT(err_rot, 0.15) << "n " << n;
  EXPECT_LT(err_t, 0.15) << "n " << n;
  EXPECT_LT(err_all, 0.15) << "n " << n;
  EXPECT_LT(err_R_paper, 0.15) << "n " << n;
  ::testing::Test::RecordProperty("n" + std::to_string(n) + "_frobenius_rel_err_rot", std::to_string(err_rot));
  ::testing::Test::RecordProperty("n" + std::to_string(n) + "_frobenius_rel_err_t", std::to_string(err_t));
  ::testing::Test::RecordProperty("n" + std::to_string(n) + "_frobenius_rel_err_paper_R", std::to_string(err_R_paper));
  std::printf("n=%d: rel Frobenius error rot %.3f  t %.3f  joint %.3f  eq.40 Sigma_R %.3f\n", n, err_rot,
              err_t, err_all, err_R_paper);
}

TEST(Cayley, CovarianceMatchesMonteCarloN3) { checkCovarianceAgainstMonteCarlo(3, 60, 500, 21); }
TEST(Cayley, CovarianceMatchesMonteCarloN6) { checkCovarianceAgainstMonteCarlo(6, 120, 500, 22); }

TEST(Cayley, DesignCovarianceIsTheSo3Tangent) {
  // For n = 3 the eq. 12 ordering maps to hat(): G(g) = hat(so3FromCayleyOrder(g)).
  const Eigen::Vector3d g(0.3, -0.2, 0.7);
  EXPECT_LT((skewFromVector(g, 3) - hat(so3FromCayleyOrder(g))).norm(), 1e-15);
}

}  // namespace
}  // namespace rigcal::registration
