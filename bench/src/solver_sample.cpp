// The sample sweep as the solver suite's scene (bench_solver.h): the same ingest and voxel
// association as `rigcal calibrate` (pipeline/calibrate.cpp), once, at the start state, keeping
// the associated point indices so the baselines see exactly the points rigcal's clusters hold.
#include <chrono>
#include <cmath>
#include <map>

#include "rigcal/core/voxel/association.h"
#include "rigcal/io/config.h"
#include "rigcal/io/load_capture.h"
#include "rigcal/core/error.h"
#include "rigcal/sim/rig_yaml.h"
#include "rigcal/bench/solver.h"
#include "rigcal/pipeline/capture.h"
#include "rigcal/pipeline/initial_guess.h"

namespace rigcal::bench {

BenchScene makeSampleScene(const SampleSceneSettings& settings, SampleSceneInfo* info) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const Config config = loadConfig(settings.config_path);
  const KeyframedCapture cap = keyframeCapture(io::loadCapture(config), io::calibrateSettings(config));
  const auto t_read = Clock::now();
  const int M = static_cast<int>(cap.keyframe_stamps_ns.size());
  const int K = static_cast<int>(cap.lidars.size());

  BenchScene scene;
  scene.start.T_W_B = cap.T_W_B;
  scene.start.T_B_L = initialExtrinsics(cap, InitialGuessSettings{});
  const std::map<std::string, SE3> truth = sim::readGroundTruthExtrinsics(settings.ground_truth_path);
  scene.truth.T_W_B = cap.T_W_B;  // not scored
  for (const auto& l : cap.lidars) {
    const auto it = truth.find(l.name);
    if (it == truth.end())
      throw Error(ErrorKind::kData, settings.ground_truth_path, "lidars." + l.name + ": missing");
    scene.truth.T_B_L.push_back(it->second);
  }

  VoxelSettings vs = VoxelSettings{}.forRound(static_cast<std::size_t>(std::max(0, settings.association_round)));
  vs.num_threads = settings.num_threads;
  vs.keep_point_indices = true;
  vs.noise_models.clear();
  std::vector<double> sigma(K);
  for (int k = 0; k < K; ++k) {
    vs.noise_models.push_back(pointNoiseModel(cap.lidars[k].noise));
    sigma[k] = vs.noise_models[k].range_sigma_m;
  }
  AssociationInput in;
  std::map<std::pair<int, int>, const Scan*> scan_of;
  for (int k = 0; k < K; ++k)
    for (std::size_t i = 0; i < cap.lidars[k].scans.size(); ++i) {
      in.scans.push_back(ScanRef{cap.lidars[k].keyframe[i], k, &cap.lidars[k].scans[i]});
      scan_of[{cap.lidars[k].keyframe[i], k}] = &cap.lidars[k].scans[i];
    }
  in.T_W_B = scene.start.T_W_B;
  in.T_B_L = scene.start.T_B_L;
  const AssociationResult a = associateVoxels(in, vs);
  if (!a.ok()) throw Error(ErrorKind::kData, "association: " + a.message);
  for (std::size_t i = 0; i < a.features.size(); ++i) {
    const Feature& f = a.features[i];
    PointFeature pf;
    pf.kind = f.kind;
    for (std::size_t o = 0; o < f.observations.size(); ++o) {
      const Scan& s = *scan_of.at({f.observations[o].keyframe, f.observations[o].lidar});
      const auto& idx = a.point_indices[i][o];
      PointObservation po;
      po.keyframe = f.observations[o].keyframe;
      po.lidar = f.observations[o].lidar;
      po.points_L.resize(3, static_cast<Eigen::Index>(idx.size()));
      for (std::size_t c = 0; c < idx.size(); ++c) po.points_L.col(static_cast<Eigen::Index>(c)) = s.points.col(idx[c]).cast<double>();
      pf.observations.push_back(std::move(po));
    }
    if (pf.observations.size() >= 2) scene.features.push_back(std::move(pf));
  }

  if (info) {
    info->keyframes = M;
    info->lidars = K;
    info->lidar_names.clear();
    for (const auto& l : cap.lidars) info->lidar_names.push_back(l.name);
    info->noise_sigma_m = sigma;
    info->trajectory_source = cap.trajectory_source;
    info->points_read = 0.0;
    for (const auto& l : cap.lidars) info->points_read += static_cast<double>(l.points);
    info->read_s = std::chrono::duration<double>(t_read - t0).count();
    info->associate_s = std::chrono::duration<double>(Clock::now() - t_read).count();
    const ExtrinsicErrors e = extrinsicErrors(scene.start, scene.truth);
    info->start_max_error_deg = e.max_deg;
    info->start_max_error_m = e.max_m;
  }
  return scene;
}

}  // namespace rigcal::bench
