// `rigcal check`: can this capture be calibrated? Reads the capture, builds the initial state
// (config guess or the automatic initial guess), runs one voxel association at it and predicts
// each extrinsic's 1-sigma from the Laplace information there (core/covariance.h), with the
// rotation the base trajectory covers, the planes each lidar sees and those it shares with the
// base. Nothing is optimised; the verdict names every shortfall in words.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "rigcal/core/covariance.h"
#include "rigcal/core/se3.h"
#include "rigcal/core/voxel/voxel_settings.h"
#include "rigcal/core/calibrate_settings.h"
#include "rigcal/core/capture.h"
#include "rigcal/core/settings/check_settings.h"
#include "rigcal/pipeline/capture.h"
#include "rigcal/pipeline/initial_guess.h"

namespace rigcal {

/// The thresholds (min_rotation_deg, min_covisible_features, min_planes: core/settings/
/// check_settings.h, config section `check`) and the settings calibrate would run with.
struct CheckSettings : CheckThresholds {
  /// What calibrate would run with: keyframes, trajectory, the 1-sigma limits of a trustworthy
  /// extrinsic (covariance), the association (round 0 of its schedule), the initial guess (for
  /// `auto` and static captures), threads.
  CalibrateSettings calibrate;
  /// True when the thresholds are >= 0 and `calibrate` is valid; else false with the field and
  /// the value in *why.
  bool isValid(std::string* why = nullptr) const;
};

struct LidarCheck {
  std::string name;
  int files = 0;                        ///< files in its folder
  int scans = 0;                        ///< scans joined to keyframes
  std::int64_t points = 0;              ///< valid points read
  std::int64_t dropped = 0;             ///< dropped points
  Vec3 rotation_covered_deg = Vec3::Zero();  ///< base rotation over its keyframes, about W x, y, z [deg]
  int planes = 0;                       ///< plane features it observes
  int covisible = 0;                    ///< ... that the base lidar observes too
  std::string initial_source;           ///< "config" | the automatic method | "base"
  SE3 T_B_L_initial = SE3::Identity();
  Vec3 stddev_rotation_deg = Vec3::Zero();    ///< predicted 1-sigma at the initial guess [deg]
  Vec3 stddev_translation_m = Vec3::Zero();   ///< [m]
  Observability observability;
  std::vector<std::string> reasons;     ///< why this lidar is not sufficient (empty: it is)
};

struct CheckReport {
  bool sufficient = false;
  std::string mode;                     ///< "sweep" | "static"
  int keyframes = 0;
  std::string trajectory_source;
  int features = 0;                     ///< plane features of the association
  std::vector<LidarCheck> lidars;       ///< base first
  std::vector<std::string> reasons;     ///< every lidar's reasons, "lidar <name>: ..."
  std::vector<std::string> warnings;
};

/// Runs the check. Throws rigcal::Error for input-data errors (as calibrate does), and of kind
/// kUsage ("invalid settings: ...") when settings.isValid() fails, before any work.
CheckReport checkCapture(Capture capture, const CheckSettings& settings = {}, const LogFn& log = {});

/// Rotation covered about the W axes by a pose sequence: the world-frame increments
/// Log(R_i R_{i-1}^T) accumulated (unwrapped), max - min per axis [deg].
Vec3 rotationCoveredDeg(const std::vector<SE3>& T_W_B);

/// The report as the table `rigcal check` prints.
std::string formatCheckReport(const CheckReport& report);

}  // namespace rigcal
