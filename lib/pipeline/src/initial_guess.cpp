#include "rigcal/pipeline/initial_guess.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <mutex>

#include "rigcal/core/error.h"
#include "rigcal/core/parallel.h"
#include "rigcal/pipeline/candidate_search.h"
#include "rigcal/pipeline/overlap_fit.h"
#include "rigcal/pipeline/thread_budget.h"

namespace rigcal {

namespace {

constexpr double kDeg = M_PI / 180.0;
/// Static search: the one keyframe of each lidar, its fine scan at these voxels and points [m], [-];
/// without a guess the search ball is all of SO(3) [deg].
constexpr int kStaticKeyframes = 1;
constexpr double kStaticFineVoxelM = 0.1;
constexpr Eigen::Index kStaticFinePoints = 20000;
constexpr double kFullSearchRadiusDeg = 180.0;
/// Sweeps: a first base step turning by less than this gets no first-step candidates [deg].
constexpr double kMinFirstStepAngleDeg = 1.0;
/// Sweeps: the fine scans of the overlap fit at voxels of at least this [m], at most this many points.
constexpr double kOverlapMinFineVoxelM = 0.05;
constexpr Eigen::Index kOverlapFinePoints = 4000;
/// Once the odometry slipped the candidates' translations start at zero: their first overlap gate
/// is this share of max_rig_extent_m [-].
constexpr double kSlippedGateShareOfExtent = 0.5;
/// The lidar's own odometry only feeds the hand-eye and the candidates (the overlap fit then
/// finishes X against the base map at base_map_voxel_m), so it registers source voxels of at
/// least kGuessOdometrySourceVoxelM to a map of at least kGuessOdometryMapVoxelM, not every raw
/// point [m].
constexpr double kGuessOdometrySourceVoxelM = 0.3;
constexpr double kGuessOdometryMapVoxelM = 0.2;
/// Digits after the point in log and result messages.
constexpr int kMessageDigits = 3;

/// The time of each part of one estimate, in run order: lap(part) closes the part that ran since
/// the previous lap (or the start).
class PartClock {
 public:
  void lap(const std::string& part) {
    const auto now = Clock::now();
    parts_.push_back({part, std::chrono::duration<double>(now - last_).count()});
    last_ = now;
  }
  std::vector<StageTiming> parts() const { return parts_; }

 private:
  using Clock = std::chrono::steady_clock;
  Clock::time_point last_ = Clock::now();
  std::vector<StageTiming> parts_;
};

std::string fmt(double v, int digits = kMessageDigits) {
  std::string s = std::to_string(v);
  const auto dot = s.find('.');
  return dot == std::string::npos ? s : s.substr(0, dot + 1 + digits);
}

LidarInitialGuess staticSearch(const KeyframedCapture& cap, int k, const std::optional<SE3>& prior,
                               const InitialGuessSettings& s, const BaseMap& map, const LogFn& log,
                               const ThreadBudget& threads, PartClock& clock) {
  LidarInitialGuess out;
  out.name = cap.lidars[k].name;
  const PlacedScans scans = placedScans(cap, k, kStaticKeyframes, kStaticFineVoxelM, kStaticFinePoints);
  const SE3 X0 = prior.value_or(SE3::Identity());
  const double radius = (prior ? s.static_search_radius_deg : kFullSearchRadiusDeg) * kDeg;
  // Coarse to fine: rotations by the surface-normal directions (translation-free), the guess's
  // own rotation beside them, then the overlap fits (short coarse, refined, fine on the best).
  std::vector<SE3> candidates;
  if (prior) candidates.push_back(X0);
  for (const Mat3& R : staticNormalRotationCandidates(cap, k, map, X0.linear(), radius, s, threads))
    candidates.push_back(makeSE3(R, X0.translation()));
  clock.lap("rotation candidates");
  const SearchResult found = searchCandidates(candidates, scans, map, s, std::nullopt, kDefaultCandidateGateM,
                                              s.static_fine_share_margin, threads);
  clock.lap("candidate scoring");
  if (log)
    log("initial guess " + out.name + ": static search over " + std::to_string(candidates.size()) +
        " rotations (surface-normal directions on a " + fmt(s.static_search_step_deg, 1) + " deg grid), best inlier share " +
        fmt(found.best_coarse_share));
  out.method = "static search + ICP";
  if (found.best.share < 0.0) {
    out.message = "no rotation candidate converged against the base scan (do the lidars overlap?)";
    return out;
  }
  out.ok = true;
  out.T_B_L = found.best.X;
  out.score = found.best.share;
  out.overlap_rmse_m = found.best.rmse_m;
  out.overlap_scans = static_cast<int>(scans.poses.size());
  out.message = "inlier share " + fmt(found.best.share) + " within " + fmt(kRefinedScoreDistanceM, 1) + " m, rmse " + fmt(found.best.rmse_m * 1000, 1) +
                " mm";
  return out;
}

/// Why lidar k of the capture cannot be estimated, or "" when it can.
std::string unusable(const KeyframedCapture& cap, int k) {
  if (k <= 0 || k >= static_cast<int>(cap.lidars.size())) return "lidar index out of range";
  if (cap.lidars[k].scans.empty()) return "no scans joined a keyframe";
  return "";
}

BaseMap baseMap(const KeyframedCapture& cap, const InitialGuessSettings& s) {
  return buildBaseMap(cap, s.base_map_voxel_m, s.overlap_icp.normal_neighbors);
}

/// estimateInitialExtrinsic of a usable lidar k against the base map.
LidarInitialGuess estimate(const KeyframedCapture& cap, int k, const std::optional<SE3>& prior,
                           const InitialGuessSettings& s, const BaseMap& map, const LogFn& log,
                           const ThreadBudget& threads, PartClock& clock) {
  LidarInitialGuess out;
  const KeyframedLidar& l = cap.lidars[k];
  out.name = l.name;
  if (cap.T_W_B.size() <= 1 || l.scans.size() <= 1) return staticSearch(cap, k, prior, s, map, log, threads, clock);

  // 1. The lidar's own odometry over its keyframe scans. The first step's rotation has the base
  // step's angle (A X = X B conjugates A and B) about an unknown axis: candidates along 26 axes.
  OdometrySettings od = s.odometry;
  od.icp.source_voxel_m = std::max(od.icp.source_voxel_m, kGuessOdometrySourceVoxelM);
  od.map_voxel_m = std::max(od.map_voxel_m, kGuessOdometryMapVoxelM);
  od.expected_step_angle_rad.assign(1, 0.0);
  std::vector<Vec3> step_axis(1, Vec3::Zero());
  for (std::size_t i = 1; i < l.scans.size(); ++i) {
    const Eigen::AngleAxisd step((cap.T_W_B[l.keyframe[i - 1]].inverse() * cap.T_W_B[l.keyframe[i]]).linear());
    od.expected_step_angle_rad.push_back(step.angle());
    step_axis.push_back(step.axis());
  }
  {
    const double angle = od.expected_step_angle_rad[1];
    if (angle > kMinFirstStepAngleDeg * kDeg) {
      for (int a = -1; a <= 1; ++a)
        for (int b = -1; b <= 1; ++b)
          for (int c = -1; c <= 1; ++c) {
            if (a == 0 && b == 0 && c == 0) continue;
            od.first_step_candidates.push_back(makeSE3(expSO3(Vec3(a, b, c).normalized() * angle), Vec3::Zero()));
          }
    }
  }
  const OdometryResult odo = scanToMapOdometry(l.scans, od, log, "odometry " + l.name, step_axis);
  clock.lap("odometry");
  out.odometry_scans = static_cast<int>(odo.T_0_i.size());
  std::vector<SE3> T_W_B;
  std::vector<std::optional<SE3>> T_0_L;
  for (std::size_t i = 0; i < l.scans.size(); ++i) {
    T_W_B.push_back(cap.T_W_B[l.keyframe[i]]);
    T_0_L.push_back(i < odo.T_0_i.size() ? std::optional<SE3>(odo.T_0_i[i]) : std::nullopt);
  }
  // 2. Hand-eye, closed form then robust refinement.
  const std::vector<MotionPair> pairs = motionPairs(T_W_B, T_0_L, s.hand_eye);
  const HandEyeResult closed = solveHandEye(pairs, s.hand_eye);
  const bool have_hand_eye = closed.status != HandEyeStatus::kTooFewPairs && closed.status != HandEyeStatus::kFailed;
  if (!have_hand_eye && !odo.slipped) {
    out.message = "hand-eye: " + closed.message + (odo.ok ? "" : "; " + odo.message);
    out.hand_eye = closed;
    clock.lap("hand-eye");
    // With overlap, the static search over the scans still works.
    LidarInitialGuess st = staticSearch(cap, k, prior, s, map, log, threads, clock);
    st.message = out.message + "; fell back to the static search: " + st.message;
    return st;
  }
  // An odometry that slipped before giving the hand-eye enough motions goes to the rotations from
  // the surface normals below, as one whose hand-eye residual shows the slip.
  HandEyeResult refined = closed;
  if (have_hand_eye) {
    refined = refineHandEye(pairs, closed.X, s.hand_eye);
    if (refined.status == HandEyeStatus::kFailed) refined = closed;
    refined.X_closed_form = closed.X;
    out.T_B_L = refined.X;
    if (log)
      log("initial guess " + l.name + ": hand-eye over " + std::to_string(pairs.size()) + " motion pairs, residual " +
          fmt(refined.rotation_rms_deg) + " deg / " + fmt(refined.translation_rms_m * 1000, 1) + " mm (" +
          closed.message + ")");
  }
  out.hand_eye = refined;
  if (log && odo.slipped) log("initial guess " + l.name + ": " + odo.message);
  clock.lap("hand-eye");

  // 3. Candidates. A turntable (or a vehicle on a plane) turns about one axis a, and A X = X B
  // then fixes the rotation about a only through the wobble and the translations, which can be
  // weak (mid100-avia: units 6 cm apart) or wrong where the lidar's odometry slipped: the hand-eye
  // may land anywhere on the circle R_a(phi) R_0, R_0 the smallest rotation taking the lidar's
  // sweep axis b onto a (A = X B X^-1 gives Log R_A = R_X Log R_B). So every phi on a grid is a
  // candidate beside the hand-eye result (candidate 0, preferred on ties), translation from the
  // hand-eye equations for that rotation; each is scored by how well the lidar's keyframe scans,
  // placed through T_W_B(j) X, fit the base map (searchCandidates).
  std::vector<SE3> candidates;
  std::vector<std::string> origin;
  if (have_hand_eye) {
    candidates.push_back(refined.X);
    origin.push_back("hand-eye");
  }
  std::vector<Mat3> steps_A, steps_B;
  for (std::size_t i = 1; i < odo.T_0_i.size(); ++i) {
    steps_A.push_back((T_W_B[i - 1].inverse() * T_W_B[i]).linear());
    steps_B.push_back((odo.T_0_i[i - 1].inverse() * odo.T_0_i[i]).linear());
  }
  const std::optional<Vec3> axis_a = principalAxis(steps_A), axis_b = principalAxis(steps_B);
  const bool slipped = !have_hand_eye || refined.rotation_rms_deg > s.max_hand_eye_rotation_rms_deg;
  // The circle needs the lidar's own sweep axis b, which an odometry that slipped does not give.
  if (axis_a && axis_b && !slipped) {
    // The rotation-sweep prior: turning X about the sweep axis by phi turns every lidar step
    // translation t_B by phi, which no single t_X absorbs across the pairs (a residual of about
    // 2 |t_B| sin(phi / 2)). When every circle candidate at least one step from the hand-eye
    // result leaves axis_search_skip_ratio times the hand-eye's own translation residual, the
    // motions fix the rotation about the axis and the overlap scoring of the circle is skipped.
    const std::vector<SE3> circle = sweepAxisCandidates(pairs, *axis_a, *axis_b, s);
    double nearest_other_m = HUGE_VAL;
    for (const SE3& X : circle) {
      if (rotationDistance(X, refined.X) < s.axis_search_step_deg * kDeg) continue;
      HandEyeResult r;
      r.X = X;
      handEyeResiduals(pairs, &r);
      nearest_other_m = std::min(nearest_other_m, r.translation_rms_m);
    }
    const bool explained = s.axis_search_skip_ratio > 0.0 &&
                           nearest_other_m >= s.axis_search_skip_ratio * refined.translation_rms_m;
    if (log && explained)
      log("initial guess " + l.name + ": the hand-eye explains the motions (translation residual " +
          fmt(refined.translation_rms_m * 1000, 1) + " mm, every sweep-axis rotation at least one step off " +
          fmt(nearest_other_m * 1000, 1) + " mm): sweep-axis search skipped");
    if (!explained) {
      for (const SE3& X : circle) {
        candidates.push_back(X);
        origin.push_back("sweep-axis search");
      }
    }
  }
  // Odometry that slipped leaves a large hand-eye residual: then also the rotations whose normals
  // fit the base map's (translation from zero; the overlap fit's gate reaches the lever arm).
  if (slipped) {
    const std::vector<Mat3> by_normals = normalRotationCandidates(cap, k, map, s, threads);
    for (const Mat3& R : by_normals) {
      candidates.push_back(makeSE3(R, Vec3::Zero()));
      origin.push_back("surface-normal search");
    }
    if (log)
      log("initial guess " + l.name + ": " +
          (have_hand_eye ? "hand-eye residual " + fmt(refined.rotation_rms_deg) + " deg" : std::string("no hand-eye")) +
          " (the lidar's odometry slipped): " + std::to_string(by_normals.size()) +
          " rotations from the surface normals added");
  }
  const PlacedScans scans =
      placedScans(cap, k, s.overlap_keyframes, std::max(kOverlapMinFineVoxelM, s.overlap_icp.source_voxel_m), kOverlapFinePoints);
  clock.lap("rotation candidates");
  const SearchResult found =
      searchCandidates(candidates, scans, map, s, have_hand_eye ? std::optional<std::size_t>(0) : std::nullopt,
                       slipped ? kSlippedGateShareOfExtent * s.max_rig_extent_m : kDefaultCandidateGateM,
                       s.static_fine_share_margin, threads);
  clock.lap("candidate scoring");
  if (found.best.share < 0.0) {
    out.method = "hand-eye";
    out.ok = have_hand_eye;
    out.message = (have_hand_eye ? refined.message + "; " + closed.message : odo.message) +
                  "; no overlap fit converged against the base map";
    return out;
  }
  // 4. The full overlap ICP from the winner (finer gate, more iterations).
  const SE3 start = found.best.X;
  const OverlapResult fit =
      overlapFit(scans.fine, scans.poses, map, start, s.overlap_icp.max_iterations,
                 s.overlap_icp.max_correspondence_distance_m, s.overlap_icp.min_correspondence_distance_m,
                 s.overlap_icp.huber_delta_m, kRefinedScoreDistanceM);
  clock.lap("overlap ICP");
  const bool keep_fit = fit.ok && fit.share >= found.best.share - kCandidateShareTie &&
                        rotationDistance(fit.X, start) < s.overlap_max_rotation_deg * kDeg &&
                        translationDistance(fit.X, start) < s.overlap_max_translation_m;
  const OverlapResult& final_fit = keep_fit ? fit : found.best;
  const bool from_hand_eye = have_hand_eye && found.winner == 0;
  out.method = from_hand_eye   ? "hand-eye + overlap ICP"
               : have_hand_eye ? "hand-eye + " + origin[found.winner] + " + overlap ICP"
                               : origin[found.winner] + " + overlap ICP";
  out.T_B_L = final_fit.X;
  out.overlap_rmse_m = final_fit.rmse_m;
  out.overlap_scans = static_cast<int>(scans.poses.size());
  out.score = final_fit.share;
  out.ok = true;
  const std::string from = have_hand_eye ? fmt(rotationDistance(found.best.X, refined.X) / kDeg, 1) +
                                               " deg from the hand-eye result, "
                                         : std::string();
  out.message = (have_hand_eye ? refined.message + "; " + closed.message : odo.message) + "; " +
                (from_hand_eye ? std::string("hand-eye result fits best")
                               : "rotation from the " + origin[found.winner] + " (" + from + "best of " +
                                     std::to_string(candidates.size()) + " candidates)") +
                "; overlap ICP over " + std::to_string(scans.poses.size()) + " scans, rmse " +
                fmt(final_fit.rmse_m * 1000, 1) + " mm, inlier share " + fmt(final_fit.share);
  if (refined.status == HandEyeStatus::kDegenerate) out.message += "; " + closed.message;
  return out;
}

}  // namespace

LidarInitialGuess estimateInitialExtrinsic(const KeyframedCapture& cap, int k, const std::optional<SE3>& prior,
                                           const InitialGuessSettings& s, const LogFn& log, int num_threads) {
  LidarInitialGuess out;
  out.message = unusable(cap, k);
  if (!out.message.empty()) return out;
  PartClock clock;
  const BaseMap map = baseMap(cap, s);
  clock.lap("base map");
  out = estimate(cap, k, prior, s, map, log, num_threads, clock);
  out.timing = clock.parts();
  return out;
}

std::vector<SE3> initialExtrinsics(const KeyframedCapture& cap, const InitialGuessSettings& s,
                                   const LogFn& log, std::vector<LidarInitialGuess>* details, int num_threads) {
  std::vector<SE3> out(cap.lidars.size(), SE3::Identity());
  const bool single_keyframe = cap.T_W_B.size() <= 1;
  std::vector<int> todo;  // the lidars to estimate
  for (std::size_t k = 1; k < cap.lidars.size(); ++k) {
    const std::optional<SE3>& prior = cap.lidars[k].initial_extrinsic;
    if (prior && !single_keyframe) out[k] = *prior;
    else todo.push_back(static_cast<int>(k));
  }
  if (todo.empty()) return out;
  const auto fail = [&](int k, const std::string& why) {
    throw Error(ErrorKind::kData, cap.source,
                "lidars." + cap.lidars[k].name + ": the automatic initial guess failed: " + why +
                    "; give the CAD extrinsic {translation_m, rpy_deg}");
  };
  for (const int k : todo)
    if (const std::string why = unusable(cap, k); !why.empty()) fail(k, why);

  // One base map for all of them, then the lidars side by side: `lanes` threads each take the next
  // lidar, with a fixed share of the threads for its parallel steps (its odometry and normals are
  // serial, its candidate scoring parallel). The threads the shares leave over, and each lane's
  // share once no lidar is left for it, go to a pool the running estimates' parallel steps borrow
  // from, so a lidar that finishes early does not leave its cores idle. An estimate's result is
  // the same on any thread count (its parallel loops fill fixed slots), so none of this changes one.
  PartClock map_clock;
  const BaseMap map = baseMap(cap, s);
  map_clock.lap("base map");
  const int lanes = std::clamp(num_threads, 1, static_cast<int>(todo.size()));
  const int threads_per_lidar = std::max(1, num_threads / lanes);
  ThreadPool spare(num_threads - lanes * threads_per_lidar);
  std::mutex log_mutex;
  const LogFn shared_log = [&](const std::string& m) {
    const std::lock_guard<std::mutex> lock(log_mutex);
    log(m);
  };
  std::vector<LidarInitialGuess> guesses(todo.size());
  std::vector<std::exception_ptr> errors(todo.size());
  std::atomic<std::size_t> next{0};
  parallelRanges(lanes, lanes, lanes, [&](int, int, int) {
    for (std::size_t p = next++; p < todo.size(); p = next++) {
      try {
        PartClock clock;
        guesses[p] = estimate(cap, todo[p], cap.lidars[todo[p]].initial_extrinsic, s, map, log ? shared_log : LogFn{},
                              ThreadBudget(threads_per_lidar, &spare), clock);
        guesses[p].timing = clock.parts();
      } catch (...) {
        errors[p] = std::current_exception();
      }
    }
    spare.give(threads_per_lidar);
  });
  guesses.front().timing.insert(guesses.front().timing.begin(), map_clock.parts().front());
  for (std::size_t p = 0; p < todo.size(); ++p) {
    if (errors[p]) std::rethrow_exception(errors[p]);
    const LidarInitialGuess& g = guesses[p];
    if (!g.ok) fail(todo[p], g.message);
    if (log) log("initial guess " + g.name + " (" + g.method + "): " + g.message);
    if (details) details->push_back(g);
    out[todo[p]] = g.T_B_L;
  }
  return out;
}

}  // namespace rigcal
