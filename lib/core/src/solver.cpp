#include "rigcal/core/solver.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

namespace rigcal {

const char* toString(LmStatus s) {
  switch (s) {
    case LmStatus::kConvergedStep: return "converged (step)";
    case LmStatus::kConvergedCost: return "converged (cost)";
    case LmStatus::kMaxIterations: return "max iterations";
    case LmStatus::kCancelled: return "cancelled";
    case LmStatus::kDampingExhausted: return "damping exhausted";
    case LmStatus::kNonFinite: return "non-finite values";
    case LmStatus::kInvalidSettings: return "invalid settings";
    case LmStatus::kNoParameters: return "no free parameters";
  }
  return "unknown";
}

std::string LmResult::briefReport() const {
  std::ostringstream os;
  os << toString(status) << ": " << iterations << " iterations (" << accepted_steps
     << " accepted), cost " << initial_cost << " -> " << final_cost;
  if (!message.empty()) os << " (" << message << ")";
  return os.str();
}

namespace {

bool stepBelowTolerance(const Eigen::VectorXd& dx, const LmSettings& s) {
  for (Eigen::Index b = 0; b + 6 <= dx.size(); b += 6) {
    if (dx.segment<3>(b).norm() >= s.step_tolerance_rad) return false;
    if (dx.segment<3>(b + 3).norm() >= s.step_tolerance_m) return false;
  }
  return true;
}

// Smallest u with H + u D positive definite (times a margin), for n up to a few hundred.
double minimalDampingForPd(const Eigen::MatrixXd& H, const Eigen::VectorXd& D) {
  if (H.rows() > 800) return 0.0;
  const Eigen::VectorXd s = D.cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd S = s.asDiagonal() * H * s.asDiagonal();
  const double lmin = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(S, Eigen::EigenvaluesOnly).eigenvalues()(0);
  return lmin < 0.0 ? -4.0 * lmin : 0.0;
}

}  // namespace

LmResult solveLm(LmObjective& objective, const LmSettings& settings) {
  using Clock = std::chrono::steady_clock;
  LmResult result;
  std::string why;
  if (!settings.isValid(&why)) {
    result.status = LmStatus::kInvalidSettings;
    result.message = why;
    return result;
  }
  const int n = objective.numParameters();
  double cost = 0.0;
  Eigen::VectorXd J;
  Eigen::MatrixXd H;
  if (n == 0) {
    objective.linearize(&cost, &J, &H);
    result.status = LmStatus::kNoParameters;
    result.initial_cost = result.final_cost = cost;
    result.cost_history = {cost};
    return result;
  }

  double u = settings.initial_damping;  // Algorithm 1 line 1
  double nu = 2.0;
  bool need_linearize = true;
  Eigen::VectorXd Dvec(n);
  for (int it = 0; it < settings.max_iterations; ++it) {
    if (settings.cancelled && settings.cancelled()) {
      result.status = LmStatus::kCancelled;
      result.message = "cancelled before iteration " + std::to_string(it + 1);
      break;
    }
    const auto t0 = Clock::now();
    result.iterations = it + 1;
    if (need_linearize) {  // rejected steps do not recompute H
      objective.linearize(&cost, &J, &H);
      if (!std::isfinite(cost) || !J.allFinite() || !H.allFinite()) {
        result.status = LmStatus::kNonFinite;
        result.message = "cost, gradient or Hessian not finite at iteration " + std::to_string(it + 1);
        result.final_cost = cost;
        return result;
      }
      if (it == 0) {
        result.initial_cost = cost;
        result.cost_history.push_back(cost);
      }
      need_linearize = false;
      if (settings.damping == DampingKind::kDiagonal)
        Dvec = H.diagonal().cwiseAbs().cwiseMax(settings.diagonal_floor);
      else
        Dvec.setOnes();
    }
    // Line 9: (H + u D) dx = -J. An eigenvalue cost's H may be indefinite far from the optimum:
    // a system that is not positive definite raises u instead of being taken.
    Eigen::MatrixXd A = H;
    A.diagonal() += u * Dvec;
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(A);
    const bool pd = ldlt.info() == Eigen::Success && ldlt.isPositive() &&
                    (ldlt.vectorD().array() > 0.0).all();
    Eigen::VectorXd dx;
    double rho = -1.0;
    double new_cost = cost;
    if (pd) {
      dx = ldlt.solve(-J);
      if (dx.allFinite()) {
        new_cost = objective.costAfter(dx);
        const double predicted = 0.5 * (u * dx.dot(Dvec.cwiseProduct(dx)) - J.dot(dx));
        if (std::isfinite(new_cost) && predicted > 0.0) rho = (cost - new_cost) / predicted;
      }
    }
    if (rho > 0.0) {  // lines 12-14
      objective.accept(dx);
      ++result.accepted_steps;
      const double change = cost - new_cost;
      cost = new_cost;
      result.cost_history.push_back(cost);
      u *= std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * rho - 1.0, 3));
      nu = 2.0;
      need_linearize = true;
      result.iteration_time_s.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
      if (stepBelowTolerance(dx, settings)) {
        result.status = LmStatus::kConvergedStep;
        break;
      }
      if (change <= settings.relative_cost_tolerance * std::max(cost, 1e-300)) {
        result.status = LmStatus::kConvergedCost;
        break;
      }
    } else {  // lines 15-16
      result.iteration_time_s.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
      if (pd && dx.allFinite() && stepBelowTolerance(dx, settings)) {
        // The model asks for a step below the tolerances that no longer lowers the cost:
        // round-off level, i.e. converged.
        result.status = LmStatus::kConvergedStep;
        break;
      }
      if (pd) {
        u *= nu;  // a step that did not lower the cost: Nielsen's increase
        nu *= 2.0;
      } else {
        // Indefinite system: jump to the damping that makes it positive definite, from the
        // smallest eigenvalue of D^-1/2 H D^-1/2 (cheap next to the linearisation for the
        // sizes solved densely), instead of doubling towards it one solve at a time.
        u = std::max(10.0 * u, minimalDampingForPd(H, Dvec));
      }
      if (u > settings.max_damping) {
        result.status = LmStatus::kDampingExhausted;
        result.message = "no cost-reducing step up to damping " + std::to_string(settings.max_damping);
        break;
      }
    }
    if (it + 1 == settings.max_iterations) result.status = LmStatus::kMaxIterations;
  }
  result.final_cost = cost;
  return result;
}

}  // namespace rigcal
