// isValid of the solver, rig-problem, schedule, covariance-limit, point-noise, noise-level and
// check-threshold settings, and of CalibrateSettings, which checks every nested struct.
#include <cmath>

#include "rigcal/core/calibrate_settings.h"
#include "rigcal/core/capture.h"
#include "rigcal/core/covariance.h"
#include "rigcal/core/covariance_terms.h"
#include "rigcal/core/noise_estimate.h"
#include "rigcal/core/rig.h"
#include "rigcal/core/settings/check_settings.h"
#include "rigcal/core/stages.h"
#include "rigcal/core/settings/settings_check.h"

namespace rigcal {

using detail::SettingsCheck;

namespace {

bool positiveFinite(double v) { return v > 0.0 && std::isfinite(v); }

/// The first entry of `values` that fails `ok`, or -1.
template <typename T, typename F>
int firstBad(const std::vector<T>& values, F ok) {
  for (std::size_t i = 0; i < values.size(); ++i)
    if (!ok(values[i])) return static_cast<int>(i);
  return -1;
}

}  // namespace

bool RobustSettings::isValid(std::string* why) const {
  return SettingsCheck(why).require(positiveFinite(scale), "scale", "> 0", scale).ok();
}

bool RigProblemSettings::isValid(std::string* why) const {
  const int bad_sigma = firstBad(noise_sigma_m, positiveFinite);
  return SettingsCheck(why)
      .require(gauge_keyframe >= 0, "gauge_keyframe", ">= 0", gauge_keyframe)
      .nested(robust, "robust")
      .require(bad_sigma < 0, "noise_sigma_m", "> 0 for every lidar",
               bad_sigma < 0 ? 0.0 : noise_sigma_m[static_cast<std::size_t>(bad_sigma)])
      .require(num_threads >= 1, "num_threads", ">= 1", num_threads)
      .ok();
}

bool LidarNoiseSettings::isValid(std::string* why) const {
  return SettingsCheck(why)
      .require(range_sigma_m > 0.0 && range_sigma_m <= 10.0, "range_sigma_m", "in (0, 10]", range_sigma_m)
      .require(angle_sigma_deg >= 0.0 && angle_sigma_deg <= 10.0, "angle_sigma_deg", "in [0, 10]", angle_sigma_deg)
      .ok();
}

bool CheckThresholds::isValid(std::string* why) const {
  return SettingsCheck(why)
      .require(min_rotation_deg >= 0.0 && std::isfinite(min_rotation_deg), "min_rotation_deg", ">= 0", min_rotation_deg)
      .require(min_covisible_features >= 0, "min_covisible_features", ">= 0", min_covisible_features)
      .require(min_planes >= 0, "min_planes", ">= 0", min_planes)
      .ok();
}

bool StageSettings::isValid(std::string* why) const {
  const int bad_sigma = firstBad(noise_sigma_m, positiveFinite);
  return SettingsCheck(why)
      .nested(lm, "lm")
      .nested(robust, "robust")
      .require(bad_sigma < 0, "noise_sigma_m", "> 0 for every lidar",
               bad_sigma < 0 ? 0.0 : noise_sigma_m[static_cast<std::size_t>(bad_sigma)])
      .require(num_threads >= 1, "num_threads", ">= 1", num_threads)
      .require(gauge_keyframe >= 0, "gauge_keyframe", ">= 0", gauge_keyframe)
      .require(positiveFinite(pose_stage_max_stddev_rad), "pose_stage_max_stddev_rad", "> 0", pose_stage_max_stddev_rad)
      .require(positiveFinite(pose_stage_max_stddev_m), "pose_stage_max_stddev_m", "> 0", pose_stage_max_stddev_m)
      .ok();
}

bool ScheduleSettings::isValid(std::string* why) const {
  return SettingsCheck(why)
      .require(rounds >= 1, "rounds", ">= 1", rounds)
      .require(!stages.empty(), "stages", "at least one stage", "none")
      .nested(stage, "stage")
      .ok();
}

bool CovarianceSettings::isValid(std::string* why) const {
  return SettingsCheck(why)
      .require(positiveFinite(max_stddev_rotation_deg), "max_stddev_rotation_deg", "> 0", max_stddev_rotation_deg)
      .require(positiveFinite(max_stddev_translation_m), "max_stddev_translation_m", "> 0", max_stddev_translation_m)
      .require(relative_eigen_floor >= 0.0 && relative_eigen_floor < 1.0, "relative_eigen_floor", "in [0, 1)",
               relative_eigen_floor)
      .ok();
}

bool UncertaintySettings::isValid(std::string* why) const {
  const int bad_shift = firstBad(grid_shifts, [](double v) { return v > 0.0 && v < 1.0; });
  const int bad_factor = firstBad(root_size_factors, positiveFinite);
  return SettingsCheck(why)
      .require(jackknife_blocks == 0 || jackknife_blocks >= 2, "jackknife_blocks", "0 (off) or >= 2", jackknife_blocks)
      .require(bad_shift < 0, "grid_shifts", "fractions in (0, 1)",
               bad_shift < 0 ? 0.0 : grid_shifts[static_cast<std::size_t>(bad_shift)])
      .require(bad_factor < 0, "root_size_factors", "> 0",
               bad_factor < 0 ? 0.0 : root_size_factors[static_cast<std::size_t>(bad_factor)])
      .require(consider_range_offset_m >= 0.0 && std::isfinite(consider_range_offset_m), "consider_range_offset_m",
               ">= 0", consider_range_offset_m)
      .require(consider_range_scale >= 0.0 && std::isfinite(consider_range_scale), "consider_range_scale", ">= 0",
               consider_range_scale)
      .require(consider_elevation_deg >= 0.0 && std::isfinite(consider_elevation_deg), "consider_elevation_deg",
               ">= 0", consider_elevation_deg)
      .require(consider_azimuth_deg >= 0.0 && std::isfinite(consider_azimuth_deg), "consider_azimuth_deg", ">= 0",
               consider_azimuth_deg)
      .require(resolve_iterations >= 1, "resolve_iterations", ">= 1", resolve_iterations)
      .ok();
}

bool NoiseLevelSettings::isValid(std::string* why) const {
  const int bad_given = firstBad(given_sigma_m, [](double v) { return std::isfinite(v); });
  return SettingsCheck(why)
      .require(bad_given < 0, "given_sigma_m", "finite for every lidar (<= 0: estimate)",
               bad_given < 0 ? 0.0 : given_sigma_m[static_cast<std::size_t>(bad_given)])
      .require(min_redundancy >= 0.0 && std::isfinite(min_redundancy), "min_redundancy", ">= 0", min_redundancy)
      .require(positiveFinite(fallback_sigma_m), "fallback_sigma_m", "> 0", fallback_sigma_m)
      .ok();
}

bool CalibrateSettings::isValid(std::string* why) const {
  return SettingsCheck(why)
      .nested(keyframes, "keyframes")
      .nested(trajectory, "trajectory")
      .nested(schedule, "schedule")
      .nested(association, "association")
      .nested(covariance, "covariance")
      .nested(uncertainty, "uncertainty")
      .nested(initial_guess, "initial_guess")
      .require(num_threads >= 1, "num_threads", ">= 1", num_threads)
      .ok();
}

}  // namespace rigcal
