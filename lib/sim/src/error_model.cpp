#include "rigcal/sim/error_model.h"

#include <cmath>

#include "rigcal/sim/random.h"

namespace rigcal::sim {

namespace {
constexpr double kDeg = M_PI / 180.0;
constexpr std::uint64_t kLidarTag = 0x1e5e77a1, kFaceTag = 0xface5;
}  // namespace

ErrorSettings ErrorSettings::realistic() {
  ErrorSettings s;
  s.beam_intrinsics = s.range_model = s.mixed_pixels = s.surfaces = s.scan_level = true;
  return s;
}

double FaceWarp::offset(const Face& face, double a, double b) const {
  const double ua = a / std::max(face.half_u, 1e-9), ub = b / std::max(face.half_v, 1e-9);
  // Bowl: zero mean over the face (the mean of u^2 over [-1, 1] is 1/3), sagitta bow_m.
  const double bowl = bow_m * (0.5 * (ua * ua + ub * ub) - 1.0 / 3.0);
  const double k = 2.0 * M_PI / wavelength_m;
  return bowl + wave_m * std::sin(k * a + phase_a) * std::sin(k * b + phase_b);
}

LidarErrors drawLidarErrors(const ErrorSettings& s, const LidarModel& model, bool is_base,
                            std::uint64_t seed, std::uint64_t lidar_index) {
  Rng rng(mixSeed(seed, kLidarTag, lidar_index));
  LidarErrors e;
  const std::size_t n = model.kind == LidarKind::kSpinning ? std::max<std::size_t>(1, model.vertical_angles_deg.size()) : 1;
  for (std::size_t c = 0; c < n; ++c) {
    const double el = rng.normal(), az = rng.normal(), ro = rng.normal();
    const bool per_beam = s.beam_intrinsics && model.kind == LidarKind::kSpinning;
    e.elevation_rad.push_back(per_beam ? s.beam_elevation_sigma_deg * kDeg * el : 0.0);
    e.azimuth_rad.push_back(per_beam ? s.beam_azimuth_sigma_deg * kDeg * az : 0.0);
    e.range_offset_m.push_back(per_beam ? s.beam_range_offset_sigma_m * ro : 0.0);
  }
  const double common = rng.normal(), scale = rng.normal(), pattern = rng.normal(), clock = rng.normal();
  if (s.beam_intrinsics) {
    e.range_offset_common_m = s.lidar_range_offset_sigma_m * common;
    e.range_scale = s.lidar_range_scale_sigma * scale;
  }
  if (s.range_model && model.kind == LidarKind::kRosette) e.pattern_bias_m = s.rosette_pattern_bias_m * pattern;
  if (s.scan_level && !is_base) e.clock_offset_s = s.clock_offset_sigma_s * clock;
  return e;
}

std::vector<FaceWarp> drawFaceWarps(const ErrorSettings& s, const std::vector<Face>& faces,
                                    std::uint64_t seed) {
  std::vector<FaceWarp> out(faces.size());
  if (!s.surfaces) return out;
  for (std::size_t i = 0; i < faces.size(); ++i) {
    Rng rng(mixSeed(seed, kFaceTag, i));
    FaceWarp& w = out[i];
    const double area = 4.0 * faces[i].half_u * faces[i].half_v;
    const bool clutter = area < 6.0 && rng.uniform() < s.clutter_fraction;
    w.bow_m = s.warp_sigma_m * rng.normal();
    w.wave_m = clutter ? s.clutter_amplitude_m : s.warp_sigma_m * std::abs(rng.normal());
    w.wavelength_m = clutter ? s.clutter_wavelength_m : s.warp_wavelength_m;
    w.phase_a = rng.uniform(0.0, 2.0 * M_PI);
    w.phase_b = rng.uniform(0.0, 2.0 * M_PI);
  }
  return out;
}

bool parseErrorPreset(const std::string& name, ErrorSettings* settings) {
  if (name == "none") {
    *settings = ErrorSettings();
  } else if (name == "realistic") {
    *settings = ErrorSettings::realistic();
  } else {
    return false;
  }
  return true;
}

}  // namespace rigcal::sim
