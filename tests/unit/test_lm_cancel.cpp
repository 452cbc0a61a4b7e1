// LmSettings::cancelled: polled before every iteration; true stops the solve with kCancelled at
// the last accepted state (the hook rigcal calibrate's Ctrl-C handling uses, docs/reliability.md).
#include <gtest/gtest.h>

#include "rigcal/core/solver.h"

namespace {

// c(x) = sum_i (x_i - 1)^4 over one 6-block: LM needs many iterations to reach x = 1.
class Quartic : public rigcal::LmObjective {
 public:
  Eigen::VectorXd x = Eigen::VectorXd::Zero(6);
  int linearizations = 0;
  int numParameters() const override { return 6; }
  void linearize(double* cost, Eigen::VectorXd* J, Eigen::MatrixXd* H) override {
    ++linearizations;
    const Eigen::ArrayXd e = x.array() - 1.0;
    *cost = e.pow(4).sum();
    *J = (4.0 * e.pow(3)).matrix();
    *H = (12.0 * e.square()).matrix().asDiagonal();
  }
  double costAfter(const Eigen::VectorXd& dx) override { return ((x + dx).array() - 1.0).pow(4).sum(); }
  void accept(const Eigen::VectorXd& dx) override { x += dx; }
};

}  // namespace

TEST(LmCancel, StopsBeforeTheIterationAfterTheFlagIsSet) {
  Quartic uncancelled;
  rigcal::LmSettings s;
  s.max_iterations = 50;
  const rigcal::LmResult full = rigcal::solveLm(uncancelled, s);
  ASSERT_GT(full.iterations, 5);

  Quartic objective;
  int polls = 0;
  s.cancelled = [&] { return ++polls > 3; };  // cancel before the fourth iteration
  const rigcal::LmResult r = rigcal::solveLm(objective, s);
  EXPECT_EQ(r.status, rigcal::LmStatus::kCancelled);
  EXPECT_EQ(r.iterations, 3);
  EXPECT_FALSE(r.converged());
  EXPECT_STREQ(rigcal::toString(r.status), "cancelled");
  EXPECT_LT(objective.x.minCoeff(), uncancelled.x.minCoeff());  // stopped short of the full solve
}

TEST(LmCancel, EmptyCallbackNeverCancels) {
  Quartic a, b;
  rigcal::LmSettings s;
  const rigcal::LmResult ra = rigcal::solveLm(a, s);
  s.cancelled = [] { return false; };
  const rigcal::LmResult rb = rigcal::solveLm(b, s);
  EXPECT_EQ(ra.status, rb.status);
  EXPECT_EQ(ra.iterations, rb.iterations);
  EXPECT_EQ(a.x, b.x);
}
