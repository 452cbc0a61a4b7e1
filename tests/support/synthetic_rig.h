// Synthetic rigs with exact ground-truth associations, built in the tests (no simulator needed):
// random planes around the rig, each (keyframe, lidar) scan sampling points on the planes it sees.
#pragma once

#include <cmath>
#include <random>
#include <vector>

#include "rigcal/core/observations.h"
#include "rigcal/core/rig.h"

namespace rigcal::test {

enum class SyntheticScene {
  kRandomPlanes,  ///< planes of random orientation around the rig
  kField,         ///< patches of one ground plane z = -1.5 m only
  kCorridor,      ///< walls y = +-2 m and floor z = -1.5 m, patches along x only
};

struct SyntheticRigSpec {
  SyntheticScene scene = SyntheticScene::kRandomPlanes;
  int keyframes = 20;
  int lidars = 4;
  int planes = 150;
  int points_per_cluster = 30;
  double noise_m = 0.02;            ///< isotropic point noise sigma
  double yaw_sweep_deg = 360.0;     ///< total yaw over the keyframes
  double wobble_deg = 10.0;         ///< roll/pitch amplitude
  double turntable_radius_m = 1.0;  ///< rig offset from the rotation axis
  double observe_probability = 0.5; ///< chance that a (keyframe, lidar) sees a given plane
  double min_range_m = 2.0, max_range_m = 30.0;
  double patch_half_size_m = 1.0;
  unsigned seed = 1;
};

struct SyntheticRig {
  RigState truth;
  Features features;
  std::vector<Vec3> plane_normals;
  std::vector<double> plane_offsets;
};

inline SE3 randomPerturbation(std::mt19937& rng, double angle_rad, double dist_m) {
  std::normal_distribution<double> n(0.0, 1.0);
  Vec3 a(n(rng), n(rng), n(rng)), b(n(rng), n(rng), n(rng));
  return makeSE3(expSO3(angle_rad * a.normalized()), dist_m * b.normalized());
}

/// Ground-truth rig: lidar 0 is the base; other extrinsics spread around a vehicle roof.
inline std::vector<SE3> syntheticExtrinsics(int lidars) {
  std::vector<SE3> T_B_L = {SE3::Identity()};
  for (int k = 1; k < lidars; ++k) {
    const double yaw = 2.0 * M_PI * k / lidars;
    T_B_L.push_back(makeSE3(rotationFromRpy(Vec3(0.3 * std::sin(k), 0.4 * std::cos(k), yaw)),
                            Vec3(1.2 * std::cos(yaw), 0.8 * std::sin(yaw), -0.3 + 0.1 * k)));
  }
  return T_B_L;
}

inline SyntheticRig makeSyntheticRig(const SyntheticRigSpec& spec,
                                     std::vector<PointNoiseModel>* noise_models = nullptr) {
  std::mt19937 rng(spec.seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  SyntheticRig rig;
  rig.truth.T_B_L = syntheticExtrinsics(spec.lidars);
  // Turntable: rotation about a vertical axis offset from the rig, plus wobble. W = first pose.
  std::vector<SE3> T_A_B;
  for (int j = 0; j < spec.keyframes; ++j) {
    const double s = spec.keyframes > 1 ? static_cast<double>(j) / spec.keyframes : 0.0;
    const double yaw = spec.yaw_sweep_deg * M_PI / 180.0 * s;
    const double w = spec.wobble_deg * M_PI / 180.0;
    const Mat3 R = rotationFromRpy(Vec3(w * std::sin(3.0 * yaw + 0.5), w * std::cos(2.0 * yaw), yaw));
    T_A_B.push_back(makeSE3(R, R * Vec3(spec.turntable_radius_m, 0.0, 0.0)));
  }
  const SE3 T_W_A = T_A_B[0].inverse();
  for (const auto& T : T_A_B) rig.truth.T_W_B.push_back(T_W_A * T);

  for (int i = 0; i < spec.planes; ++i) {
    const Vec3 dir = Vec3(n01(rng), n01(rng), 0.5 * n01(rng)).normalized();
    const double range = spec.min_range_m + (spec.max_range_m - spec.min_range_m) * u01(rng);
    Vec3 centre = range * dir;
    Vec3 normal = Vec3(n01(rng), n01(rng), n01(rng)).normalized();
    if (spec.scene == SyntheticScene::kField) {
      centre = Vec3(centre.x(), centre.y(), -1.5);
      normal = Vec3::UnitZ();
    } else if (spec.scene == SyntheticScene::kCorridor) {
      const int which = i % 3;
      const double x = (2.0 * u01(rng) - 1.0) * spec.max_range_m;
      centre = which == 0 ? Vec3(x, 2.0, 0.0) : which == 1 ? Vec3(x, -2.0, 0.0) : Vec3(x, 0.0, -1.5);
      normal = which == 2 ? Vec3::UnitZ() : Vec3::UnitY();
    }
    const Vec3 e1 = normal.unitOrthogonal(), e2 = normal.cross(e1);
    rig.plane_normals.push_back(normal);
    rig.plane_offsets.push_back(-normal.dot(centre));
    Feature f;
    f.label = i;
    for (int j = 0; j < spec.keyframes; ++j) {
      for (int k = 0; k < spec.lidars; ++k) {
        if (u01(rng) > spec.observe_probability) continue;
        const SE3 G = rig.truth.T_W_B[j] * rig.truth.T_B_L[k];
        const SE3 G_inv = G.inverse();
        ClusterObservation obs;
        obs.keyframe = j;
        obs.lidar = k;
        for (int p = 0; p < spec.points_per_cluster; ++p) {
          const Vec3 p_W = centre + spec.patch_half_size_m * ((2.0 * u01(rng) - 1.0) * e1 +
                                                              (2.0 * u01(rng) - 1.0) * e2);
          Vec3 p_L = G_inv * p_W;
          // Isotropic noise of sigma noise_m, or the lidar's range/angle model when given.
          const Mat3 Sigma = noise_models ? (*noise_models)[k].covariance(p_L)
                                          : Mat3(spec.noise_m * spec.noise_m * Mat3::Identity());
          const Eigen::LLT<Mat3> llt(Sigma);
          p_L += llt.matrixL() * Vec3(n01(rng), n01(rng), n01(rng));
          obs.cluster.add(p_L);
          obs.noise.add(p_L, Sigma);
        }
        f.observations.push_back(obs);
      }
    }
    if (f.observations.size() >= 2) rig.features.push_back(std::move(f));
  }
  return rig;
}

/// The truth with every non-gauge pose and non-base extrinsic perturbed.
inline RigState perturbState(const RigState& truth, std::mt19937& rng, double pose_deg, double pose_m,
                             double ext_deg, double ext_m, int gauge = 0) {
  RigState s = truth;
  for (std::size_t j = 0; j < s.T_W_B.size(); ++j)
    if (static_cast<int>(j) != gauge)
      s.T_W_B[j] = randomPerturbation(rng, pose_deg * M_PI / 180.0, pose_m) * s.T_W_B[j];
  for (std::size_t k = 1; k < s.T_B_L.size(); ++k)
    s.T_B_L[k] = randomPerturbation(rng, ext_deg * M_PI / 180.0, ext_m) * s.T_B_L[k];
  return s;
}

}  // namespace rigcal::test
