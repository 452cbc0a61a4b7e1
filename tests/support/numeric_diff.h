// Central finite differences through the [+] perturbation, the one helper every derivative test uses.
#pragma once

#include <Eigen/Core>

#include <functional>

namespace rigcal::test {

/// Gradient of f at 0 by the fourth-order central difference
/// (-f(2h) + 8 f(h) - 8 f(-h) + f(-2h)) / 12h: truncation O(h^4), so h can be large enough that
/// round-off in f (eigenvalues of clusters at tens of metres) does not dominate.
inline Eigen::VectorXd numericGradient(const std::function<double(const Eigen::VectorXd&)>& f, int n,
                                       double h = 1e-4) {
  Eigen::VectorXd g(n);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  for (int i = 0; i < n; ++i) {
    double fs[4];
    const double steps[4] = {2.0 * h, h, -h, -2.0 * h};
    for (int k = 0; k < 4; ++k) {
      x(i) = steps[k];
      fs[k] = f(x);
    }
    x(i) = 0.0;
    g(i) = (-fs[0] + 8.0 * fs[1] - 8.0 * fs[2] + fs[3]) / (12.0 * h);
  }
  return g;
}

/// Hessian of f at 0 by central differences of f (four-point formula per entry).
inline Eigen::MatrixXd numericHessian(const std::function<double(const Eigen::VectorXd&)>& f, int n,
                                      double h = 1e-4) {
  Eigen::MatrixXd H(n, n);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  const double f0 = f(x);
  for (int i = 0; i < n; ++i) {
    x(i) = h;
    const double fp = f(x);
    x(i) = -h;
    const double fm = f(x);
    x(i) = 0.0;
    H(i, i) = (fp - 2.0 * f0 + fm) / (h * h);
    for (int j = i + 1; j < n; ++j) {
      x(i) = h; x(j) = h;
      const double fpp = f(x);
      x(j) = -h;
      const double fpm = f(x);
      x(i) = -h;
      const double fmm = f(x);
      x(j) = h;
      const double fmp = f(x);
      x(i) = 0.0; x(j) = 0.0;
      H(i, j) = H(j, i) = (fpp - fpm - fmp + fmm) / (4.0 * h * h);
    }
  }
  return H;
}

/// Relative error ||a - b|| / max(||b||, floor).
inline double relativeError(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, double floor = 1e-12) {
  return (a - b).norm() / std::max(b.norm(), floor);
}

}  // namespace rigcal::test
