// isValid of the ICP, initial-guess and keyframe settings (core/settings/*.h) and of the LM solver
// (core/solver.h), apart from the solver so that the config parser needs none of its code.
#include "rigcal/core/settings/icp_settings.h"
#include "rigcal/core/settings/initial_guess_settings.h"
#include "rigcal/core/settings/keyframe_settings.h"
#include "rigcal/core/settings/settings_check.h"
#include "rigcal/core/solver.h"

namespace rigcal {

using detail::SettingsCheck;

bool LmSettings::isValid(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (max_iterations < 1) return fail("max_iterations must be >= 1");
  if (!(initial_damping > 0.0)) return fail("initial_damping must be > 0");
  if (!(diagonal_floor > 0.0)) return fail("diagonal_floor must be > 0");
  if (!(max_damping > initial_damping)) return fail("max_damping must exceed initial_damping");
  if (step_tolerance_rad < 0.0 || step_tolerance_m < 0.0 || relative_cost_tolerance < 0.0)
    return fail("tolerances must be >= 0");
  return true;
}

bool IcpSettings::isValid(std::string* why) const {
  return SettingsCheck(why)
      .require(max_iterations >= 1, "max_iterations", ">= 1", max_iterations)
      .require(max_correspondence_distance_m > 0.0, "max_correspondence_distance_m", "> 0", max_correspondence_distance_m)
      .require(gate_rmse_factor >= 0.0, "gate_rmse_factor", ">= 0", gate_rmse_factor)
      .require(min_correspondence_distance_m >= 0.0 && min_correspondence_distance_m <= max_correspondence_distance_m,
               "min_correspondence_distance_m", "in [0, max_correspondence_distance_m]", min_correspondence_distance_m)
      .require(huber_delta_m > 0.0, "huber_delta_m", "> 0", huber_delta_m)
      .require(trimmed_fraction > 0.0 && trimmed_fraction <= 1.0, "trimmed_fraction", "in (0, 1]", trimmed_fraction)
      .require(normal_neighbors >= 3, "normal_neighbors", ">= 3", normal_neighbors)
      .require(source_voxel_m >= 0.0, "source_voxel_m", ">= 0", source_voxel_m)
      .require(convergence_rotation_rad >= 0.0, "convergence_rotation_rad", ">= 0", convergence_rotation_rad)
      .require(convergence_translation_m >= 0.0, "convergence_translation_m", ">= 0", convergence_translation_m)
      .require(min_correspondences >= 3, "min_correspondences", ">= 3", min_correspondences)
      .ok();
}

bool OdometrySettings::isValid(std::string* why) const {
  return SettingsCheck(why)
      .nested(icp, "icp")
      .require(map_voxel_m > 0.0, "map_voxel_m", "> 0", map_voxel_m)
      .require(step_angle_tolerance_deg > 0.0, "step_angle_tolerance_deg", "> 0", step_angle_tolerance_deg)
      .require(min_inlier_share >= 0.0 && min_inlier_share <= 1.0, "min_inlier_share", "in [0, 1]", min_inlier_share)
      .require(candidate_iterations >= 1, "candidate_iterations", ">= 1", candidate_iterations)
      .require(candidates_refined >= 1, "candidates_refined", ">= 1", candidates_refined)
      .require(max_stride >= 1, "max_stride", ">= 1", max_stride)
      .require(stride_angle_deg > 0.0, "stride_angle_deg", "> 0", stride_angle_deg)
      .require(stride_distance_m > 0.0, "stride_distance_m", "> 0", stride_distance_m)
      .ok();
}

bool HandEyeSettings::isValid(std::string* why) const {
  return SettingsCheck(why)
      .require(min_pair_rotation_deg >= 0.0, "min_pair_rotation_deg", ">= 0", min_pair_rotation_deg)
      .require(max_pair_rotation_deg > min_pair_rotation_deg && max_pair_rotation_deg <= 180.0, "max_pair_rotation_deg",
               "in (min_pair_rotation_deg, 180]", max_pair_rotation_deg)
      .require(max_pairs >= 2, "max_pairs", ">= 2", max_pairs)
      .require(eps_times_translation > 0.0, "eps_times_translation", "> 0", eps_times_translation)
      .require(huber_rotation_deg > 0.0, "huber_rotation_deg", "> 0", huber_rotation_deg)
      .require(huber_translation_m > 0.0, "huber_translation_m", "> 0", huber_translation_m)
      .require(max_iterations >= 1, "max_iterations", ">= 1", max_iterations)
      .require(min_axis_spread >= 0.0 && min_axis_spread < 1.0, "min_axis_spread", "in [0, 1)", min_axis_spread)
      .ok();
}

bool InitialGuessSettings::isValid(std::string* why) const {
  return SettingsCheck(why)
      .nested(odometry, "odometry")
      .nested(hand_eye, "hand_eye")
      .nested(overlap_icp, "overlap_icp")
      .require(overlap_keyframes >= 1, "overlap_keyframes", ">= 1", overlap_keyframes)
      .require(base_map_voxel_m > 0.0, "base_map_voxel_m", "> 0", base_map_voxel_m)
      .require(axis_search_step_deg > 0.0 && axis_search_step_deg <= 180.0, "axis_search_step_deg", "in (0, 180]",
               axis_search_step_deg)
      .require(axis_search_skip_ratio >= 0.0, "axis_search_skip_ratio", ">= 0", axis_search_skip_ratio)
      .require(max_rig_extent_m > 0.0, "max_rig_extent_m", "> 0", max_rig_extent_m)
      .require(max_hand_eye_rotation_rms_deg > 0.0, "max_hand_eye_rotation_rms_deg", "> 0", max_hand_eye_rotation_rms_deg)
      .require(normal_search_step_deg > 0.0, "normal_search_step_deg", "> 0", normal_search_step_deg)
      .require(normal_search_keyframes >= 1, "normal_search_keyframes", ">= 1", normal_search_keyframes)
      .require(normal_search_cell_deg > 0.0, "normal_search_cell_deg", "> 0", normal_search_cell_deg)
      .require(normal_search_candidates >= 1, "normal_search_candidates", ">= 1", normal_search_candidates)
      .require(normal_search_separation_deg >= 0.0, "normal_search_separation_deg", ">= 0", normal_search_separation_deg)
      .require(overlap_max_rotation_deg > 0.0, "overlap_max_rotation_deg", "> 0", overlap_max_rotation_deg)
      .require(overlap_max_translation_m > 0.0, "overlap_max_translation_m", "> 0", overlap_max_translation_m)
      .require(static_search_radius_deg > 0.0 && static_search_radius_deg <= 180.0, "static_search_radius_deg",
               "in (0, 180]", static_search_radius_deg)
      .require(static_search_step_deg > 0.0, "static_search_step_deg", "> 0", static_search_step_deg)
      .require(static_search_candidates >= 1, "static_search_candidates", ">= 1", static_search_candidates)
      .require(static_fine_share_margin >= 0.0, "static_fine_share_margin", ">= 0", static_fine_share_margin)
      .require(static_candidate_iterations >= 1, "static_candidate_iterations", ">= 1", static_candidate_iterations)
      .require(static_refine_candidates >= 1, "static_refine_candidates", ">= 1", static_refine_candidates)
      .require(static_score_distance_m > 0.0, "static_score_distance_m", "> 0", static_score_distance_m)
      .ok();
}

bool RigOdometrySettings::isValid(std::string* why) const {
  return SettingsCheck(why)
      .nested(odometry, "odometry")
      .require(min_base_inlier_share >= 0.0 && min_base_inlier_share <= 1.0, "min_base_inlier_share", "in [0, 1]",
               min_base_inlier_share)
      .require(min_rig_inlier_share >= 0.0 && min_rig_inlier_share <= 1.0, "min_rig_inlier_share", "in [0, 1]",
               min_rig_inlier_share)
      .require(turn_direction >= -1 && turn_direction <= 1, "turn_direction", "-1, 0 or 1", turn_direction)
      .require(max_pair_dt_s > 0.0, "max_pair_dt_s", "> 0", max_pair_dt_s)
      .require(max_scan_stride >= 1, "max_scan_stride", ">= 1", max_scan_stride)
      .ok();
}

bool KeyframeSettings::isValid(std::string* why) const {
  return SettingsCheck(why)
      .require(angle_deg > 0.0, "angle_deg", "> 0", angle_deg)
      .require(distance_m > 0.0, "distance_m", "> 0", distance_m)
      .require(still_angle_deg > 0.0, "still_angle_deg", "> 0", still_angle_deg)
      .require(still_distance_m > 0.0, "still_distance_m", "> 0", still_distance_m)
      .nested(stop_detection, "stop_detection")
      .ok();
}

bool StopDetectionSettings::isValid(std::string* why) const {
  return SettingsCheck(why)
      .require(still_angle_deg > 0.0, "still_angle_deg", "> 0", still_angle_deg)
      .require(still_distance_m > 0.0, "still_distance_m", "> 0", still_distance_m)
      .require(min_scans >= 1, "min_scans", ">= 1", min_scans)
      .require(max_scans >= 0, "max_scans", ">= 0", max_scans)
      .require(voxel_m > 0.0, "voxel_m", "> 0", voxel_m)
      .ok();
}

}  // namespace rigcal
