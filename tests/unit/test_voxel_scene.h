// Small synthetic scenes for the voxel association tests: labelled points sampled on known planar
// rectangles, expressed in each (keyframe, lidar) frame with range noise along the ray.
#pragma once

#include <Eigen/Geometry>

#include <cmath>
#include <random>
#include <vector>

#include "rigcal/core/scan.h"
#include "rigcal/core/se3.h"
#include "rigcal/core/voxel/association.h"

namespace rigcal::test {

/// A rectangle centre + s u + t w, |s| <= half_u, |t| <= half_w.
struct Rect {
  Vec3 centre, u, w;
  double half_u, half_w;
  int label;
};

/// A 10 x 8 x 3 m box room: floor, ceiling and four walls (labels 0..5).
inline std::vector<Rect> boxRoom() {
  const Vec3 X = Vec3::UnitX(), Y = Vec3::UnitY(), Z = Vec3::UnitZ();
  return {Rect{Vec3(0, 0, -1.0), X, Y, 5.0, 4.0, 0}, Rect{Vec3(0, 0, 2.0), X, Y, 5.0, 4.0, 1},
          Rect{Vec3(5.0, 0, 0.5), Y, Z, 4.0, 1.5, 2},  Rect{Vec3(-5.0, 0, 0.5), Y, Z, 4.0, 1.5, 3},
          Rect{Vec3(0, 4.0, 0.5), X, Z, 5.0, 1.5, 4},  Rect{Vec3(0, -4.0, 0.5), X, Z, 5.0, 1.5, 5}};
}

/// A synthetic rig sweep: scans[j * num_lidars + k] is lidar k at keyframe j.
struct SyntheticSweep {
  std::vector<Scan> scans;
  std::vector<SE3> T_W_B, T_B_L;
  int num_lidars = 0;

  AssociationInput input() const {
    AssociationInput in;
    in.T_W_B = T_W_B;
    in.T_B_L = T_B_L;
    for (std::size_t i = 0; i < scans.size(); ++i)
      in.scans.push_back(ScanRef{static_cast<int>(i) / num_lidars, static_cast<int>(i) % num_lidars, &scans[i]});
    return in;
  }
};

/// Samples points_per_rect points per rectangle for every (keyframe, lidar), uniformly over the
/// rectangle, with Gaussian range noise of sigma_m along the ray from the lidar.
inline SyntheticSweep sampleSweep(const std::vector<Rect>& rects, int num_keyframes, int num_lidars,
                                  int points_per_rect, double sigma_m, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  SyntheticSweep sweep;
  sweep.num_lidars = num_lidars;
  for (int j = 0; j < num_keyframes; ++j)
    sweep.T_W_B.push_back(makeSE3(rotationFromRpy(Vec3(0.0, 0.0, 0.4 * j)), Vec3(0.3 * j, -0.2 * j, 0.05 * j)));
  for (int k = 0; k < num_lidars; ++k)
    sweep.T_B_L.push_back(k == 0 ? SE3::Identity()
                                 : makeSE3(rotationFromRpy(Vec3(0.1 * k, -0.2 * k, 1.5 * k)),
                                           Vec3(0.4 * k, -0.3 * k, 0.1 * k)));
  for (int j = 0; j < num_keyframes; ++j) {
    for (int k = 0; k < num_lidars; ++k) {
      const SE3 G = sweep.T_W_B[static_cast<std::size_t>(j)] * sweep.T_B_L[static_cast<std::size_t>(k)];
      const SE3 G_inv = G.inverse();
      Scan scan;
      scan.points.resize(3, static_cast<Eigen::Index>(rects.size() * static_cast<std::size_t>(points_per_rect)));
      Eigen::Index c = 0;
      for (const Rect& r : rects) {
        for (int i = 0; i < points_per_rect; ++i) {
          const Vec3 p_W = r.centre + uni(rng) * r.half_u * r.u + uni(rng) * r.half_w * r.w;
          Vec3 p_L = G_inv * p_W;
          p_L += sigma_m * gauss(rng) * p_L.normalized();
          scan.points.col(c++) = p_L.cast<float>();
          scan.label.push_back(r.label);
        }
      }
      sweep.scans.push_back(std::move(scan));
    }
  }
  return sweep;
}

}  // namespace rigcal::test
