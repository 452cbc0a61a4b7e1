#include "rigcal/pipeline/uncertainty.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>

#include <Eigen/Cholesky>

#include "rigcal/core/parallel.h"

namespace rigcal {

namespace {
// An association variant is solved by Gauss-Newton steps from the reference until a step moves no
// parameter by more than this [rad or m] (at most resolve_iterations steps).
constexpr double kVariantStepTolerance = 1e-6;
// At most this many association variants run at once: each holds a grid and an association, so
// the step's memory stays within that of two variants whatever the thread count.
constexpr int kConcurrentVariants = 2;

// The LM's smallest diagonal damping, so that a direction the data does not constrain stays put.
void addSmallestDamping(Eigen::MatrixXd* H) {
  const double floor = 1e-9 * std::max(H->diagonal().cwiseAbs().maxCoeff(), 1e-300);
  H->diagonal() += (1e-6 * H->diagonal().cwiseAbs()).cwiseMax(floor);
}

// One damped Gauss-Newton step of the problem from the state.
Eigen::VectorXd newtonStep(RigProblem& problem, const RigState& state) {
  problem.updateWeights(state);
  double cost = 0.0;
  Eigen::VectorXd g;
  Eigen::MatrixXd H;
  problem.linearize(state, &cost, &g, &H);
  addSmallestDamping(&H);
  return -H.ldlt().solve(g);
}

RigState resolve(const Features& features, const RigState& start, int M, int K, const StageSettings& stage) {
  RigState s = start;
  runStage(Stage::kJoint, features, M, K, stage, &s);
  return s;
}
}  // namespace

UncertaintyTerms measureUncertainty(const UncertaintySettings& u, const Features& features,
                                    const RigState& state, int M, int K, const StageSettings& stage_in,
                                    double root_size_m, const AssociateVariantFn& associate,
                                    const std::vector<int>& index, Eigen::Index n) {
  const auto t0 = std::chrono::steady_clock::now();
  UncertaintyTerms out;
  StageSettings stage = stage_in;
  stage.lm.max_iterations = u.resolve_iterations;
  // The reference: the same re-solve on the unperturbed final association, so every variant
  // differs from it by its variation alone (not by what the last round had left to converge).
  const RigState ref = resolve(features, state, M, K, stage);
  ++out.solves;
  auto delta = [&](const RigState& s) { return extrinsicDifference(ref.T_B_L, s.T_B_L, index, n); };

  // Keyframe-block jackknife: contiguous blocks of keyframes (stops) left out in turn, each
  // solution one damped Newton step from the reference (the reference is the optimum of all
  // blocks, so the step is the first-order re-solve without block g). A capture of one keyframe
  // (static) has no keyframes to leave out: its blocks are sectors of the scene instead, the
  // features grouped by the azimuth of their centroid about the base lidar.
  const int G = M >= 2 ? std::min(u.jackknife_blocks, M) : u.jackknife_blocks;
  if (G >= 2 && (M >= 2 || features.size() >= static_cast<std::size_t>(4 * G))) {
    std::vector<int> sector;
    if (M < 2) {
      RigProblem p0(features, M, K, rigProblemSettings(stage));
      for (std::size_t i = 0; i < features.size(); ++i) {
        Vec3 origin = Vec3::Zero();
        const auto world = p0.worldClusters(ref, static_cast<int>(i), nullptr, &origin);
        const PointCluster merged = mergedCluster(world);
        const Vec3 c = origin + (merged.N > 0.0 ? Vec3(merged.v / merged.N) : Vec3::Zero());
        const double a = (std::atan2(c.y(), c.x()) + M_PI) / (2.0 * M_PI);
        sector.push_back(std::min(G - 1, static_cast<int>(a * G)));
      }
    }
    std::vector<Eigen::VectorXd> d;
    for (int g = 0; g < G; ++g) {
      RigProblemSettings ps = rigProblemSettings(stage);
      Features kept;
      if (M >= 2) {
        std::vector<char> drop(M, 0);
        for (int j = g * M / G; j < (g + 1) * M / G; ++j) drop[j] = 1;
        kept = withoutKeyframes(features, drop);
        ps.pose_free.assign(M, 1);
        ps.gauge_keyframe = -1;
        for (int j = 0; j < M; ++j) {
          if (drop[j]) ps.pose_free[j] = 0;
          else if (ps.gauge_keyframe < 0) ps.gauge_keyframe = j;
        }
      } else {
        for (std::size_t i = 0; i < features.size(); ++i)
          if (sector[i] != g) kept.push_back(features[i]);
      }
      RigProblem p(kept, M, K, ps);
      d.push_back(delta(p.plus(ref, newtonStep(p, ref))));
      ++out.linearisations;
    }
    out.jackknife = jackknifeCovariance(d);
  }

  // Association spread: the grid shifted, and the neighbouring root sizes. Each variant is solved
  // by Gauss-Newton steps from the reference until converged (a different association of the same
  // points moves the optimum by little, so two or three steps converge where LM's damped start
  // would take several).
  if (associate) {
    struct Variant {
      double root_size_m;
      Vec3 shift_m;
    };
    std::vector<Variant> variants;
    // Each fraction shifts the grid along x, y and z alone and along the diagonal: with the root
    // sizes, at least six variants, so the spread can have full rank (3 variants cover at most
    // 3 of the 6 directions of an extrinsic).
    const Vec3 shift_axes[4] = {Vec3::Ones(), Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ()};
    for (double sh : u.grid_shifts)
      for (const Vec3& axis : shift_axes) variants.push_back({root_size_m, sh * root_size_m * axis});
    for (double f : u.root_size_factors) variants.push_back({f * root_size_m, Vec3::Zero()});
    // The variants are independent, so they share the threads: a grid's insertion is serial, and
    // several variants at once keep every thread busy where one at a time would not. Association
    // and linearisation give the same bits for any thread count, so the spread does too.
    const int V = static_cast<int>(variants.size());
    const int at_once = std::max(1, std::min({stage.num_threads, V, kConcurrentVariants}));
    const int threads_each = std::max(1, stage.num_threads / at_once);
    std::vector<Eigen::VectorXd> d(variants.size());
    std::vector<int> steps(variants.size(), 0);
    std::vector<std::exception_ptr> failed(variants.size());
    parallelRanges(V, V, at_once, [&](int v, int, int) {
      try {
        const Variant& x = variants[static_cast<std::size_t>(v)];
        RigProblemSettings ps = rigProblemSettings(stage);
        ps.num_threads = threads_each;
        const Features features_v = associate(ref, x.root_size_m, x.shift_m, threads_each);
        RigProblem p(features_v, M, K, ps);  // holds a reference to the features
        RigState s = ref;
        for (int it = 0; it < u.resolve_iterations; ++it) {
          const Eigen::VectorXd dx = newtonStep(p, s);
          s = p.plus(s, dx);
          ++steps[static_cast<std::size_t>(v)];
          if (dx.cwiseAbs().maxCoeff() < kVariantStepTolerance) break;
        }
        d[static_cast<std::size_t>(v)] = delta(s);
      } catch (...) {
        failed[static_cast<std::size_t>(v)] = std::current_exception();
      }
    });
    for (const std::exception_ptr& e : failed)
      if (e) std::rethrow_exception(e);
    for (const int n : steps) out.linearisations += n;
    out.association = spreadCovariance(d);
  }

  // Consider term: every lidar's common beam errors at their 1-sigma, one at a time. The response
  // is the Gauss-Newton step of the perturbed problem from the reference, dx = -H^-1 (g_theta - g_0):
  // the first-order re-solve J_x_theta sigma_theta, at the cost of one linearisation.
  {
    const RigProblemSettings ps = rigProblemSettings(stage);
    RigProblem p0(features, M, K, ps);
    p0.updateWeights(ref);
    double cost = 0.0;
    Eigen::VectorXd g0;
    Eigen::MatrixXd H;
    p0.linearize(ref, &cost, &g0, &H);
    addSmallestDamping(&H);
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(H);
    std::vector<IntrinsicError> errors;
    constexpr double kDeg = M_PI / 180.0;
    if (u.consider_range_offset_m > 0.0) errors.push_back({u.consider_range_offset_m, 0.0, 0.0, 0.0});
    if (u.consider_range_scale > 0.0) errors.push_back({0.0, u.consider_range_scale, 0.0, 0.0});
    if (u.consider_elevation_deg > 0.0) errors.push_back({0.0, 0.0, u.consider_elevation_deg * kDeg, 0.0});
    if (u.consider_azimuth_deg > 0.0) errors.push_back({0.0, 0.0, 0.0, u.consider_azimuth_deg * kDeg});
    std::vector<Eigen::VectorXd> r;
    for (int k = 0; k < K; ++k) {
      for (const IntrinsicError& e : errors) {
        const Features perturbed = withIntrinsicError(features, k, e);
        RigProblem p(perturbed, M, K, ps);
        p.updateWeights(ref);
        Eigen::VectorXd g;
        p.linearize(ref, &cost, &g, nullptr);  // the gradient alone: H is the reference's
        const Eigen::VectorXd dx = -ldlt.solve(g - g0);
        r.push_back(delta(p0.plus(ref, dx)));
        ++out.linearisations;
      }
    }
    out.consider = considerCovariance(r);
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

std::string dominantTerm(const Mat6& point_noise, const Mat6& association, const Mat6& jackknife,
                         const Mat6& consider, double rot_lim, double trans_lim) {
  Vec6 lim;
  lim << rot_lim, rot_lim, rot_lim, trans_lim, trans_lim, trans_lim;
  const Vec6 w = lim.cwiseInverse().cwiseAbs2();
  const double t[4] = {point_noise.diagonal().dot(w), association.diagonal().dot(w), jackknife.diagonal().dot(w),
                       consider.diagonal().dot(w)};
  static const char* names[4] = {"point noise", "association", "scan-to-scan variation", "sensor intrinsics"};
  return names[std::max_element(t, t + 4) - t];
}

}  // namespace rigcal
