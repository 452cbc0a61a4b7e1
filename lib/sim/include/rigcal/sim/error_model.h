// Error sources of real lidars beyond the isotropic point noise the estimator models
// (docs/simulator.md "Realistic errors", which names the source of every magnitude). All are off
// by default, so a simulation without them is bit for bit what it was before they existed; every
// random draw of an error source comes from its own stream (mixSeed of the seed and a tag), so
// enabling one never changes the draws of the point noise or of another source.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "rigcal/core/se3.h"
#include "rigcal/sim/lidar_model.h"
#include "rigcal/sim/scene.h"

namespace rigcal::sim {

struct ErrorSettings {
  /// Per-beam intrinsics (spinning lidars: one draw per channel; rosettes: one per lidar), fixed
  /// for a capture, drawn per seed: the ray leaves along the true direction, the lidar reports the
  /// range along its nominal direction.
  bool beam_intrinsics = false;
  double beam_elevation_sigma_deg = 0.03;  ///< per channel [deg]
  double beam_azimuth_sigma_deg = 0.03;    ///< per channel [deg]
  double beam_range_offset_sigma_m = 0.01; ///< per channel (rosette: per lidar) [m]
  double lidar_range_offset_sigma_m = 0.005; ///< common to all beams of a lidar [m]
  double lidar_range_scale_sigma = 3e-4;   ///< common range scale error of a lidar [-]
  /// Range noise and bias that depend on the range, the incidence angle and (rosettes) the
  /// position in the pattern.
  bool range_model = false;
  double range_noise_growth_per_100m = 1.0;  ///< sigma_r(r) = sigma_r (1 + g r / 100 m) [-]
  double rosette_pattern_bias_m = 0.005;     ///< amplitude of the radial pattern bias (1-sigma, per lidar) [m]
  /// Mixed pixels: a footprint that straddles a depth edge returns a range between the two.
  bool mixed_pixels = false;
  double mixed_pixel_probability = 0.5;  ///< of a ray whose footprint straddles an edge [0, 1]
  double mixed_pixel_min_gap_m = 0.05;   ///< depth difference that makes an edge [m]
  /// Surfaces that are not planes: roughness, a warp / curvature of every face, bumpy clutter.
  bool surfaces = false;
  double roughness_sigma_m = 0.0015;  ///< along the normal, independent per point [m]
  double warp_sigma_m = 0.005;        ///< sagitta of a face's bow and amplitude of its waviness [m]
  double warp_wavelength_m = 2.0;     ///< wavelength of the waviness [m]
  double clutter_fraction = 0.3;      ///< share of the small faces (< 6 m^2) that are bumpy clutter
  double clutter_amplitude_m = 0.02;  ///< bump amplitude of clutter faces [m]
  double clutter_wavelength_m = 0.3;  ///< bump wavelength of clutter faces [m]
  /// Scan-level errors: residual platform motion during a stop, per-scan timestamp jitter and a
  /// per-lidar clock offset (continuous sweeps: the scan is taken at stamp + offset + jitter).
  bool scan_level = false;
  double stop_residual_rotation_deg = 0.005;  ///< per (lidar, stop) pose jitter, 1-sigma per axis [deg]
  double stop_residual_translation_m = 0.0005;///< per (lidar, stop) pose jitter, 1-sigma per axis [m]
  double timestamp_jitter_s = 0.0001;         ///< per scan, 1-sigma [s]
  double clock_offset_sigma_s = 0.001;        ///< per lidar (not the base), 1-sigma [s]

  bool any() const { return beam_intrinsics || range_model || mixed_pixels || surfaces || scan_level; }
  /// True when every magnitude is >= 0 and finite, the probability and the clutter fraction are in
  /// [0, 1] and the wavelengths > 0 (checked whether or not the source is on); else false with the
  /// field and the value in *why.
  bool isValid(std::string* why = nullptr) const;
  /// All five sources on, at the magnitudes above.
  static ErrorSettings realistic();
};

/// One lidar's intrinsic errors for a capture (drawn once per seed and lidar).
struct LidarErrors {
  std::vector<double> elevation_rad, azimuth_rad, range_offset_m;  ///< per channel (rosette: 1)
  double range_offset_common_m = 0.0;
  double range_scale = 0.0;      ///< reported range = (1 + scale) r + offsets
  double pattern_bias_m = 0.0;   ///< rosette: bias at the edge of the field (quadratic in the radius)
  double clock_offset_s = 0.0;   ///< continuous sweeps: true scan time - stamped time [s]
};

/// The deformation of one face: offset along its normal at face coordinates (a, b).
struct FaceWarp {
  double bow_m = 0.0;           ///< sagitta of a bowl over the face [m]
  double wave_m = 0.0;          ///< amplitude of the waviness [m]
  double wavelength_m = 1.0;
  double phase_a = 0.0, phase_b = 0.0;
  double offset(const Face& face, double a, double b) const;
};

LidarErrors drawLidarErrors(const ErrorSettings& settings, const LidarModel& model, bool is_base,
                            std::uint64_t seed, std::uint64_t lidar_index);
std::vector<FaceWarp> drawFaceWarps(const ErrorSettings& settings, const std::vector<Face>& faces,
                                    std::uint64_t seed);

/// Parses none | realistic.
bool parseErrorPreset(const std::string& name, ErrorSettings* settings);

}  // namespace rigcal::sim
