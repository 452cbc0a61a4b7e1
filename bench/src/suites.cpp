#include "rigcal/bench/suites.h"

#include <unistd.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <random>

#include "rigcal/core/registration/cayley.h"
#include "rigcal/core/registration/fs3r.h"
#include "rigcal/core/registration/umeyama.h"
#include "rigcal/core/voxel/association.h"
#include "rigcal/io/config.h"
#include "rigcal/io/load_capture.h"
#include "rigcal/io/output_folder.h"
#include "rigcal/core/error.h"
#include "rigcal/search/nearest_neighbors.h"
#include "rigcal/sim/rig_yaml.h"
#include "rigcal/pipeline/calibrate.h"
#include "rigcal/sim/simulator.h"
#include "measure.h"

namespace rigcal::bench {

namespace fs = std::filesystem;

namespace {

constexpr double kDeg = 180.0 / M_PI;

using measure::Stopwatch;
using measure::timed;

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

Timing medianTiming(const std::vector<Timing>& t) {
  std::vector<double> c, w;
  for (const Timing& x : t) {
    c.push_back(x.cpu_s);
    w.push_back(x.wall_s);
  }
  return Timing{median(c), median(w)};
}

/// The sample sweep's simulator settings (sample_data/README.md), the first `stops` of its stops.
sim::SimulationResult simulateSweep(bool outdoor, int stops, int total_stops = 24) {
  sim::SimulationSettings s;
  s.rig = sim::builtinRig("car-roof-4");
  s.scene.kind = outdoor ? sim::SceneKind::kOutdoor : sim::SceneKind::kRoom;
  if (outdoor) {
    s.scene.length_m = 40.0;
  }
  s.sweep.wobble_deg = 2.0;
  s.seed = outdoor ? 77 : 2024;
  s.num_threads = 1;
  for (int i = 0; i < stops; ++i) s.sweep.stop_angles_deg.push_back(360.0 * i / total_stops);
  sim::SimulationResult r = sim::simulate(s);
  if (!r.ok) throw Error(ErrorKind::kData, "simulation failed: " + r.message);
  return r;
}

std::vector<SE3> keyframePoses(const sim::SimulationResult& sim) {
  std::vector<SE3> T;
  for (std::int64_t stamp : sim.keyframe_stamps_ns) T.push_back(sim.T_W_B(stamp));
  return T;
}

// ---- association ----------------------------------------------------------------------------

struct WorldPoints {
  Eigen::Matrix3Xf points;
  std::vector<std::int32_t> labels;  ///< empty when the scans have none
};

WorldPoints worldPoints(const AssociationInput& in) {
  std::size_t n = 0;
  bool labelled = true;
  for (const ScanRef& r : in.scans) {
    n += r.scan->size();
    labelled = labelled && r.scan->hasLabels();
  }
  WorldPoints w;
  w.points.resize(3, static_cast<Eigen::Index>(n));
  if (labelled) w.labels.reserve(n);
  Eigen::Index c = 0;
  for (const ScanRef& r : in.scans) {
    const Eigen::Isometry3f G = (in.T_W_B[r.keyframe] * in.T_B_L[r.lidar]).cast<float>();
    for (Eigen::Index i = 0; i < r.scan->points.cols(); ++i) w.points.col(c++) = G * r.scan->points.col(i);
    if (labelled) w.labels.insert(w.labels.end(), r.scan->label.begin(), r.scan->label.end());
  }
  return w;
}

struct KnnPlanes {
  std::size_t planar = 0;
  double same_label = 0.0, labelled_neighbours = 0.0;
};

// The baseline: k-d tree over the world points, the k nearest neighbours of every point and a
// plane fit (scatter eigenvalues) of each neighbourhood - the correspondence search of a
// point-to-plane ICP / LOAM-style calibrator, once per iteration.
KnnPlanes knnPlaneFit(const WorldPoints& w, int k, double planarity) {
  KnnPlanes out;
  const NearestNeighbors tree(w.points);
  const bool labelled = !w.labels.empty();
  for (Eigen::Index i = 0; i < w.points.cols(); ++i) {
    const std::vector<Neighbor> nn = tree.knn(w.points.col(i).cast<double>(), k);
    if (static_cast<int>(nn.size()) < 3) continue;
    Vec3 mean = Vec3::Zero();
    for (const Neighbor& q : nn) mean += w.points.col(q.index).cast<double>();
    mean /= static_cast<double>(nn.size());
    Mat3 S = Mat3::Zero();
    for (const Neighbor& q : nn) {
      const Vec3 d = w.points.col(q.index).cast<double>() - mean;
      S += d * d.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Mat3> es;
    es.computeDirect(S, Eigen::EigenvaluesOnly);
    const Vec3 l = es.eigenvalues();  // ascending
    if (!(l(1) > 0.0) || l(0) / l(1) >= planarity) continue;
    ++out.planar;
    if (labelled) {
      const std::int32_t own = w.labels[static_cast<std::size_t>(i)];
      for (const Neighbor& q : nn) {
        out.labelled_neighbours += 1.0;
        out.same_label += own >= 0 && w.labels[static_cast<std::size_t>(q.index)] == own;
      }
    }
  }
  return out;
}

AssociationCase associationCase(const std::string& name, const sim::SimulationResult& sim,
                                const AssociationSuiteSettings& settings) {
  AssociationInput in;
  in.T_W_B = keyframePoses(sim);
  VoxelSettings vs;
  for (std::size_t k = 0; k < sim.lidars.size(); ++k) {
    const sim::SimulatedLidar& l = sim.lidars[k];
    in.T_B_L.push_back(l.T_B_L);
    vs.noise_models.push_back(PointNoiseModel{l.range_sigma_m, l.angle_sigma_deg * M_PI / 180.0});
    for (std::size_t j = 0; j < l.scans.size(); ++j)
      in.scans.push_back(ScanRef{static_cast<int>(j), static_cast<int>(k), &l.scans[j]});
  }
  vs = vs.forRound(1);  // the middle round of the default schedule (as tests/benchmarks/bench_association)
  vs.num_threads = 1;
  const WorldPoints w = worldPoints(in);

  AssociationCase c;
  c.name = name;
  c.scans = static_cast<int>(in.scans.size());
  c.points = static_cast<std::size_t>(w.points.cols());
  std::vector<Timing> tv, tk;
  AssociationResult a;
  KnnPlanes kp;
  for (int r = 0; r < std::max(1, settings.repeats); ++r) {
    tv.push_back(timed([&] { a = associateVoxels(in, vs); }));
    tk.push_back(timed([&] { kp = knnPlaneFit(w, settings.knn, settings.knn_planarity); }));
  }
  c.voxel = medianTiming(tv);
  c.kdtree = medianTiming(tk);
  c.ratio_cpu = c.kdtree.cpu_s / c.voxel.cpu_s;
  c.ratio_wall = c.kdtree.wall_s / c.voxel.wall_s;
  c.voxel_features = static_cast<int>(a.features.size());
  c.voxel_points_used = a.stats.points_used;
  if (!w.labels.empty() && !a.labels.empty()) c.voxel_purity = associationPurity(a.labels);
  c.kdtree_planar = kp.planar;
  if (kp.labelled_neighbours > 0.0) c.kdtree_purity = kp.same_label / kp.labelled_neighbours;
  return c;
}

// ---- registration ---------------------------------------------------------------------------

Vec3 randomUnit(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Vec3 v(n(rng), n(rng), n(rng));
  return v.normalized();
}

/// Truth perturbed on the left by exactly deg and m in random directions.
SE3 perturbed(const SE3& truth, double deg, double m, std::mt19937& rng) {
  const Mat3 R = expSO3(randomUnit(rng) * deg / kDeg);
  return makeSE3(R * truth.linear(), R * truth.translation() + randomUnit(rng) * m);
}

struct ScanPair {
  std::string name;
  Eigen::Matrix3Xf source, target;
  SE3 truth;  ///< T_target_source
};

RegistrationMethodRun registerWith(const std::string& method, const ScanPair& p, const SE3& start,
                                   const RegistrationSuiteSettings& s) {
  RegistrationMethodRun r;
  r.method = method;
  SE3 T = start;
  const Timing t = timed([&] {
    if (method == "pcl_gicp") {
      GicpSettings g = s.gicp;
      const GicpResult gr = gicp(p.source, p.target, start, g);
      T = gr.T_target_source;
      r.iterations = gr.iterations;
      r.status = toString(gr.status);
    } else {
      IcpSettings is = s.icp;
      is.method = method == "icp_point_to_plane" ? IcpMethod::kPointToPlane : IcpMethod::kPointToPointFs3r;
      const IcpTarget target(p.target, is.method == IcpMethod::kPointToPlane, is.normal_neighbors);
      const IcpResult ir = icp(p.source, target, start, is);
      T = ir.T_target_source;
      r.iterations = ir.iterations;
      r.status = toString(ir.status);
    }
  });
  r.time = t;
  r.error = poseError(T, p.truth);
  return r;
}

template <typename Solve>
SolverRun solverRun(const std::string& name, int points, const Eigen::Matrix3Xd& src, const Eigen::Matrix3Xd& dst,
                    const SE3& truth, int repeats, Solve solve) {
  SolverRun r;
  r.solver = name;
  r.points = points;
  const int inner = std::max(1, 200000 / std::max(points, 1));
  std::vector<double> per;
  SE3 T = SE3::Identity();
  for (int rep = 0; rep < repeats; ++rep) {
    const Timing t = timed([&] {
      for (int i = 0; i < inner; ++i) T = solve(src, dst);
    });
    per.push_back(t.cpu_s / inner);
  }
  r.median_s = median(per);
  r.error = poseError(T, truth);
  return r;
}

// ---- ICP-based calibration ------------------------------------------------------------------

/// Mean of transforms about a reference: ref * Exp(mean_j Log(ref^-1 T_j)), twice.
SE3 meanPose(const std::vector<SE3>& T, SE3 ref) {
  if (T.empty()) return ref;
  for (int it = 0; it < 2; ++it) {
    Vec6 sum = Vec6::Zero();
    for (const SE3& x : T) sum += logSE3(ref.inverse() * x);
    ref = ref * expSE3(sum / static_cast<double>(T.size()));
  }
  return ref;
}

CalibrationErrors calibrationErrors(const std::vector<std::string>& names, const std::vector<SE3>& initial,
                                    const std::vector<SE3>& final_T, const std::map<std::string, SE3>& truth) {
  CalibrationErrors e;
  for (std::size_t k = 1; k < names.size(); ++k) {
    const auto it = truth.find(names[k]);
    if (it == truth.end()) continue;
    e.lidars.push_back(names[k]);
    e.initial.push_back(poseError(initial[k], it->second));
    e.final.push_back(poseError(final_T[k], it->second));
    e.max_deg = std::max(e.max_deg, e.final.back().deg);
    e.max_m = std::max(e.max_m, e.final.back().m);
  }
  return e;
}

}  // namespace

PoseError poseError(const SE3& estimate, const SE3& truth) {
  return PoseError{rotationDistance(estimate, truth) * kDeg, translationDistance(estimate, truth)};
}

AssociationSuiteResult runAssociationSuite(const AssociationSuiteSettings& settings) {
  const Stopwatch total;
  AssociationSuiteResult out;
  {
    const sim::SimulationResult sample = simulateSweep(false, settings.sample_stops);
    out.cases.push_back(associationCase("sample sweep (room)", sample, settings));
  }
  {
    const sim::SimulationResult synthetic = simulateSweep(true, settings.synthetic_stops, settings.synthetic_stops);
    out.cases.push_back(associationCase("synthetic outdoor", synthetic, settings));
  }
  out.total_s = total.elapsed().wall_s;
  return out;
}

RegistrationSuiteResult runRegistrationSuite(const RegistrationSuiteSettings& settings) {
  const Stopwatch total;
  RegistrationSuiteResult out;
  const sim::SimulationResult sim = simulateSweep(false, settings.sample_stops);
  const std::vector<SE3> T_W_B = keyframePoses(sim);
  std::mt19937 rng(settings.seed);

  // Closed-form solvers on known correspondences: the sample's world points, moved by a known
  // transform, 1 cm noise on the target.
  {
    std::vector<Eigen::Matrix3Xf> all;
    Eigen::Index n_all = 0;
    for (std::size_t j = 0; j < sim.lidars[0].scans.size(); ++j) {
      all.push_back((T_W_B[j].cast<float>()) * sim.lidars[0].scans[j].points);
      n_all += all.back().cols();
    }
    Eigen::Matrix3Xd pool(3, n_all);
    Eigen::Index c = 0;
    for (const auto& a : all) {
      pool.middleCols(c, a.cols()) = a.cast<double>();
      c += a.cols();
    }
    std::normal_distribution<double> noise(0.0, 0.01);
    for (int N : settings.solver_points) {
      if (N < 3) continue;
      Eigen::Matrix3Xd src(3, N);
      for (int i = 0; i < N; ++i) src.col(i) = pool.col(static_cast<Eigen::Index>(i) % pool.cols());
      const SE3 truth = perturbed(SE3::Identity(), 20.0, 1.0, rng);
      Eigen::Matrix3Xd dst = truth * src;
      for (int i = 0; i < N; ++i) dst.col(i) += Vec3(noise(rng), noise(rng), noise(rng));
      const int reps = std::max(1, settings.repeats);
      out.solvers.push_back(solverRun("fs3r", N, src, dst, truth, reps, [](const auto& a, const auto& b) {
        return registration::fs3r(a, b).T_target_source();
      }));
      out.solvers.push_back(solverRun("svd_umeyama", N, src, dst, truth, reps, [](const auto& a, const auto& b) {
        return registration::umeyama3(a, b).T_target_source();
      }));
      out.solvers.push_back(solverRun("cayley", N, src, dst, truth, reps, [](const auto& a, const auto& b) {
        const registration::CayleyResult r = registration::cayleyRegistration(a, b);
        return makeSE3(r.R, Vec3(r.t));
      }));
    }
  }

  // Scan pairs: consecutive stops of the base lidar, and a non-base lidar onto the base lidar at
  // the same stop (truth T_B_L).
  std::vector<ScanPair> pairs;
  const int M = static_cast<int>(T_W_B.size());
  const int K = static_cast<int>(sim.lidars.size());
  for (int p = 0; p < settings.pairs_per_kind && M >= 2; ++p) {
    const int j = (p * std::max(1, (M - 1) / std::max(1, settings.pairs_per_kind))) % (M - 1);
    ScanPair sp;
    sp.name = sim.lidars[0].name + " stop " + std::to_string(j) + "->" + std::to_string(j + 1);
    sp.source = voxelDownsample(sim.lidars[0].scans[j].points, settings.voxel_m);
    sp.target = voxelDownsample(sim.lidars[0].scans[j + 1].points, settings.voxel_m);
    sp.truth = T_W_B[j + 1].inverse() * T_W_B[j];
    pairs.push_back(sp);
  }
  for (int p = 0; p < settings.pairs_per_kind && K >= 2; ++p) {
    const int k = 1 + p % (K - 1);
    const int j = (p * 5) % M;
    ScanPair sp;
    sp.name = sim.lidars[k].name + "->" + sim.lidars[0].name + " stop " + std::to_string(j);
    sp.source = voxelDownsample(sim.lidars[k].scans[j].points, settings.voxel_m);
    sp.target = voxelDownsample(sim.lidars[0].scans[j].points, settings.voxel_m);
    sp.truth = sim.lidars[k].T_B_L;
    pairs.push_back(sp);
  }
  const std::vector<std::string> methods = {"icp_point_to_point_fs3r", "icp_point_to_plane", "pcl_gicp"};
  for (const ScanPair& p : pairs) {
    RegistrationPair rp;
    rp.name = p.name;
    rp.source_points = static_cast<std::size_t>(p.source.cols());
    rp.target_points = static_cast<std::size_t>(p.target.cols());
    const SE3 start = perturbed(p.truth, settings.start_error_deg, settings.start_error_m, rng);
    rp.start = poseError(start, p.truth);
    std::vector<std::vector<RegistrationMethodRun>> runs(methods.size());
    for (int rep = 0; rep < std::max(1, settings.repeats); ++rep)
      for (std::size_t m = 0; m < methods.size(); ++m) runs[m].push_back(registerWith(methods[m], p, start, settings));
    for (auto& r : runs) {
      std::vector<Timing> t;
      for (const auto& x : r) t.push_back(x.time);
      RegistrationMethodRun m = r.back();
      m.time = medianTiming(t);
      rp.methods.push_back(m);
    }
    out.pairs.push_back(rp);
  }
  for (std::size_t m = 0; m < methods.size(); ++m) {
    RegistrationSuiteResult::Summary s;
    s.method = methods[m];
    std::vector<double> cpu, deg, met;
    for (const auto& p : out.pairs) {
      cpu.push_back(p.methods[m].time.cpu_s);
      deg.push_back(p.methods[m].error.deg);
      met.push_back(p.methods[m].error.m);
      s.max_error_deg = std::max(s.max_error_deg, p.methods[m].error.deg);
      s.max_error_m = std::max(s.max_error_m, p.methods[m].error.m);
    }
    s.median_cpu_s = median(cpu);
    s.median_error_deg = median(deg);
    s.median_error_m = median(met);
    out.summary.push_back(s);
  }
  out.total_s = total.elapsed().wall_s;
  return out;
}

IcpCalibrationResult icpCalibration(const KeyframedCapture& capture, const std::vector<SE3>& T_B_L_init,
                                    const IcpCalibrationSettings& settings) {
  const Stopwatch total;
  IcpCalibrationResult out;
  out.T_B_L = T_B_L_init;
  out.T_W_B = capture.T_W_B;
  const int K = static_cast<int>(capture.lidars.size());
  const int M = static_cast<int>(capture.T_W_B.size());
  std::vector<std::vector<GicpCloud>> local(K);
  out.preprocessing = timed([&] {
    for (int k = 0; k < K; ++k)
      for (const Scan& s : capture.lidars[k].scans)
        local[k].push_back(gicpCloud(voxelDownsample(s.points, settings.scan_voxel_m), settings.covariance));
  });
  const auto keyframeOf = [&](int k, std::size_t i) { return capture.lidars[k].keyframe[i]; };

  for (int round = 0; round < settings.max_rounds; ++round) {
    IcpCalibrationRound rr;
    // (1) Extrinsics: every non-base scan onto the base map at the current poses.
    rr.extrinsic_step = timed([&] {
      GicpCloud map;
      for (std::size_t i = 0; i < local[0].size(); ++i) append(&map, transformed(local[0][i], out.T_W_B[keyframeOf(0, i)]));
      const GicpTarget target(std::move(map));
      for (int k = 1; k < K; ++k) {
        std::vector<SE3> candidates;
        for (std::size_t i = 0; i < local[k].size(); ++i) {
          const SE3& T_W_B = out.T_W_B[keyframeOf(k, i)];
          const GicpResult g = target.align(local[k][i], T_W_B * out.T_B_L[k], settings.gicp);
          ++out.gicp_calls;
          if (g.ok()) candidates.push_back(T_W_B.inverse() * g.T_target_source);
        }
        const SE3 next = meanPose(candidates, out.T_B_L[k]);
        const PoseError d = poseError(next, out.T_B_L[k]);
        rr.max_change_deg = std::max(rr.max_change_deg, d.deg);
        rr.max_change_m = std::max(rr.max_change_m, d.m);
        out.T_B_L[k] = next;
      }
    });
    // (2) Poses: each base scan onto the map of every other keyframe's scans of all lidars.
    rr.pose_step = timed([&] {
      for (int j = 1; j < M; ++j) {
        GicpCloud map;
        GicpCloud source;
        bool has_source = false;
        for (int k = 0; k < K; ++k)
          for (std::size_t i = 0; i < local[k].size(); ++i) {
            const int kf = keyframeOf(k, i);
            if (kf == j) {
              if (k == 0) {
                source = local[k][i];
                has_source = true;
              }
              continue;
            }
            append(&map, transformed(local[k][i], out.T_W_B[kf] * out.T_B_L[k]));
          }
        if (!has_source) continue;
        const GicpTarget target(std::move(map));
        const GicpResult g = target.align(source, out.T_W_B[j], settings.gicp);
        ++out.gicp_calls;
        if (!g.ok()) continue;
        const PoseError d = poseError(g.T_target_source, out.T_W_B[j]);
        rr.max_change_deg = std::max(rr.max_change_deg, d.deg);
        rr.max_change_m = std::max(rr.max_change_m, d.m);
        out.T_W_B[j] = g.T_target_source;
      }
    });
    out.rounds.push_back(rr);
    if (rr.max_change_deg < settings.convergence_deg && rr.max_change_m < settings.convergence_m) {
      out.converged = true;
      break;
    }
  }
  out.total = total.elapsed();
  return out;
}

std::string findSampleData() {
  std::vector<fs::path> candidates;
  if (const char* env = std::getenv("RIGCAL_SAMPLE_DATA")) candidates.emplace_back(env);
  candidates.emplace_back("sample_data");
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    candidates.push_back(exe.parent_path() / ".." / ".." / "sample_data");
    candidates.push_back(exe.parent_path() / ".." / "share" / "rigcal" / "sample_data");
  }
  for (const fs::path& c : candidates)
    if (fs::exists(c / "config.yaml", ec)) return fs::absolute(c).lexically_normal().string();
  return "";
}

PipelineSuiteResult runPipelineSuite(const PipelineSuiteSettings& settings) {
  const Stopwatch total;
  PipelineSuiteResult out;
  if (settings.sample_dir.empty()) throw Error(ErrorKind::kUsage, "no sample_data folder found (set RIGCAL_SAMPLE_DATA)");
  const fs::path sample(settings.sample_dir);
  Config config = loadConfig((sample / "config.yaml").string());
  const std::map<std::string, SE3> truth = sim::readGroundTruthExtrinsics((sample / "ground_truth.yaml").string());

  // Fewer keyframes: a temporary sweep of links to every n-th stop's files.
  fs::path tmp;
  if (settings.stop_stride > 1 || settings.max_stops > 0) {
    tmp = fs::temp_directory_path() / ("rigcal-bench-" + std::to_string(::getpid()));
    fs::remove_all(tmp);
    for (const auto& entry : fs::directory_iterator(config.data_dir)) {
      if (!entry.is_directory()) continue;
      std::vector<fs::path> files;
      for (const auto& f : fs::directory_iterator(entry.path())) files.push_back(f.path());
      std::sort(files.begin(), files.end());
      const fs::path dir = tmp / "sweep" / entry.path().filename();
      fs::create_directories(dir);
      int used = 0;
      for (std::size_t i = 0; i < files.size(); i += static_cast<std::size_t>(std::max(1, settings.stop_stride))) {
        if (settings.max_stops > 0 && used >= settings.max_stops) break;
        fs::create_symlink(fs::absolute(files[i]), dir / files[i].filename());
        ++used;
      }
    }
    config.data_dir = (tmp / "sweep").string();
  }

  CalibrateSettings cs = io::calibrateSettings(config);
  cs.num_threads = std::max(1, settings.num_threads);
  CalibrationRun run;
  out.rigcal = timed([&] { run = calibrate(io::loadCapture(config), cs); });
  const CalibrationResult& r = run.result;
  for (const StageTiming& st : r.runtime) out.stages.push_back({st.name, st.seconds});
  for (const StageHistory& h : r.history) out.ba_stages.push_back({h.name, h.seconds});
  const fs::path out_dir = fs::temp_directory_path() / ("rigcal-bench-out-" + std::to_string(::getpid()));
  out.outputs = timed([&] { io::writeOutputFolder(run.result, run.before, run.after, out_dir.string()); });
  out.stages.push_back({"report and output files", out.outputs.wall_s});
  std::error_code ec;
  fs::remove_all(out_dir, ec);
  out.rigcal_status = toString(r.status);
  out.rigcal_iterations = r.iterations;
  out.keyframes = static_cast<int>(r.keyframe_stamps_ns.size());
  std::vector<SE3> initial, final_T;
  for (const LidarResult& l : r.lidars) {
    out.lidars.push_back(l.name);
    initial.push_back(l.T_base_lidar_initial);
    final_T.push_back(l.T_base_lidar);
  }
  out.rigcal_errors = calibrationErrors(out.lidars, initial, final_T, truth);

  // The baseline from the same start: the capture calibrate() read (scans, keyframes, initial
  // trajectory) and the same initial extrinsics.
  out.icp = icpCalibration(run.capture, initial, settings.icp);
  out.icp_errors = calibrationErrors(out.lidars, initial, out.icp.T_B_L, truth);
  if (!tmp.empty()) fs::remove_all(tmp, ec);
  out.total_s = total.elapsed().wall_s;
  return out;
}

}  // namespace rigcal::bench
