// The default point noise of a lidar: the one place the number is written. Every struct that has
// a range or angular noise default (LidarNoiseSettings, PointNoiseModel, NoiseLevelSettings, the
// simulator's LidarNoise) and every per-lidar sigma left unset (RigProblemSettings::noise_sigma_m,
// calibrate and check before the noise is known) uses these.
#pragma once

namespace rigcal {

inline constexpr double kDefaultRangeSigmaM = 0.02;    ///< 1-sigma range noise along the ray [m]
inline constexpr double kDefaultAngleSigmaDeg = 0.05;  ///< 1-sigma angular noise across the ray [deg]

}  // namespace rigcal
