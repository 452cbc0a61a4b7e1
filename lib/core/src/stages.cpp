#include "rigcal/core/stages.h"

#include <algorithm>
#include <chrono>

#include "rigcal/core/connectivity.h"

namespace rigcal {

const char* toString(Stage s) {
  switch (s) {
    case Stage::kPosesOnly: return "poses";
    case Stage::kExtrinsicsOnly: return "extrinsics";
    case Stage::kJoint: return "joint";
  }
  return "unknown";
}

std::vector<char> baseConnectedKeyframes(const Features& features, int M, int gauge) {
  int K = 1;
  for (const auto& f : features)
    for (const auto& o : f.observations) K = std::max(K, o.lidar + 1);
  std::vector<char> base_only(static_cast<std::size_t>(K), 0);
  base_only[0] = 1;
  const std::vector<int> component = keyframeComponents(features, M, gauge, base_only);
  std::vector<char> connected(M, 0);
  for (int j = 0; j < M; ++j) connected[j] = component[j] == 0;
  return connected;
}

std::vector<char> basePinnedKeyframes(const Features& features, int M, int K, RigProblemSettings ps,
                                      const RigState& state, double max_stddev_rad, double max_stddev_m) {
  RigProblem problem(features, M, K, ps);
  problem.updateWeights(state);
  ConnectivitySettings cs;
  cs.max_stddev_rotation_deg = max_stddev_rad * 180.0 / M_PI;
  cs.max_stddev_translation_m = max_stddev_m;
  return keyframeConnectivity(problem, state, cs).pinned;
}

RigProblemSettings rigProblemSettings(const StageSettings& stage) {
  RigProblemSettings ps;
  ps.robust = stage.robust;
  ps.noise_sigma_m = stage.noise_sigma_m;
  ps.num_threads = stage.num_threads;
  ps.gauge_keyframe = stage.gauge_keyframe;
  return ps;
}

StageRun runStage(Stage stage, const Features& features, int M, int K, const StageSettings& s,
                  RigState* state) {
  const auto t0 = std::chrono::steady_clock::now();
  RigProblemSettings ps = rigProblemSettings(s);
  ps.pose_free = s.pose_free.empty() ? std::vector<char>(M, 1) : s.pose_free;
  ps.extrinsic_free = s.extrinsic_free.empty() ? std::vector<char>(K, 1) : s.extrinsic_free;
  if (stage == Stage::kPosesOnly) {
    ps.use_lidar.assign(K, 0);
    ps.use_lidar[0] = 1;
    ps.extrinsic_free.assign(K, 0);
    const std::vector<char> connected = baseConnectedKeyframes(features, M, s.gauge_keyframe);
    for (int j = 0; j < M; ++j) ps.pose_free[j] = ps.pose_free[j] && connected[j];
    const std::vector<char> pinned = basePinnedKeyframes(features, M, K, ps, *state, s.pose_stage_max_stddev_rad,
                                                         s.pose_stage_max_stddev_m);
    for (int j = 0; j < M; ++j) ps.pose_free[j] = ps.pose_free[j] && pinned[j];
  } else if (stage == Stage::kExtrinsicsOnly) {
    ps.pose_free.assign(M, 0);
  }
  StageRun run;
  run.stage = stage;
  run.features = static_cast<int>(features.size());
  for (int j = 0; j < M; ++j) run.free_poses += ps.pose_free[j] && j != s.gauge_keyframe;
  RigProblem problem(features, M, K, ps);
  RigObjective objective(problem, *state);
  run.lm = solveLm(objective, s.lm);
  if (run.lm.status != LmStatus::kNonFinite) *state = objective.state();
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return run;
}

ScheduleResult runSchedule(const RigState& initial, int M, int K, const AssociateFn& associate,
                           const ScheduleSettings& settings) {
  ScheduleResult out;
  out.state = initial;
  for (int round = 0; round < settings.rounds; ++round) {
    for (Stage stage : settings.stages) {
      const auto t0 = std::chrono::steady_clock::now();
      const Features features = associate(out.state, round);
      const double t_assoc = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      StageRun run = runStage(stage, features, M, K, settings.stage, &out.state);
      run.round = round;
      run.seconds += t_assoc;
      out.runs.push_back(run);
    }
  }
  out.converged = !out.runs.empty() && out.runs.back().lm.converged();
  return out;
}

}  // namespace rigcal
