#include "rigcal/pipeline/calibrate.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <thread>

#include "rigcal/core/cost.h"
#include "rigcal/core/noise_estimate.h"
#include "rigcal/core/voxel/association.h"
#include "rigcal/core/error.h"
#include "rigcal/pipeline/initial_guess.h"
#include "rigcal/pipeline/map_quality.h"
#include "rigcal/pipeline/trajectory_check.h"
#include "rigcal/pipeline/uncertainty.h"

namespace rigcal {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// RMS thickness sqrt(cost / N) of every feature seen by two or more scans, at a state.
std::vector<double> featureThickness(const RigProblem& problem, const RigState& state) {
  std::vector<double> out;
  for (std::size_t i = 0; i < problem.features().size(); ++i) {
    const auto world = problem.worldClusters(state, static_cast<int>(i));
    if (world.size() < 2) continue;
    const PointCluster merged = mergedCluster(world);
    out.push_back(std::sqrt(std::max(0.0, featureCost(problem.features()[i].kind, merged)) / merged.N));
  }
  return out;
}

double overallRms(const ResidualStats& r) {
  double s = 0.0, n = 0.0;
  for (std::size_t k = 0; k < r.points.size(); ++k) {
    s += r.sum_sq_m2[k];
    n += r.points[k];
  }
  return n > 0.0 ? std::sqrt(s / n) : 0.0;
}

// The automatic estimates' parts, summed by name over the lidars (first-seen order).
std::vector<StageTiming> partsOverLidars(const std::vector<LidarInitialGuess>& guesses) {
  std::vector<StageTiming> out;
  for (const LidarInitialGuess& g : guesses)
    for (const StageTiming& t : g.timing) {
      auto it = std::find_if(out.begin(), out.end(), [&](const StageTiming& o) { return o.name == t.name; });
      if (it == out.end()) out.push_back(t);
      else it->seconds += t.seconds;
    }
  return out;
}

void throwIfCancelled(const CancelFn& cancelled, const std::string& where) {
  if (cancelled && cancelled()) throw Error(ErrorKind::kInterrupted, "interrupted " + where);
}

std::string fmt(double v, int precision = 4) {
  std::ostringstream os;
  os.precision(precision);
  os << v;
  return os.str();
}

}  // namespace

MergedClouds mergeClouds(const KeyframedCapture& capture, const std::vector<SE3>& T_W_B,
                             const std::vector<SE3>& T_B_L, std::size_t max_points) {
  MergedClouds m;
  std::size_t total = 0;
  for (const auto& l : capture.lidars) {
    m.lidar_names.push_back(l.name);
    for (const auto& s : l.scans) total += s.size();
  }
  const std::size_t stride = std::max<std::size_t>(1, (total + max_points - 1) / std::max<std::size_t>(max_points, 1));
  for (std::size_t k = 0; k < capture.lidars.size(); ++k) {
    const auto& l = capture.lidars[k];
    for (std::size_t i = 0; i < l.scans.size(); ++i) {
      const Scan& s = l.scans[i];
      const Eigen::Isometry3f G = (T_W_B[l.keyframe[i]] * T_B_L[k]).cast<float>();
      const Eigen::Index n = static_cast<Eigen::Index>((s.size() + stride - 1) / stride);
      Eigen::Matrix3Xf p(3, n);
      std::vector<float> intensity;
      for (Eigen::Index c = 0; c < n; ++c) {
        p.col(c) = G * s.points.col(c * static_cast<Eigen::Index>(stride));
        if (!s.intensity.empty()) intensity.push_back(s.intensity[c * stride]);
      }
      m.append(p, static_cast<std::int32_t>(k), intensity);
    }
  }
  return m;
}

CalibrationRun calibrate(Capture capture, const CalibrateSettings& settings, const LogFn& log) {
  if (std::string why; !settings.isValid(&why)) throw Error(ErrorKind::kUsage, "invalid settings: " + why);
  const auto t_start = Clock::now();
  CalibrationRun run;
  CalibrationResult& result = run.result;
  run.capture = keyframeCapture(std::move(capture), settings, log);
  const KeyframedCapture& cap = run.capture;
  result.runtime.push_back({"keyframes, initial trajectory", since(t_start)});
  const int M = static_cast<int>(cap.keyframe_stamps_ns.size());
  const int K = static_cast<int>(cap.lidars.size());
  if (log) log("keyframes: " + std::to_string(M) + " (trajectory from " + cap.trajectory_source + ")");

  // Initial state.
  RigState initial;
  initial.T_W_B = cap.T_W_B;
  std::vector<double> sigma(K);
  std::vector<bool> noise_given(K);
  VoxelSettings vs = settings.association;
  vs.num_threads = settings.num_threads;
  vs.noise_models.clear();
  // Only the final association's features enter the covariance: the schedule's and the
  // uncertainty variants' (finest, below) are solved alone and go without noise moments.
  vs.noise_moments = false;
  // Initial extrinsics: the config's, or automatic (`auto`, static captures; initial_guess.h).
  const auto t_initial = Clock::now();
  std::vector<LidarInitialGuess> guesses;
  initial.T_B_L = initialExtrinsics(cap, settings.initial_guess, log, &guesses, settings.num_threads);
  redeskew(&run.capture, initial.T_B_L, 0.0, 0.0);  // timed scans of `auto` lidars (capture.h)
  result.runtime.push_back({"initial extrinsics", since(t_initial)});
  for (const StageTiming& part : partsOverLidars(guesses))
    result.runtime.push_back({"initial extrinsics / " + part.name, part.seconds});
  throwIfCancelled(settings.cancelled, "after the initial extrinsics");
  for (int k = 0; k < K; ++k) {
    vs.noise_models.push_back(pointNoiseModel(cap.lidars[k].noise));
    sigma[k] = vs.noise_models[k].range_sigma_m;
    noise_given[k] = cap.lidars[k].noise.has_value();
  }

  // Association callback over every (keyframe, lidar) scan.
  AssociationInput in;
  for (int k = 0; k < K; ++k)
    for (std::size_t i = 0; i < cap.lidars[k].scans.size(); ++i)
      in.scans.push_back(ScanRef{cap.lidars[k].keyframe[i], k, &cap.lidars[k].scans[i]});
  VoxelAssociator associator(vs);
  AssociationResult last;
  double t_assoc = 0.0;
  int logged_round = -1;
  const AssociateFn associate = [&](const RigState& state, int round) {
    throwIfCancelled(settings.cancelled, "before association round " + std::to_string(round + 1));
    const auto t0 = Clock::now();
    in.T_W_B = state.T_W_B;
    in.T_B_L = state.T_B_L;
    last = associator.associate(in, static_cast<std::size_t>(round));
    if (!last.ok()) throw Error(ErrorKind::kData, "association: " + last.message);
    t_assoc += since(t0);
    // Every stage re-associates at its start state; the log names each round once, at its first.
    if (log && round != logged_round)
      log("association round " + std::to_string(round + 1) + ": " + std::to_string(last.features.size()) +
          " plane features, " + std::to_string(last.stats.points_used) + " points");
    logged_round = round;
    return last.features;
  };

  ScheduleSettings schedule = settings.schedule;
  schedule.stage.noise_sigma_m = sigma;
  schedule.stage.num_threads = settings.num_threads;
  schedule.stage.lm.cancelled = settings.cancelled;

  // Before: the coarse association at the initial state.
  const Features before_features = associate(initial, 0);
  RigProblemSettings ps;
  ps.noise_sigma_m = sigma;
  ps.num_threads = settings.num_threads;
  ps.robust = schedule.stage.robust;
  RigProblem before_problem(before_features, M, K, ps);
  const ResidualStats res_before = before_problem.residuals(initial);
  result.thickness_before_m = featureThickness(before_problem, initial);
  result.cost_initial = before_problem.cost(initial);

  const auto t_opt = Clock::now();
  ScheduleResult sr = runSchedule(initial, M, K, associate, schedule);
  // Timed scans of the other lidars were deskewed through the initial extrinsics: once more
  // through the estimate, then the schedule again from it (capture.h redeskew).
  if (const int redone = redeskew(&run.capture, sr.state.T_B_L, 0.0, 0.0); redone > 0) {
    if (log) log("deskew: " + std::to_string(redone) + " lidars redone through the estimated extrinsics; schedule again");
    ScheduleResult again = runSchedule(sr.state, M, K, associate, schedule);
    again.runs.insert(again.runs.begin(), sr.runs.begin(), sr.runs.end());
    sr = std::move(again);
  }
  for (const auto& r : sr.runs) {
    StageHistory h;
    h.name = "round " + std::to_string(r.round + 1) + " / " + toString(r.stage);
    h.cost = r.lm.cost_history;
    h.iterations = r.lm.iterations;
    h.termination = toString(r.lm.status);
    h.seconds = r.seconds;
    result.iterations += r.lm.iterations;
    result.history.push_back(h);
    if (log)
      log(h.name + ": " + r.lm.briefReport() +
          (r.stage == Stage::kPosesOnly ? "; moved " + std::to_string(r.free_poses) + " of " +
                                              std::to_string(M - 1) + " poses (those the base lidar pins alone)"
                                        : ""));
  }
  throwIfCancelled(settings.cancelled, "after the optimisation");
  const RigState& state = sr.state;

  // After: the finest association at the final state.
  associator.setNoiseMoments(true);
  const Features final_features = associate(state, schedule.rounds - 1);
  result.runtime.push_back({"association", t_assoc});
  result.runtime.push_back({"optimisation", since(t_opt) - t_assoc});
  const auto t_cov = Clock::now();
  // Noise level per lidar: given, or the chi-square estimate from the residuals at the solution.
  NoiseLevel noise;
  {
    RigProblem probe(final_features, M, K, ps);
    probe.updateWeights(state);
    NoiseLevelSettings ns;
    for (int k = 0; k < K; ++k) ns.given_sigma_m.push_back(noise_given[k] ? sigma[k] : 0.0);
    noise = estimateNoiseLevel(probe, state, ns);
  }
  sigma = noise.sigma_m;
  ps.noise_sigma_m = sigma;
  RigProblem problem(final_features, M, K, ps);
  problem.updateWeights(state);
  const ResidualStats res_after = problem.residuals(state);
  result.thickness_after_m = featureThickness(problem, state);
  result.cost_final = problem.cost(state);
  // Reported (docs/algorithms.md "Reported covariance"): the covering of the point-noise forms
  // (Laplace, eq. 52 sandwich, empirical sandwich) and of the terms measured below, plus the
  // consider term.
  ExtrinsicCovariance cov = extrinsicCovariance(problem, state, settings.covariance);
  // The re-check every stage relies on: does this association, with every lidar, hold each pose?
  const TrajectoryCheck trajectory = checkTrajectory(problem, state, cap.keyframe_stamps_ns, settings.trajectory_check);
  if (log)
    log(std::string("trajectory check: ") + (trajectory.ok ? "every pose held" : "NOT every pose held") +
        ", largest marginal pose 1-sigma " + fmt(trajectory.worst_stddev_rotation_deg) + " deg / " +
        fmt(1e3 * trajectory.worst_stddev_translation_m) + " mm");
  result.runtime.push_back({"covariance", since(t_cov)});

  // The terms measured on the capture (pipeline/uncertainty.h): re-solutions from the solution.
  const auto t_unc = Clock::now();
  const Eigen::MatrixXd point_noise = cov.covariance;
  // The covering of the terms measured on the capture; the reported covariance adds the consider
  // term of the sensors' intrinsics to it.
  Eigen::MatrixXd covered = point_noise;
  UncertaintyTerms terms;
  if (settings.uncertainty.enabled && cov.covariance.rows() > 0) {
    StageSettings stage = schedule.stage;
    stage.noise_sigma_m = sigma;
    const VoxelSettings finest = vs.forRound(static_cast<std::size_t>(schedule.rounds - 1));
    const AssociateVariantFn variant = [&](const RigState& s, double root_size_m, const Vec3& shift_m,
                                           int num_threads) {
      throwIfCancelled(settings.cancelled, "in the uncertainty step");
      VoxelSettings v = finest;
      v.schedule.clear();
      v.root_voxel_size_m = root_size_m;
      v.num_threads = num_threads;
      VoxelAssociator a(v);
      AssociationInput vin = in;
      vin.T_W_B = s.T_W_B;
      vin.T_B_L = s.T_B_L;
      // Binning p_W - shift is binning p_W on a grid whose origin is at +shift; the clusters stay
      // in the lidar frames, so the features do not depend on the shift otherwise.
      for (SE3& T : vin.T_W_B) T.translation() -= shift_m;
      const AssociationResult r = a.associate(vin, 0);
      if (!r.ok()) throw Error(ErrorKind::kData, "association (uncertainty step): " + r.message);
      return r.features;
    };
    terms = measureUncertainty(settings.uncertainty, final_features, state, M, K, stage, finest.root_voxel_size_m,
                               variant, cov.index, cov.covariance.rows());
    cov.covariance = coveringOf(point_noise, {terms.jackknife, terms.association});
    covered = cov.covariance;
    if (terms.consider.rows() == cov.covariance.rows()) cov.covariance += terms.consider;
    if (log)
      log("uncertainty: " + std::to_string(terms.solves) + " warm-started re-solves and " +
          std::to_string(terms.linearisations) + " Newton steps in " + fmt(terms.seconds, 3) + " s");
  }
  result.runtime.push_back({"uncertainty", since(t_unc)});

  result.base_lidar = cap.lidars[0].name;
  result.keyframe_stamps_ns = cap.keyframe_stamps_ns;
  result.T_W_B = state.T_W_B;
  result.map_thickness_m_before = overallRms(res_before);
  result.map_thickness_m_after = overallRms(res_after);
  result.covisibility = Eigen::MatrixXi::Zero(K, K);
  for (const auto& f : final_features) {
    std::vector<char> seen(K, 0);
    for (const auto& o : f.observations) seen[o.lidar] = 1;
    for (int a = 0; a < K; ++a)
      for (int b = 0; b < K; ++b) result.covisibility(a, b) += seen[a] && seen[b];
  }
  bool degenerate = false;
  for (int k = 0; k < K; ++k) {
    LidarResult lr;
    lr.name = cap.lidars[k].name;
    lr.T_base_lidar = state.T_B_L[k];
    lr.T_base_lidar_initial = initial.T_B_L[k];
    lr.residual_rms_m_before = res_before.rms(k);
    lr.residual_rms_m = res_after.rms(k);
    lr.noise_sigma_m = sigma[k];
    lr.noise_estimated = noise.source[k] != NoiseLevelSource::kGiven;
    lr.features = res_after.features[k];
    lr.points = static_cast<std::int64_t>(res_after.points[k]);
    lr.scans = static_cast<int>(cap.lidars[k].scans.size());
    if (k > 0) {
      lr.covariance = cov.block(k);
      lr.covariance_laplace = marginalBlock(cov.laplace, cov.index[k]);
      lr.covariance_point_noise = marginalBlock(point_noise, cov.index[k]);
      if (terms.jackknife.rows() > 0) lr.covariance_jackknife = marginalBlock(terms.jackknife, cov.index[k]);
      if (terms.association.rows() > 0) lr.covariance_association = marginalBlock(terms.association, cov.index[k]);
      if (terms.consider.rows() > 0) lr.covariance_consider = marginalBlock(terms.consider, cov.index[k]);
      const double limit_rad = settings.covariance.max_stddev_rotation_deg * M_PI / 180.0;
      const double limit_m = settings.covariance.max_stddev_translation_m;
      lr.limited_by = dominantTerm(lr.covariance_point_noise, lr.covariance_association, lr.covariance_jackknife,
                                   lr.covariance_consider, limit_rad, limit_m);
      // The status judges what the capture determines: the covering of its own terms. The sensors'
      // common intrinsic errors (the consider term), which no capture of this kind observes, are
      // in the reported covariance and in limited_by, not in the status.
      lr.observability = analyseObservability(marginalBlock(covered, cov.index[k]), settings.covariance);
      if (!lr.observability.ok) {
        degenerate = true;
        const std::string by = dominantTerm(lr.covariance_point_noise, lr.covariance_association,
                                            lr.covariance_jackknife, Mat6::Zero(), limit_rad, limit_m);
        result.warnings.push_back("lidar " + lr.name + ": " + lr.observability.description + " (limited by " + by + ")");
      }
    } else {
      lr.observability.description = "base lidar (defines the frame)";
    }
    result.lidars.push_back(lr);
  }
  for (int a = 0; a < K; ++a) {
    for (int b = a + 1; b < K; ++b) {
      LidarPairResult p;
      p.a = cap.lidars[a].name;
      p.b = cap.lidars[b].name;
      p.T_a_b = state.T_B_L[a].inverse() * state.T_B_L[b];
      p.shared_features = result.covisibility(a, b);
      if (a == 0) {
        p.covariance = result.lidars[b].covariance;
      } else {
        p.covariance = relativeCovariance(state.T_B_L[a], cov.joint(a, b));
      }
      result.pairs.push_back(p);
    }
  }
  throwIfCancelled(settings.cancelled, "after the covariance");
  for (const auto& w : cap.warnings) result.warnings.push_back(w);
  if (!sr.converged) result.warnings.push_back("the last joint stage did not converge");
  for (const auto& w : trajectory.warnings) result.warnings.push_back("trajectory: " + w);
  if (!trajectory.ok) degenerate = true;
  result.status = degenerate ? CalibrationStatus::kDegenerate
                             : sr.converged ? CalibrationStatus::kOk : CalibrationStatus::kNotConverged;

  // Map quality on the result's poses: the result's, the initial and the reference extrinsics.
  const auto t_map = Clock::now();
  result.map.plane_voxel_m = settings.map_quality.plane_voxel_m;
  result.map.cell_m = settings.map_quality.cell_m;
  std::vector<std::pair<std::string, std::vector<SE3>>> extrinsic_sets = {{"result", state.T_B_L},
                                                                           {"initial", initial.T_B_L}};
  if (!settings.reference_extrinsics.empty()) {
    std::vector<SE3> reference(K, SE3::Identity());
    for (int k = 1; k < K; ++k) {
      const auto it = settings.reference_extrinsics.find(cap.lidars[k].name);
      if (it == settings.reference_extrinsics.end())
        throw Error(ErrorKind::kData, settings.reference_source,
                    "lidars." + cap.lidars[k].name + ": missing from the reference");
      reference[k] = it->second;
    }
    result.map.reference = settings.reference_source;
    extrinsic_sets.emplace_back("reference", reference);
  }
  // One set per worker thread (each a pass over every point; results in set order).
  result.map.entries.resize(extrinsic_sets.size());
  const auto evaluate = [&](std::size_t i) {
    result.map.entries[i] = mapQuality(cap, state.T_W_B, extrinsic_sets[i].second, settings.map_quality,
                                       extrinsic_sets[i].first);
  };
  const std::size_t workers = std::min<std::size_t>(extrinsic_sets.size(), std::max(1, settings.num_threads));
  std::vector<std::thread> threads;
  for (std::size_t w = 1; w < workers; ++w)
    threads.emplace_back([&, w] {
      for (std::size_t i = w; i < extrinsic_sets.size(); i += workers) evaluate(i);
    });
  for (std::size_t i = 0; i < extrinsic_sets.size(); i += workers) evaluate(i);
  for (auto& t : threads) t.join();
  for (const auto& e : result.map.entries)
    if (log)
      log("map quality (" + e.extrinsics + " extrinsics): shared-plane thickness median " +
          fmt(1e3 * e.median_thickness_m) + " mm, RMS " + fmt(1e3 * e.rms_thickness_m) + " mm over " +
          std::to_string(e.planes) + " planes; " + std::to_string(e.occupied_cells) + " occupied cells");
  result.runtime.push_back({"map quality", since(t_map)});
  throwIfCancelled(settings.cancelled, "after the map quality");

  const auto t_merge = Clock::now();
  run.before = mergeClouds(cap, initial.T_W_B, initial.T_B_L);
  run.after = mergeClouds(cap, state.T_W_B, state.T_B_L);
  result.runtime.push_back({"merged maps", since(t_merge)});
  throwIfCancelled(settings.cancelled, "after the merged maps");
  result.config_echo["base_lidar"] = cap.lidars[0].name;
  result.config_echo["keyframes"] = std::to_string(M);
  result.config_echo["threads"] = std::to_string(settings.num_threads);
  for (int k = 0; k < K; ++k)
    result.config_echo["noise." + cap.lidars[k].name] =
        fmt(sigma[k]) + " m (" + toString(noise.source[k]) + ")";
  return run;
}

}  // namespace rigcal
