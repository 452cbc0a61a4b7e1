#include "rigcal/sim/simulator.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <thread>

#include "rigcal/sim/random.h"

namespace rigcal::sim {

namespace {
constexpr double kDeg = M_PI / 180.0;
// Full beam divergence: Velodyne VLP-16 manual 3.0 mrad (horizontal); Livox MID-40 / AVIA
// datasheets 0.28 deg (vertical) [rad].
constexpr double kSpinningDivergenceRad = 3.0e-3;
constexpr double kRosetteDivergenceRad = 0.28 * M_PI / 180.0;
constexpr std::uint64_t kScanErrorTag = 0x5ca7e77;

struct ScanJob {
  std::size_t lidar = 0;   // index into the result's lidars
  std::size_t scan = 0;    // index into that lidar's scans
  std::int64_t stamp_ns = 0;
};

// Any unit vector orthogonal to d, and a second completing the basis.
void orthoBasis(const Vec3& d, Vec3* e1, Vec3* e2) {
  const Vec3 a = std::abs(d.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  *e1 = d.cross(a).normalized();
  *e2 = d.cross(*e1);
}

// Ray-casts one scan. Each point is measured in the lidar frame at its own firing time, so a
// moving rig gives motion-distorted scans (the consumer deskews with time_s). The error sources
// of error_model.h draw from err_rng only and apply only when enabled, so with none enabled the
// scan is exactly the point-noise model's.
Scan simulateScan(const Scene& scene, const SimulatedLidar& lidar, const Trajectory& trajectory,
                  std::int64_t stamp_ns, bool moving, const NoiseSettings& noise, Rng rng,
                  const ErrorSettings& errors, const std::vector<FaceWarp>& warps, Rng err_rng) {
  const LidarModel& m = lidar.model;
  const double t0 = trajectory.timeOf(stamp_ns);
  const std::vector<Beam> beams = scanBeams(m, t0);
  const double sigma_r = lidar.range_sigma_m, sigma_a = lidar.angle_sigma_deg * kDeg;
  const double dropout = noise.dropout ? m.noise.dropout : 0.0;
  const bool realistic = errors.any();
  const LidarErrors& le = lidar.errors;

  // Scan-level errors: the true time of a moving scan, the residual motion of a still one.
  double t_true = t0;
  SE3 T_B_jitter = SE3::Identity();
  if (realistic) {
    const double n_t = err_rng.normal();
    const Vec3 n_rot(err_rng.normal(), err_rng.normal(), err_rng.normal());
    const Vec3 n_tr(err_rng.normal(), err_rng.normal(), err_rng.normal());
    if (errors.scan_level) {
      if (moving) {
        t_true = t0 + le.clock_offset_s + errors.timestamp_jitter_s * n_t;
      } else {
        T_B_jitter = makeSE3(expSO3(errors.stop_residual_rotation_deg * kDeg * n_rot),
                             errors.stop_residual_translation_m * n_tr);
      }
    }
  }
  const double divergence_rad = m.kind == LidarKind::kSpinning ? kSpinningDivergenceRad : kRosetteDivergenceRad;
  const double half_fov_rad = 0.5 * std::max(m.fov_h_deg, m.fov_v_deg) * kDeg;

  Scan scan;
  scan.stamp_ns = stamp_ns;
  std::vector<Vec3> points;
  points.reserve(beams.size());
  scan.intensity.reserve(beams.size());
  scan.time_s.reserve(beams.size());
  scan.label.reserve(beams.size());

  SE3 T_S_L = trajectory.T_S_B(t_true) * T_B_jitter * lidar.T_B_L;
  double pose_dt = 0.0;
  const std::size_t channels = std::max<std::size_t>(1, m.vertical_angles_deg.size());
  for (std::size_t i = 0; i < beams.size(); ++i) {
    const Beam& beam = beams[i];
    if (moving && beam.dt_s != pose_dt) {
      pose_dt = beam.dt_s;
      T_S_L = trajectory.T_S_B(t_true + pose_dt) * T_B_jitter * lidar.T_B_L;
    }
    // Draw all numbers of a ray whether or not it returns, so the stream stays aligned.
    const double u_drop = rng.uniform();
    const double n_r = rng.normal(), n_a1 = rng.normal(), n_a2 = rng.normal();
    double n_rough = 0.0, u_mix = 1.0, w_mix = 0.0, u_side = 0.0;
    if (realistic) {
      n_rough = err_rng.normal();
      u_mix = err_rng.uniform();
      w_mix = err_rng.uniform();
      u_side = err_rng.uniform();
    }
    if (u_drop < dropout) continue;
    // The ray leaves along its true direction (beam intrinsics); the lidar reports its range
    // along the nominal one.
    const std::size_t ch = m.kind == LidarKind::kSpinning ? i % channels : 0;
    Vec3 dir_true_L = beam.dir_L;
    if (realistic && errors.beam_intrinsics && m.kind == LidarKind::kSpinning) {
      const double el = std::asin(std::clamp(beam.dir_L.z(), -1.0, 1.0)) + le.elevation_rad[ch];
      const double az = std::atan2(beam.dir_L.y(), beam.dir_L.x()) + le.azimuth_rad[ch];
      dir_true_L = Vec3(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    }
    const Vec3 dir_S = T_S_L.linear() * dir_true_L;
    const auto hit = scene.cast(T_S_L.translation(), dir_S, m.min_range_m, m.max_range_m);
    if (!hit) continue;
    const Face& face = scene.faces[static_cast<std::size_t>(hit->face_index)];
    // Noise model of PointNoiseModel: range noise along the ray, angular noise across it.
    Vec3 e1, e2;
    orthoBasis(beam.dir_L, &e1, &e2);
    const Vec3 dir_noisy = (beam.dir_L + sigma_a * (n_a1 * e1 + n_a2 * e2)).normalized();
    double range = hit->range_m + sigma_r * n_r;
    if (realistic) {
      const double cos_inc = std::max(std::abs(face.normal().dot(dir_S)), 0.1);
      double r = hit->range_m;
      if (errors.surfaces) {
        // The surface lies delta off the face's plane along its normal: the ray meets it
        // delta / (n . d) farther (first order in delta).
        const Vec3 q = T_S_L.translation() + r * dir_S - face.center;
        const double delta = warps[static_cast<std::size_t>(hit->face_index)].offset(face, q.dot(face.axis_u), q.dot(face.axis_v)) +
                             errors.roughness_sigma_m * n_rough;
        const double nd = face.normal().dot(dir_S);
        r += delta / (nd >= 0.0 ? std::max(nd, 0.1) : std::min(nd, -0.1));
      }
      if (errors.mixed_pixels && u_mix < errors.mixed_pixel_probability) {
        // The edge of the footprint, half a divergence off the centre across the ray.
        Vec3 f1, f2;
        orthoBasis(dir_S, &f1, &f2);
        const Vec3 side = (u_side < 0.25 ? f1 : u_side < 0.5 ? -f1 : u_side < 0.75 ? f2 : -f2);
        const Vec3 dir_edge = (dir_S + 0.5 * divergence_rad * side).normalized();
        const auto edge = scene.cast(T_S_L.translation(), dir_edge, m.min_range_m, m.max_range_m);
        const double r_edge = edge ? edge->range_m : m.max_range_m;
        if (std::abs(r_edge - r) > errors.mixed_pixel_min_gap_m && r_edge < m.max_range_m)
          r += w_mix * (r_edge - r);
      }
      double sigma = sigma_r;
      if (errors.range_model) {
        const double tan_inc = std::sqrt(std::max(0.0, 1.0 - cos_inc * cos_inc)) / cos_inc;
        sigma = sigma_r * (1.0 + errors.range_noise_growth_per_100m * r / 100.0) / std::sqrt(cos_inc);
        r -= 0.25 * r * divergence_rad * std::min(tan_inc, 10.0);  // leading edge of the footprint
        if (m.kind == LidarKind::kRosette) {
          const double off = std::acos(std::clamp(beam.dir_L.x(), -1.0, 1.0)) / std::max(half_fov_rad, 1e-6);
          r += le.pattern_bias_m * off * off;
        }
      }
      if (errors.beam_intrinsics) r = (1.0 + le.range_scale) * r + le.range_offset_common_m + le.range_offset_m[ch];
      range = r + sigma * n_r;
    }
    points.push_back(range * dir_noisy);
    const double incidence = std::abs(face.normal().dot(dir_S));
    scan.intensity.push_back(static_cast<float>(255.0 * face.reflectivity * incidence));
    scan.time_s.push_back(moving ? static_cast<float>(beam.dt_s) : 0.0f);
    scan.label.push_back(face.id);
  }
  scan.points.resize(3, static_cast<Eigen::Index>(points.size()));
  for (std::size_t i = 0; i < points.size(); ++i) {
    scan.points.col(static_cast<Eigen::Index>(i)) = points[i].cast<float>();
  }
  return scan;
}

}  // namespace

SE3 SimulationResult::T_W_B(std::int64_t stamp_ns) const {
  return T_S_W.inverse() * trajectory.T_S_B(trajectory.timeOf(stamp_ns));
}

const SimulatedLidar* SimulationResult::lidar(const std::string& name) const {
  for (const SimulatedLidar& l : lidars) {
    if (l.name == name) return &l;
  }
  return nullptr;
}

const ScenePlane* SimulationResult::plane(int id) const {
  if (id < 0 || id >= static_cast<int>(planes.size())) return nullptr;
  return &planes[static_cast<std::size_t>(id)];
}

SimulationResult simulate(const SimulationSettings& settings) {
  SimulationResult result;
  if (std::string why; !settings.isValid(&why)) {
    result.message = why;
    return result;
  }
  const Scene scene = makeScene(settings.scene);
  result.scene_name = scene.name;
  result.base_lidar = settings.rig.base_lidar;
  result.trajectory = Trajectory(settings.sweep, settings.seed);
  const Trajectory& trajectory = result.trajectory;
  const SweepSettings& sweep = settings.sweep;
  const bool stop_and_go = sweep.mode == SweepMode::kStopAndGo;
  // Stop-and-go recorded continuously: every lidar scans back to back, moving or not.
  const bool recorded = stop_and_go && sweep.record_between_stops;

  // Base lidar first, then the rig's order.
  std::vector<const RigLidar*> order;
  order.push_back(&settings.rig.lidars[static_cast<std::size_t>(settings.rig.index(settings.rig.base_lidar))]);
  for (const RigLidar& l : settings.rig.lidars) {
    if (l.name != settings.rig.base_lidar) order.push_back(&l);
  }

  // Scan schedule: stamps per lidar on the common clock.
  std::vector<ScanJob> jobs;
  for (std::size_t k = 0; k < order.size(); ++k) {
    const RigLidar& rl = *order[k];
    SimulatedLidar sl;
    sl.name = rl.name;
    sl.model = rl.model;
    sl.range_sigma_m = rl.model.noise.range_sigma_m * settings.noise.scale;
    sl.angle_sigma_deg = rl.model.noise.angle_sigma_deg * settings.noise.scale;
    sl.T_B_L = rl.T_B_L;
    sl.clock_offset_s = rl.clock_offset_s;
    sl.errors = drawLidarErrors(settings.errors, rl.model, k == 0, settings.seed, k);
    std::vector<double> starts;
    if (stop_and_go && !recorded) {
      for (int j = 0; j < trajectory.stopCount(); ++j) starts.push_back(trajectory.stopTime(j) + rl.clock_offset_s);
    } else {
      const double period = rl.model.scan_period_s;
      for (int j = 0; rl.clock_offset_s + (j + 1) * period <= trajectory.duration() + 1e-9; ++j) {
        starts.push_back(rl.clock_offset_s + j * period);
      }
    }
    for (std::size_t j = 0; j < starts.size(); ++j) {
      jobs.push_back({k, j, trajectory.stampNs(starts[j])});
    }
    sl.scans.resize(starts.size());
    result.lidars.push_back(std::move(sl));
  }

  // Keyframes are base-lidar scans: every stop, or every keyframe_every-th scan; recorded
  // stop-and-go: per stop the middle one of the base scans that lie wholly in its still window.
  for (int k = 0; recorded && k < trajectory.stopCount(); ++k) {
    const double t0 = trajectory.stopTime(k), t1 = t0 + trajectory.stillDuration(k);
    result.stop_windows_ns.push_back({trajectory.stampNs(t0), trajectory.stampNs(t1)});
    std::vector<std::int64_t> still;
    for (const ScanJob& job : jobs) {
      const double start = trajectory.timeOf(job.stamp_ns);
      if (job.lidar == 0 && start >= t0 - 1e-9 && start + order[0]->model.scan_period_s <= t1 + 1e-9)
        still.push_back(job.stamp_ns);
    }
    if (!still.empty()) result.keyframe_stamps_ns.push_back(still[(still.size() - 1) / 2]);
  }
  for (const ScanJob& job : jobs) {
    if (job.lidar != 0 || recorded) continue;
    if (stop_and_go || job.scan % static_cast<std::size_t>(sweep.keyframe_every) == 0) {
      result.keyframe_stamps_ns.push_back(job.stamp_ns);
    }
  }
  if (result.keyframe_stamps_ns.empty()) {
    result.message = "the sweep is too short for one scan of the base lidar";
    return result;
  }
  result.T_S_W = trajectory.T_S_B(trajectory.timeOf(result.keyframe_stamps_ns.front()));

  const std::vector<FaceWarp> warps = drawFaceWarps(settings.errors, scene.faces, settings.seed);
  // Every scan has its own random stream, so the output does not depend on the thread count.
  std::atomic<std::size_t> next{0};
  auto worker = [&]() {
    for (std::size_t i = next++; i < jobs.size(); i = next++) {
      const ScanJob& job = jobs[i];
      SimulatedLidar& sl = result.lidars[job.lidar];
      sl.scans[job.scan] = simulateScan(scene, sl, trajectory, job.stamp_ns, !stop_and_go || recorded,
                                        settings.noise, Rng(mixSeed(settings.seed, job.lidar, job.scan)),
                                        settings.errors, warps,
                                        Rng(mixSeed(mixSeed(settings.seed, kScanErrorTag), job.lidar, job.scan)));
    }
  };
  const int n_threads = std::max(1, settings.num_threads);
  std::vector<std::thread> threads;
  for (int t = 1; t < n_threads; ++t) threads.emplace_back(worker);
  worker();
  for (std::thread& t : threads) t.join();

  std::vector<std::int64_t> stamps;
  for (const ScanJob& job : jobs) stamps.push_back(job.stamp_ns);
  std::sort(stamps.begin(), stamps.end());
  stamps.erase(std::unique(stamps.begin(), stamps.end()), stamps.end());
  for (std::int64_t s : stamps) result.poses.push_back({s, result.T_W_B(s)});

  const SE3 T_W_S = result.T_S_W.inverse();
  for (Face f : scene.faces) {
    f.center = T_W_S * f.center;
    f.axis_u = T_W_S.linear() * f.axis_u;
    f.axis_v = T_W_S.linear() * f.axis_v;
    result.faces.push_back(f);
    ScenePlane p;
    p.id = f.id;
    p.normal = f.normal();
    p.offset = p.normal.dot(f.center);
    result.planes.push_back(p);
  }
  result.ok = true;
  return result;
}

SE3 perturbExtrinsic(const SE3& T_true, double rotation_deg, double translation_m,
                     std::uint64_t seed) {
  Rng rng(mixSeed(seed, 0x1e7707));
  auto unit = [&rng]() {
    Vec3 v;
    do {
      v = Vec3(rng.normal(), rng.normal(), rng.normal());
    } while (v.norm() < 1e-6);
    return v.normalized();
  };
  const Vec3 u = unit(), w = unit();
  return makeSE3(expSO3(rotation_deg * kDeg * u) * T_true.linear(),
                 T_true.translation() + translation_m * w);
}

}  // namespace rigcal::sim
