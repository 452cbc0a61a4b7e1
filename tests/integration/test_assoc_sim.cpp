// Voxel association scored with the simulator's plane_id labels:
// on room and outdoor sweeps of car-roof-4 and mid100-avia,
//  - at the true state (final-round settings): purity >= 99 %, recall >= 80 % on faces > 1 m^2;
//  - at a state 2 deg / 0.1 m off (every pose but the first and every extrinsic but the base,
//    first-round settings): purity >= 97 %.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>
#include <tuple>

#include "rigcal/core/voxel/association.h"
#include "rigcal/sim/simulator.h"

using namespace rigcal;

namespace {

struct SweepCase {
  std::string rig;
  sim::SceneKind scene;
};

struct Scored {
  double purity = 0.0;
  double recall = 0.0;  // of points on faces larger than 1 m^2
  std::size_t features = 0;
};

AssociationInput inputFor(const sim::SimulationResult& r, double rotation_deg, double translation_m) {
  AssociationInput in;
  for (std::size_t j = 0; j < r.keyframe_stamps_ns.size(); ++j) {
    const SE3 T = r.T_W_B(r.keyframe_stamps_ns[j]);
    in.T_W_B.push_back(j == 0 ? T : sim::perturbExtrinsic(T, rotation_deg, translation_m, 100 + j));
  }
  for (std::size_t k = 0; k < r.lidars.size(); ++k) {
    const SE3& T = r.lidars[k].T_B_L;
    in.T_B_L.push_back(k == 0 ? T : sim::perturbExtrinsic(T, rotation_deg, translation_m, 200 + k));
    for (std::size_t j = 0; j < r.lidars[k].scans.size(); ++j)
      in.scans.push_back(ScanRef{static_cast<int>(j), static_cast<int>(k), &r.lidars[k].scans[j]});
  }
  return in;
}

VoxelSettings settingsFor(const sim::SimulationResult& r) {
  VoxelSettings s;
  s.num_threads = 2;
  for (const sim::SimulatedLidar& l : r.lidars)
    s.noise_models.push_back(PointNoiseModel{l.range_sigma_m, l.angle_sigma_deg * M_PI / 180.0});
  return s;
}

Scored score(const sim::SimulationResult& r, const AssociationResult& a) {
  std::map<int, std::size_t> total;
  for (const sim::SimulatedLidar& l : r.lidars)
    for (const Scan& s : l.scans)
      for (std::int32_t label : s.label) ++total[label];
  const auto used = clusteredPointsPerLabel(a.labels);
  std::size_t big_total = 0, big_used = 0;
  for (const sim::Face& f : r.faces) {
    if (4.0 * f.half_u * f.half_v <= 1.0) continue;
    big_total += total[f.id];
    const auto it = used.find(f.id);
    big_used += it == used.end() ? 0 : it->second;
  }
  Scored out;
  out.purity = associationPurity(a.labels);
  out.recall = big_total ? static_cast<double>(big_used) / static_cast<double>(big_total) : 0.0;
  out.features = a.features.size();
  return out;
}

class AssocSim : public ::testing::TestWithParam<SweepCase> {};

}  // namespace

TEST_P(AssocSim, PureAndCompleteAtTruthPureWhenPerturbed) {
  sim::SimulationSettings s;
  s.rig = sim::builtinRig(GetParam().rig);
  s.scene.kind = GetParam().scene;
  s.num_threads = 2;
  const sim::SimulationResult r = sim::simulate(s);
  ASSERT_TRUE(r.ok) << r.message;
  const VoxelSettings settings = settingsFor(r);

  const AssociationResult truth = associateVoxels(inputFor(r, 0.0, 0.0), settings.forRound(settings.schedule.size() - 1));
  ASSERT_TRUE(truth.ok()) << truth.message;
  const Scored at_truth = score(r, truth);
  EXPECT_GE(at_truth.purity, 0.99);
  EXPECT_GE(at_truth.recall, 0.80);
  // Every lidar takes part, and every non-base lidar shares features with the base.
  for (std::size_t k = 0; k < r.lidars.size(); ++k) {
    EXPECT_GT(truth.stats.features_per_lidar[k], 20) << r.lidars[k].name;
    EXPECT_GT(truth.stats.features_per_lidar_pair[0][k], 10) << r.lidars[k].name;
  }

  const AssociationResult off = associateVoxels(inputFor(r, 2.0, 0.1), settings.forRound(0));
  ASSERT_TRUE(off.ok()) << off.message;
  const Scored perturbed = score(r, off);
  EXPECT_GE(perturbed.purity, 0.97);
  EXPECT_GT(perturbed.features, 100u);

  std::printf("[ assoc    ] %s %s: truth purity %.4f recall %.3f features %zu (%.0f ms) | 2deg/0.1m purity %.4f "
              "recall %.3f features %zu\n",
              GetParam().rig.c_str(), sim::sceneKindName(GetParam().scene).c_str(), at_truth.purity,
              at_truth.recall, at_truth.features, 1e3 * (truth.stats.grid_time_s + truth.stats.cut_time_s),
              perturbed.purity, perturbed.recall, perturbed.features);
}

INSTANTIATE_TEST_SUITE_P(Sweeps, AssocSim,
                         ::testing::Values(SweepCase{"car-roof-4", sim::SceneKind::kRoom},
                                           SweepCase{"car-roof-4", sim::SceneKind::kOutdoor},
                                           SweepCase{"mid100-avia", sim::SceneKind::kRoom},
                                           SweepCase{"mid100-avia", sim::SceneKind::kOutdoor}),
                         [](const ::testing::TestParamInfo<SweepCase>& info) {
                           std::string name = info.param.rig + "_" + sim::sceneKindName(info.param.scene);
                           for (char& c : name)
                             if (c == '-') c = '_';
                           return name;
                         });

TEST(AssocSimThreads, IdenticalClustersForOneAndTwoThreads) {
  sim::SimulationSettings s;
  s.rig = sim::builtinRig("car-roof-4");
  s.sweep.stops = 8;
  const sim::SimulationResult r = sim::simulate(s);
  ASSERT_TRUE(r.ok) << r.message;
  VoxelSettings settings = settingsFor(r).forRound(1);
  const AssociationInput in = inputFor(r, 0.5, 0.02);
  settings.num_threads = 1;
  const AssociationResult one = associateVoxels(in, settings);
  settings.num_threads = 2;
  const AssociationResult two = associateVoxels(in, settings);
  ASSERT_GT(one.features.size(), 100u);
  ASSERT_EQ(one.features.size(), two.features.size());
  for (std::size_t i = 0; i < one.features.size(); ++i) {
    ASSERT_EQ(one.features[i].observations.size(), two.features[i].observations.size());
    for (std::size_t o = 0; o < one.features[i].observations.size(); ++o) {
      const ClusterObservation &a = one.features[i].observations[o], &b = two.features[i].observations[o];
      ASSERT_TRUE(a.keyframe == b.keyframe && a.lidar == b.lidar && a.cluster.N == b.cluster.N &&
                  a.cluster.P == b.cluster.P && a.cluster.v == b.cluster.v &&
                  a.noise.covariance == b.noise.covariance)
          << "feature " << i << " observation " << o;
    }
  }
}
