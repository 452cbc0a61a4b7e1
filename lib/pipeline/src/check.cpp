#include "rigcal/pipeline/check.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "rigcal/core/rig.h"
#include "rigcal/core/stages.h"
#include "rigcal/core/voxel/association.h"
#include "rigcal/core/error.h"
#include "rigcal/core/settings/settings_check.h"

namespace rigcal {

namespace {

constexpr double kDeg = M_PI / 180.0;

std::string num(double v, int precision) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", precision, v);
  return buf;
}

const char* axisName(int a) { return a == 0 ? "x" : a == 1 ? "y" : "z"; }

}  // namespace

Vec3 rotationCoveredDeg(const std::vector<SE3>& T_W_B) {
  Vec3 acc = Vec3::Zero(), lo = Vec3::Zero(), hi = Vec3::Zero();
  for (std::size_t i = 1; i < T_W_B.size(); ++i) {
    acc += logSO3(T_W_B[i].linear() * T_W_B[i - 1].linear().transpose());
    lo = lo.cwiseMin(acc);
    hi = hi.cwiseMax(acc);
  }
  return (hi - lo) / kDeg;
}

bool CheckSettings::isValid(std::string* why) const {
  return CheckThresholds::isValid(why) && detail::SettingsCheck(why).nested(calibrate, "calibrate").ok();
}

CheckReport checkCapture(Capture capture, const CheckSettings& settings, const LogFn& log) {
  if (std::string why; !settings.isValid(&why)) throw Error(ErrorKind::kUsage, "invalid settings: " + why);
  CheckReport rep;
  const CalibrateSettings& cs = settings.calibrate;
  const KeyframedCapture cap = keyframeCapture(std::move(capture), cs, log);
  const int M = static_cast<int>(cap.keyframe_stamps_ns.size());
  const int K = static_cast<int>(cap.lidars.size());
  rep.mode = cap.mode == CaptureMode::kStatic ? "static" : "sweep";
  rep.keyframes = M;
  rep.trajectory_source = cap.trajectory_source;
  rep.warnings = cap.warnings;

  // Initial state: the same rule as calibrate (config guess, automatic for auto / static).
  std::vector<LidarInitialGuess> guesses;
  RigState state;
  state.T_W_B = cap.T_W_B;
  state.T_B_L = initialExtrinsics(cap, cs.initial_guess, log, &guesses, cs.num_threads);

  // One association at the initial state, noise from the config (pointNoiseModel).
  VoxelSettings vs = cs.association;
  vs.num_threads = cs.num_threads;
  vs.noise_models.clear();
  std::vector<double> sigma(K);
  for (int k = 0; k < K; ++k) {
    vs.noise_models.push_back(pointNoiseModel(cap.lidars[k].noise));
    sigma[k] = vs.noise_models[k].range_sigma_m;
  }
  AssociationInput in;
  for (int k = 0; k < K; ++k)
    for (std::size_t i = 0; i < cap.lidars[k].scans.size(); ++i)
      in.scans.push_back(ScanRef{cap.lidars[k].keyframe[i], k, &cap.lidars[k].scans[i]});
  in.T_W_B = state.T_W_B;
  in.T_B_L = state.T_B_L;
  VoxelAssociator associator(vs);
  const AssociationResult assoc = associator.associate(in, 0);
  if (!assoc.ok()) throw Error(ErrorKind::kData, "association: " + assoc.message);
  rep.features = static_cast<int>(assoc.features.size());
  if (log) log("association at the initial state: " + std::to_string(rep.features) + " plane features");

  // Predicted covariance: Laplace form at the initial state (poses free except the gauge).
  RigProblemSettings ps;
  ps.noise_sigma_m = sigma;
  ps.num_threads = cs.num_threads;
  ps.robust = ScheduleSettings{}.stage.robust;
  RigProblem problem(assoc.features, M, K, ps);
  problem.updateWeights(state);
  // The Laplace form alone: the empirical sandwich needs the solution, not the initial guess.
  const ExtrinsicCovariance cov = extrinsicCovariance(problem, state, cs.covariance, /*at_solution=*/false);

  std::vector<int> planes(K, 0), covisible(K, 0);
  for (const auto& f : assoc.features) {
    std::vector<char> seen(K, 0);
    for (const auto& o : f.observations) seen[o.lidar] = 1;
    for (int k = 0; k < K; ++k) {
      planes[k] += seen[k];
      covisible[k] += seen[k] && seen[0];
    }
  }

  for (int k = 0; k < K; ++k) {
    const KeyframedLidar& l = cap.lidars[k];
    LidarCheck c;
    c.name = l.name;
    c.files = l.files;
    c.scans = static_cast<int>(l.scans.size());
    c.points = l.points;
    c.dropped = l.dropped;
    std::vector<SE3> poses;
    for (const int j : l.keyframe) poses.push_back(cap.T_W_B[j]);
    c.rotation_covered_deg = rotationCoveredDeg(poses);
    c.planes = planes[k];
    c.covisible = covisible[k];
    c.T_B_L_initial = state.T_B_L[k];
    c.initial_source = k == 0 ? "base" : "config";
    for (const auto& g : guesses)
      if (g.name == l.name) c.initial_source = "automatic (" + g.method + ")";
    const std::string who = "lidar " + l.name + ": ";
    if (c.planes < settings.min_planes)
      c.reasons.push_back(who + "only " + std::to_string(c.planes) + " plane features found (need " +
                          std::to_string(settings.min_planes) + "); record where walls, floor and objects are in view");
    if (k > 0) {
      if (cov.index[k] >= 0) {
        const Mat6 C = cov.block(k);
        for (int a = 0; a < 3; ++a) {
          c.stddev_rotation_deg(a) = std::sqrt(std::max(0.0, C(a, a))) / kDeg;
          c.stddev_translation_m(a) = std::sqrt(std::max(0.0, C(3 + a, 3 + a)));
        }
        c.observability = analyseObservability(C, cs.covariance);
      }
      if (rep.mode == "sweep") {
        int a = 0;
        c.rotation_covered_deg.maxCoeff(&a);
        if (c.rotation_covered_deg(a) < settings.min_rotation_deg)
          c.reasons.push_back(who + "rotation covered only " + num(c.rotation_covered_deg(a), 0) + " deg about " +
                              axisName(a) + "; sweep at least " + num(settings.min_rotation_deg, 0) + " deg");
      }
      if (c.covisible < settings.min_covisible_features)
        c.reasons.push_back(who + "only " + std::to_string(c.covisible) +
                            " plane features shared with the base lidar (need " +
                            std::to_string(settings.min_covisible_features) +
                            "); the lidars must see common surfaces during the capture");
      if (!c.observability.ok)
        c.reasons.push_back(who + "predicted 1-sigma above the limits (" +
                            num(cs.covariance.max_stddev_rotation_deg, 2) + " deg, " +
                            num(cs.covariance.max_stddev_translation_m * 1000.0, 0) + " mm): " +
                            c.observability.description);
    }
    for (const auto& r : c.reasons) rep.reasons.push_back(r);
    rep.lidars.push_back(c);
  }
  rep.sufficient = rep.reasons.empty();
  return rep;
}

std::string formatCheckReport(const CheckReport& r) {
  std::ostringstream os;
  os << "capture: " << r.mode << ", " << r.keyframes << " keyframes (trajectory from " << r.trajectory_source
     << "), " << r.features << " plane features at the initial state\n\n";
  os << "lidar        scans    points  rotation covered x/y/z [deg]  planes  with base  "
        "1-sigma rot x/y/z [deg]   1-sigma trans x/y/z [mm]   initial\n";
  for (std::size_t k = 0; k < r.lidars.size(); ++k) {
    const LidarCheck& c = r.lidars[k];
    char line[512];
    const Vec3& rc = c.rotation_covered_deg;
    if (k == 0) {
      std::snprintf(line, sizeof(line), "%-10s %7d %9lld  %8.1f %8.1f %8.1f      %6d  %9s  %-25s %-26s %s\n", c.name.c_str(),
                    c.scans, static_cast<long long>(c.points), rc.x(), rc.y(), rc.z(), c.planes, "-", "-", "-",
                    "base");
    } else {
      const Vec3 sr = c.stddev_rotation_deg, st = c.stddev_translation_m * 1000.0;
      const std::string rot = num(sr.x(), 3) + " " + num(sr.y(), 3) + " " + num(sr.z(), 3);
      const std::string tr = num(st.x(), 1) + " " + num(st.y(), 1) + " " + num(st.z(), 1);
      std::snprintf(line, sizeof(line), "%-10s %7d %9lld  %8.1f %8.1f %8.1f      %6d  %9d  %-25s %-26s %s\n", c.name.c_str(),
                    c.scans, static_cast<long long>(c.points), rc.x(), rc.y(), rc.z(), c.planes, c.covisible,
                    rot.c_str(), tr.c_str(), c.initial_source.c_str());
    }
    os << line;
  }
  for (const auto& w : r.warnings) os << "warning: " << w << "\n";
  os << "\n";
  if (r.sufficient) {
    os << "sufficient: every lidar's extrinsic is predicted within the limits\n";
  } else {
    os << "NOT sufficient:\n";
    for (const auto& reason : r.reasons) os << "  " << reason << "\n";
  }
  return os.str();
}

}  // namespace rigcal
