// rigcal regress core logic (lib/pipeline/regress.h) on synthetic CalibrationResults: unchanged,
// one lidar rotated 0.3 deg, one shifted 1 cm, a change significant only in sigmas, lidars in one
// result only, and the definitions (rotation angle, lidar-origin shift, Mahalanobis with the summed
// covariances) against direct computations.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include "rigcal/core/calibration_result.h"
#include "rigcal/core/se3.h"
#include "rigcal/pipeline/regress.h"

using namespace rigcal;

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

Mat6 diagonalCovariance(double rot_sigma_rad, double trans_sigma_m) {
  Vec6 v;
  v << Vec3::Constant(rot_sigma_rad * rot_sigma_rad), Vec3::Constant(trans_sigma_m * trans_sigma_m);
  return v.asDiagonal();
}

// Four lidars on a car roof; covariances of a good calibration (0.01 deg, 1 mm).
CalibrationResult rig() {
  CalibrationResult r;
  r.base_lidar = "top";
  const char* names[] = {"top", "front", "left", "right"};
  const Vec3 t[] = {Vec3::Zero(), Vec3(1.2, 0.0, -0.4), Vec3(0.1, 0.7, -0.3), Vec3(0.1, -0.7, -0.3)};
  const Vec3 rpy_deg[] = {Vec3::Zero(), Vec3(0, 5, 0), Vec3(0, 0, 90), Vec3(2, 0, -90)};
  for (int k = 0; k < 4; ++k) {
    LidarResult l;
    l.name = names[k];
    l.T_base_lidar = makeSE3(rotationFromRpy(rpy_deg[k] * kDeg), t[k]);
    if (k > 0) l.covariance = diagonalCovariance(0.01 * kDeg, 0.001);
    r.lidars.push_back(l);
  }
  return r;
}

LidarResult& lidar(CalibrationResult& r, const std::string& name) {
  for (auto& l : r.lidars)
    if (l.name == name) return l;
  throw std::runtime_error("no lidar " + name);
}

const LidarRegression& row(const RegressReport& r, const std::string& name) {
  for (const auto& l : r.lidars)
    if (l.name == name) return l;
  throw std::runtime_error("no row " + name);
}

}  // namespace

TEST(Regress, IdenticalResultsAreWithin) {
  const CalibrationResult a = rig();
  const RegressReport rep = compareResults(a, a);
  ASSERT_TRUE(rep.ok) << rep.error;
  ASSERT_EQ(rep.lidars.size(), 4u);
  EXPECT_EQ(rep.moved_count, 0);
  EXPECT_FALSE(rep.anyMoved());
  for (const auto& l : rep.lidars) {
    EXPECT_EQ(l.presence, LidarPresence::kBoth);
    EXPECT_FALSE(l.moved) << l.name;
    EXPECT_EQ(l.rotation_deg, 0.0);
    EXPECT_EQ(l.translation_m, 0.0);
    EXPECT_EQ(l.d.norm(), 0.0);
  }
  // The base lidar has no covariance (it defines the frame): no sigma test for it.
  EXPECT_FALSE(row(rep, "top").has_covariance);
  EXPECT_TRUE(std::isnan(row(rep, "top").mahalanobis));
  EXPECT_TRUE(row(rep, "left").has_covariance);
}

TEST(Regress, RotationOfOneMountByPointThreeDegreesFlagsOnlyThatLidar) {
  const CalibrationResult a = rig();
  CalibrationResult b = a;
  // The left mount turns 0.3 deg about an oblique axis through the lidar's own origin.
  LidarResult& left = lidar(b, "left");
  const Vec3 axis = Vec3(0.3, -0.5, 0.8).normalized();
  left.T_base_lidar.linear() = expSO3(0.3 * kDeg * axis) * left.T_base_lidar.linear();

  const RegressReport rep = compareResults(a, b);
  ASSERT_TRUE(rep.ok) << rep.error;
  EXPECT_EQ(rep.moved_count, 1);
  for (const auto& l : rep.lidars) EXPECT_EQ(l.moved, l.name == "left") << l.name;
  const LidarRegression& r = row(rep, "left");
  EXPECT_NEAR(r.rotation_deg, 0.3, 1e-9);
  EXPECT_TRUE(r.exceeds_rotation);
  // The origin did not move: the translation criterion measures t_c - t_b, not d_t.
  EXPECT_LT(r.translation_m, 1e-12);
  EXPECT_FALSE(r.exceeds_translation);
  EXPECT_GT(r.d.tail<3>().norm(), 1e-3);  // d_t = t_c - Exp(d_r) t_b is not zero for an offset lidar
  // d_r is the rotation vector applied on the left.
  EXPECT_LT((r.d.head<3>() - 0.3 * kDeg * axis).norm(), 1e-12);
  // 0.3 deg against combined sigmas of sqrt(2) x 0.01 deg per axis: far beyond 5 sigmas.
  EXPECT_TRUE(r.exceeds_sigma);
  EXPECT_GT(r.mahalanobis, 15.0);
}

TEST(Regress, TranslationOfOneMountByOneCentimetreFlagsOnlyThatLidar) {
  const CalibrationResult a = rig();
  CalibrationResult b = a;
  const Vec3 shift = 0.01 * Vec3(0.6, 0.0, -0.8);
  lidar(b, "front").T_base_lidar.translation() += shift;

  const RegressReport rep = compareResults(a, b);
  ASSERT_TRUE(rep.ok) << rep.error;
  EXPECT_EQ(rep.moved_count, 1);
  for (const auto& l : rep.lidars) EXPECT_EQ(l.moved, l.name == "front") << l.name;
  const LidarRegression& r = row(rep, "front");
  EXPECT_NEAR(r.translation_m, 0.01, 1e-12);
  EXPECT_LT((r.translation_delta_m - shift).norm(), 1e-12);
  EXPECT_TRUE(r.exceeds_translation);
  EXPECT_FALSE(r.exceeds_rotation);
  EXPECT_LT(r.rotation_deg, 1e-9);
  // Diagonal S: the Mahalanobis distance is the root sum of squared per-axis z.
  const double s = std::sqrt(2.0) * 0.001;
  EXPECT_NEAR(r.mahalanobis, 0.01 / s, 1e-6);
  EXPECT_NEAR(r.z(3), shift.x() / s, 1e-6);
  EXPECT_NEAR(r.z(5), shift.z() / s, 1e-6);
  // 6 mm / 1.41 mm = 4.2 sigmas along x, 8 mm / 1.41 mm = 5.7 along z: only z beyond 5.
  EXPECT_EQ(r.significant_axes, (std::vector<std::string>{"tz"}));
}

TEST(Regress, MovesBelowTheTolerancesAreCaughtOnlyBySigmas) {
  CalibrationResult a = rig();
  CalibrationResult b = a;
  // 3 mm along y: within the 5 mm tolerance, 3 / (sqrt 2 x 1 mm) = 2.1 sigmas.
  lidar(b, "right").T_base_lidar.translation().y() += 0.003;
  RegressReport rep = compareResults(a, b);
  EXPECT_EQ(rep.moved_count, 0);
  EXPECT_NEAR(row(rep, "right").mahalanobis, 0.003 / (std::sqrt(2.0) * 0.001), 1e-6);

  // The same move with ten times tighter covariances is 21 sigmas: moved, by the sigma test alone.
  for (CalibrationResult* r : {&a, &b})
    for (auto& l : r->lidars) l.covariance /= 100.0;
  rep = compareResults(a, b);
  EXPECT_EQ(rep.moved_count, 1);
  const LidarRegression& r = row(rep, "right");
  EXPECT_TRUE(r.moved);
  EXPECT_TRUE(r.exceeds_sigma);
  EXPECT_FALSE(r.exceeds_translation);
  EXPECT_EQ(r.significant_axes, (std::vector<std::string>{"ty"}));

  RegressSettings off;
  off.sigma_k = 0.0;
  rep = compareResults(a, b, off);
  EXPECT_EQ(rep.moved_count, 0);
  EXPECT_TRUE(row(rep, "right").significant_axes.empty());
}

TEST(Regress, MahalanobisUsesTheSumOfBothFullCovariances) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  LidarResult b, c;
  b.name = c.name = "x";
  Mat6 A, B;
  for (int i = 0; i < 36; ++i) {
    A(i / 6, i % 6) = 1e-3 * n(rng);
    B(i / 6, i % 6) = 1e-3 * n(rng);
  }
  b.covariance = A * A.transpose() + 1e-8 * Mat6::Identity();
  c.covariance = B * B.transpose() + 1e-8 * Mat6::Identity();
  Vec6 d;
  for (int i = 0; i < 6; ++i) d(i) = 1e-3 * n(rng);
  b.T_base_lidar = makeSE3(rotationFromRpy(Vec3(0.1, -0.2, 0.3)), Vec3(0.5, -0.4, 0.2));
  c.T_base_lidar = boxplus(b.T_base_lidar, d);
  const LidarRegression r = compareLidar(b, c, RegressSettings{});
  const Mat6 S = b.covariance + c.covariance;
  EXPECT_LT((r.d - d).norm(), 1e-12);
  EXPECT_NEAR(r.mahalanobis, std::sqrt(d.dot(S.ldlt().solve(d))), 1e-9 * r.mahalanobis);
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(r.z(i), d(i) / std::sqrt(S(i, i)), 1e-12 * std::abs(r.z(i)) + 1e-15);
    EXPECT_LE(std::abs(r.z(i)), r.mahalanobis + 1e-12);  // a marginal never exceeds the joint
  }
}

// The sensors' intrinsic errors (the consider term) are common to two captures of the same rig and
// cancel in d: the sigma test leaves them out; each term's own distance is reported beside it.
TEST(Regress, ConsiderTermsCancelBetweenCapturesAndEachTermHasItsDistance) {
  LidarResult b, c;
  b.name = c.name = "x";
  const Mat6 point = diagonalCovariance(0.01 * kDeg, 0.001), jack = diagonalCovariance(0.02 * kDeg, 0.002);
  const Mat6 consider = diagonalCovariance(1.0 * kDeg, 0.1);
  for (LidarResult* l : {&b, &c}) {
    l->covariance_point_noise = point;
    l->covariance_jackknife = jack;
    l->covariance_consider = consider;
    l->covariance = point + jack + consider;  // any S that contains C
  }
  Vec6 d;
  d << 0.03 * kDeg, 0.0, 0.0, 0.0, 0.004, 0.0;
  b.T_base_lidar = makeSE3(rotationFromRpy(Vec3(0.1, -0.2, 0.3)), Vec3(0.5, -0.4, 0.2));
  c.T_base_lidar = boxplus(b.T_base_lidar, d);
  const LidarRegression r = compareLidar(b, c, RegressSettings{});
  const Mat6 S = 2.0 * (point + jack);
  EXPECT_NEAR(r.mahalanobis, std::sqrt(d.dot(S.ldlt().solve(d))), 1e-9 * r.mahalanobis);
  EXPECT_GT(r.mahalanobis, 1.0);  // with C in S it would be ~0.03
  const Mat6 per_term[4] = {2.0 * point, 2.0 * jack, Mat6::Zero(), 2.0 * consider};
  for (int t = 0; t < 4; ++t) {
    if (t == 2) {
      EXPECT_TRUE(std::isnan(r.term_mahalanobis[t])) << kCovarianceTermNames[t];
      continue;
    }
    EXPECT_NEAR(r.term_mahalanobis[t], std::sqrt(d.dot(per_term[t].ldlt().solve(d))), 1e-9 * r.term_mahalanobis[t])
        << kCovarianceTermNames[t];
  }
}

TEST(Regress, LidarsInOneResultOnlyCountAsMoved) {
  const CalibrationResult a = rig();
  CalibrationResult b = a;
  b.lidars.erase(b.lidars.begin() + 2);  // "left" removed
  LidarResult rear = b.lidars.back();
  rear.name = "rear";
  b.lidars.push_back(rear);

  const RegressReport rep = compareResults(a, b);
  ASSERT_TRUE(rep.ok) << rep.error;
  ASSERT_EQ(rep.lidars.size(), 5u);
  EXPECT_EQ(rep.moved_count, 2);
  EXPECT_EQ(row(rep, "left").presence, LidarPresence::kBaselineOnly);
  EXPECT_TRUE(row(rep, "left").moved);
  EXPECT_EQ(row(rep, "rear").presence, LidarPresence::kCandidateOnly);
  EXPECT_TRUE(row(rep, "rear").moved);
  EXPECT_EQ(rep.lidars.back().name, "rear");  // baseline order, then the candidate's new lidars
  for (const char* same : {"top", "front", "right"}) EXPECT_FALSE(row(rep, same).moved) << same;
}

TEST(Regress, IncomparableResultsAndBadSettingsAreErrors) {
  const CalibrationResult a = rig();
  CalibrationResult b = a;
  b.base_lidar = "front";
  RegressReport rep = compareResults(a, b);
  EXPECT_FALSE(rep.ok);
  EXPECT_NE(rep.error.find("base_lidar differs"), std::string::npos) << rep.error;
  EXPECT_TRUE(rep.lidars.empty());

  b = a;
  b.lidars.push_back(b.lidars[1]);
  rep = compareResults(a, b);
  EXPECT_FALSE(rep.ok);
  EXPECT_NE(rep.error.find("'front' appears twice"), std::string::npos) << rep.error;

  RegressSettings bad;
  bad.rot_tol_deg = -1.0;
  std::string why;
  EXPECT_FALSE(bad.isValid(&why));
  EXPECT_NE(why.find("rot_tol_deg"), std::string::npos) << why;
  EXPECT_FALSE(compareResults(a, a, bad).ok);
  bad = RegressSettings{};
  bad.sigma_k = std::nan("");
  EXPECT_FALSE(compareResults(a, a, bad).ok);
  EXPECT_TRUE(RegressSettings{}.isValid());
}

TEST(Regress, TableNamesTheMovedLidarsOnly) {
  const CalibrationResult a = rig();
  CalibrationResult b = a;
  lidar(b, "left").T_base_lidar.translation().x() += 0.02;
  const std::string table = regressTable(compareResults(a, b), "A/results.yaml", "B/results.yaml");
  EXPECT_NE(table.find("1 of 4 lidars moved: left\n"), std::string::npos) << table;
  EXPECT_NE(table.find("MOVED (translation"), std::string::npos) << table;
  EXPECT_NE(table.find("A/results.yaml"), std::string::npos);
  const std::string same = regressTable(compareResults(a, a), "A", "A");
  EXPECT_NE(same.find("all 4 lidars within"), std::string::npos) << same;
  EXPECT_EQ(same.find("MOVED"), std::string::npos) << same;
}
