// Levenberg-Marquardt for the eigenvalue BA (BALM2 Algorithm 1), generic over an objective that
// provides the cost, its gradient and (exact) Hessian in a tangent of 6-vector blocks [rot; trans].
#pragma once

#include <functional>

#include <Eigen/Core>

#include <string>
#include <vector>

namespace rigcal {

/// What the solver needs of a problem. Parameters are blocks of 6 ([rad; m]).
class LmObjective {
 public:
  virtual ~LmObjective() = default;
  virtual int numParameters() const = 0;
  /// Cost, gradient J (n) and Hessian H (n x n) at the current state.
  virtual void linearize(double* cost, Eigen::VectorXd* J, Eigen::MatrixXd* H) = 0;
  /// Cost at the current state [+] dx, without changing the state.
  virtual double costAfter(const Eigen::VectorXd& dx) = 0;
  /// Moves the state to state [+] dx.
  virtual void accept(const Eigen::VectorXd& dx) = 0;
};

enum class DampingKind {
  kIdentity,  ///< H + u I (Algorithm 1)
  kDiagonal,  ///< H + u max(|diag(H)|, floor): |.| keeps D positive where diag(H) goes negative
};

struct LmSettings {
  int max_iterations = 30;              ///< solves, accepted or not
  double initial_damping = 0.01;        ///< u at start (Algorithm 1 line 1)
  DampingKind damping = DampingKind::kDiagonal;
  double diagonal_floor = 1e-6;         ///< floor of |diag(H)| for kDiagonal
  double max_damping = 1e16;            ///< beyond this the solve stops (no descent found)
  double step_tolerance_rad = 1e-6;     ///< stop when every block's rotation step is below [rad]
  double step_tolerance_m = 1e-6;       ///< ... and every block's translation step is below [m]
  double relative_cost_tolerance = 1e-8;   ///< stop when |dc| / c is below after an accepted step

  /// Polled before every iteration; returning true stops the solve with kCancelled (the state
  /// stays at the last accepted step). Empty: never. The caller decides what cancels (e.g. SIGINT).
  std::function<bool()> cancelled;
  /// True when every field is in range; else false with the reason in *why.
  bool isValid(std::string* why = nullptr) const;
};

enum class LmStatus {
  kConvergedStep,     ///< step below the tolerances
  kConvergedCost,     ///< relative cost change below the tolerance
  kMaxIterations,     ///< iteration budget used
  kDampingExhausted,  ///< no step reduced the cost even with maximal damping
  kNonFinite,         ///< cost, gradient or Hessian not finite
  kInvalidSettings,
  kNoParameters,
  kCancelled,         ///< LmSettings::cancelled returned true
};

const char* toString(LmStatus status);

struct LmResult {
  LmStatus status = LmStatus::kMaxIterations;
  int iterations = 0;                   ///< solves performed
  int accepted_steps = 0;
  double initial_cost = 0.0;
  double final_cost = 0.0;
  std::vector<double> cost_history;     ///< cost after each accepted step (first entry: initial)
  std::vector<double> iteration_time_s; ///< wall time of each iteration [s]
  std::string message;

  bool converged() const {
    return status == LmStatus::kConvergedStep || status == LmStatus::kConvergedCost ||
           status == LmStatus::kNoParameters;
  }
  std::string briefReport() const;
};

/// Runs Algorithm 1 on the objective, leaving it at the final state.
LmResult solveLm(LmObjective& objective, const LmSettings& settings);

}  // namespace rigcal
