// Lidar models of the simulator: the beam pattern of one scan (ray directions in the lidar frame
// and the time of each ray within the scan) plus the noise each unit adds.
//
// Lidar frame L: x forward, y left, z up. Spinning units turn about z (azimuth from x towards y);
// solid-state (rosette) units look along +x.
#pragma once

#include <string>
#include <vector>

#include "rigcal/core/noise_defaults.h"
#include "rigcal/core/se3.h"

namespace rigcal::sim {

enum class LidarKind { kSpinning, kRosette };
enum class FovShape { kCircular, kRectangular };

struct LidarNoise {
  double range_sigma_m = kDefaultRangeSigmaM;     ///< 1-sigma range noise along the ray [m]
  double angle_sigma_deg = kDefaultAngleSigmaDeg; ///< 1-sigma angular noise of the ray direction, per axis [deg]
  double dropout = 0.0;           ///< probability that a ray returns nothing [0, 1]
};

struct LidarModel {
  LidarKind kind = LidarKind::kSpinning;
  // Spinning multi-beam:
  std::vector<double> vertical_angles_deg;  ///< one elevation per channel [deg], + is up
  double azimuth_resolution_deg = 0.2;      ///< azimuth step between firings [deg]
  // Rosette (non-repetitive, two counter-rotating prisms):
  FovShape fov_shape = FovShape::kCircular;
  double fov_h_deg = 38.4;        ///< circular: the full cone angle; rectangular: horizontal [deg]
  double fov_v_deg = 38.4;        ///< rectangular: vertical field [deg] (circular: ignored)
  double point_rate_hz = 100000;  ///< rosette points per second [1/s]
  double prism_rate_hz = 76.3;    ///< rotation rate of the first prism [Hz]
  double prism_ratio = -0.6180339887;  ///< second prism rate / first (irrational: non-repetitive)
  // Both:
  double scan_period_s = 0.1;  ///< duration of one scan [s]
  double min_range_m = 0.5;    ///< returns closer than this are dropped [m]
  double max_range_m = 100.0;  ///< returns farther than this are dropped [m]
  LidarNoise noise;

  int channels() const { return static_cast<int>(vertical_angles_deg.size()); }
};

/// One ray of a scan: unit direction in L and its firing time relative to the scan start [s].
struct Beam {
  Vec3 dir_L = Vec3::UnitX();
  double dt_s = 0.0;
};

/// The rays of one scan starting at absolute time scan_start_s [s] (rosettes depend on it: the
/// pattern never repeats). Spinning: azimuth-major, channels in order within one firing.
std::vector<Beam> scanBeams(const LidarModel& model, double scan_start_s);

/// Spinning model with n channels spread evenly over [lowest_deg, highest_deg].
LidarModel spinningLidar(int channels, double lowest_deg, double highest_deg,
                         double azimuth_resolution_deg);
/// A Livox MID-40-like rosette: 38.4 deg circular field.
LidarModel mid40Lidar();
/// A Livox AVIA-like rosette: 70.4 x 77.2 deg field.
LidarModel aviaLidar();

std::string lidarKindName(LidarKind kind);
bool parseLidarKind(const std::string& name, LidarKind* kind);

}  // namespace rigcal::sim
