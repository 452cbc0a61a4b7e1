// The results files of a calibration run (DESIGN.md "Files", docs/output-format.md):
// OUT/results.yaml, OUT/results.json (the same tree) and OUT/poses.txt (TUM), and the reader of
// results.yaml back into a CalibrationResult (for `rigcal regress` and `rigcal report`).
//
// The keys of DESIGN.md are a contract scripts depend on: top level rigcal_version, status,
// base_lidar, frame_convention, covariance_convention, lidars.<name>.{T_base_lidar, translation_m,
// quaternion_xyzw, rpy_deg, covariance, stddev_rotation_deg, stddev_translation_m, observability
// {weakest_direction, weakest_stddev, ok}, residual_rms_m, features}, quality {map_thickness_m
// {before, after}, cost {initial, final}, iterations, runtime_s, warnings}. rigcal adds `pairs`
// (relative extrinsic of every lidar pair), a few per-lidar keys after the contract ones, and
// `details` (cost history, co-visibility, per-feature thickness, config echo) so that the report can
// be rebuilt from the file. yaml-cpp and nlohmann_json stay inside results_io.cpp.
#pragma once

#include <string>
#include <vector>

#include "rigcal/core/calibration_result.h"

namespace rigcal::io {

/// The convention strings written verbatim into results.yaml / results.json (DESIGN.md).
inline constexpr const char* kFrameConvention =
    "T_base_lidar maps points from the lidar frame into the base lidar frame";
inline constexpr const char* kCovarianceConvention =
    "6x6 of d = [rx ry rz tx ty tz] (rad, m) with T_true = T_est [+] d, [+] = (Exp(d_r) R, "
    "Exp(d_r) t + d_t), in the base frame";

/// 1-sigma of a [rx ry rz tx ty tz] covariance: rotation in degrees, translation in metres
/// (square roots of the diagonal; NaN for a negative variance, which is a bug upstream).
Vec3 stddevRotationDeg(const Mat6& covariance);
Vec3 stddevTranslationM(const Mat6& covariance);

/// results.yaml text. Numbers are written as the shortest decimal that reads back exactly.
std::string resultsYamlText(const CalibrationResult& result);
/// results.json text (same keys and order; non-finite numbers become null).
std::string resultsJsonText(const CalibrationResult& result);

/// Write one file; throw rigcal::Error (kData) "<path>: cannot write ..." on failure.
void writeResultsYaml(const std::string& path, const CalibrationResult& result);
void writeResultsJson(const std::string& path, const CalibrationResult& result);
/// poses.txt: T_W_B per keyframe in TUM format (io/tum_poses.h). Throws rigcal::Error (kData) when
/// keyframe_stamps_ns and T_W_B differ in size, or the file cannot be written.
void writePosesTum(const std::string& path, const CalibrationResult& result);

/// Writes OUT/results.yaml, OUT/results.json and (when the result has poses) OUT/poses.txt into an
/// existing directory; returns the paths written, in that order.
std::vector<std::string> writeResultFiles(const CalibrationResult& result, const std::string& out_dir);

/// Reads results.yaml back. Every DESIGN.md key is required; rigcal's extra keys are optional
/// (defaults of CalibrationResult) and unknown keys are ignored (files of newer versions still read).
/// The T_W_B poses come from poses.txt beside the file when it exists. Throws rigcal::Error (kData)
/// "<path>:<line>: <key.path>: <expected ..., found ...>" for a missing key, a wrong type or size,
/// a T_base_lidar that is not rigid, or translation_m / quaternion_xyzw disagreeing with it.
CalibrationResult readResults(const std::string& path);

}  // namespace rigcal::io
