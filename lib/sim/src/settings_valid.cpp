// isValid of the simulator's settings structs (scene, sweep, noise, error sources and the whole
// SimulationSettings), in the SettingsCheck style of every settings struct.
#include <cmath>
#include <string>
#include <utility>

#include "rigcal/core/settings/settings_check.h"
#include "rigcal/sim/error_model.h"
#include "rigcal/sim/scene.h"
#include "rigcal/sim/simulator.h"
#include "rigcal/sim/sweep.h"

namespace rigcal::sim {

using detail::SettingsCheck;

namespace {

bool positiveFinite(double v) { return v > 0.0 && std::isfinite(v); }
bool nonNegativeFinite(double v) { return v >= 0.0 && std::isfinite(v); }
bool fraction(double v) { return v >= 0.0 && v <= 1.0; }

}  // namespace

bool SceneSettings::isValid(std::string* why) const {
  return SettingsCheck(why)
      .require(positiveFinite(length_m), "length_m", "> 0", length_m)
      .require(positiveFinite(width_m), "width_m", "> 0", width_m)
      .require(positiveFinite(height_m), "height_m", "> 0", height_m)
      .ok();
}

bool SweepSettings::isValid(std::string* why) const {
  const bool stop_and_go = mode == SweepMode::kStopAndGo;
  bool angles_finite = true;
  for (double a : stop_angles_deg) angles_finite = angles_finite && std::isfinite(a);
  return SettingsCheck(why)
      .require(!stop_and_go || !stop_angles_deg.empty() || stops >= 1, "stops", ">= 1", stops)
      .require(!stop_and_go || !record_between_stops || (move_s > 0.0 && move_s < stop_interval_s), "move_s",
               "in (0, stop_interval_s)", move_s)
      .rule(!stop_and_go || angles_finite, "stop_angles_deg", "must be finite")
      .require(mode != SweepMode::kContinuous || rate_deg_s > 0.0, "rate_deg_s", "> 0", rate_deg_s)
      .require(mode != SweepMode::kVehicleLoop || loop_radius_m > 0.0, "loop_radius_m", "> 0", loop_radius_m)
      .require(mode != SweepMode::kVehicleLoop || loop_speed_m_s > 0.0, "loop_speed_m_s", "> 0", loop_speed_m_s)
      .require(sweep_angle_deg > 0.0, "sweep_angle_deg", "> 0", sweep_angle_deg)
      .require(keyframe_every >= 1, "keyframe_every", ">= 1", keyframe_every)
      .ok();
}

bool NoiseSettings::isValid(std::string* why) const {
  return SettingsCheck(why).require(nonNegativeFinite(scale), "scale", ">= 0", scale).ok();
}

bool ErrorSettings::isValid(std::string* why) const {
  // The magnitudes: sigmas, amplitudes, gaps and growth rates, each >= 0.
  const std::pair<const char*, double> magnitudes[] = {
      {"beam_elevation_sigma_deg", beam_elevation_sigma_deg},
      {"beam_azimuth_sigma_deg", beam_azimuth_sigma_deg},
      {"beam_range_offset_sigma_m", beam_range_offset_sigma_m},
      {"lidar_range_offset_sigma_m", lidar_range_offset_sigma_m},
      {"lidar_range_scale_sigma", lidar_range_scale_sigma},
      {"range_noise_growth_per_100m", range_noise_growth_per_100m},
      {"rosette_pattern_bias_m", rosette_pattern_bias_m},
      {"mixed_pixel_min_gap_m", mixed_pixel_min_gap_m},
      {"roughness_sigma_m", roughness_sigma_m},
      {"warp_sigma_m", warp_sigma_m},
      {"clutter_amplitude_m", clutter_amplitude_m},
      {"stop_residual_rotation_deg", stop_residual_rotation_deg},
      {"stop_residual_translation_m", stop_residual_translation_m},
      {"timestamp_jitter_s", timestamp_jitter_s},
      {"clock_offset_sigma_s", clock_offset_sigma_s},
  };
  SettingsCheck check(why);
  for (const auto& [field, value] : magnitudes) check.require(nonNegativeFinite(value), field, ">= 0", value);
  return check.require(fraction(mixed_pixel_probability), "mixed_pixel_probability", "in [0, 1]", mixed_pixel_probability)
      .require(fraction(clutter_fraction), "clutter_fraction", "in [0, 1]", clutter_fraction)
      .require(positiveFinite(warp_wavelength_m), "warp_wavelength_m", "> 0", warp_wavelength_m)
      .require(positiveFinite(clutter_wavelength_m), "clutter_wavelength_m", "> 0", clutter_wavelength_m)
      .ok();
}

bool SimulationSettings::isValid(std::string* why) const {
  // The rig's own message names the lidar and what is wrong with it.
  if (std::string rig_problem; !rig.isValid(&rig_problem)) {
    if (why) *why = rig_problem;
    return false;
  }
  SettingsCheck check(why);
  check.nested(scene, "scene").nested(sweep, "sweep").nested(noise, "noise").nested(errors, "errors");
  if (sweep.mode == SweepMode::kStopAndGo) {
    for (const RigLidar& l : rig.lidars)
      check.rule(l.clock_offset_s + l.model.scan_period_s <= sweep.stop_interval_s, "sweep.stop_interval_s",
                 "must exceed every lidar's clock offset + scan period (lidar '" + l.name + "')");
  }
  return check.ok();
}

}  // namespace rigcal::sim
