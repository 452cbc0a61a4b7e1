#include "rigcal/core/voxel/voxel_settings.h"

#include <algorithm>
#include <cmath>

namespace rigcal {

std::vector<AssociationRound> defaultAssociationSchedule() {
  return {AssociationRound{2.0, 1.0 / 16.0}, AssociationRound{1.0, 1.0 / 25.0}};
}

VoxelSettings VoxelSettings::forRound(std::size_t r) const {
  VoxelSettings out = *this;
  if (schedule.empty()) return out;
  const AssociationRound& round = schedule[std::min(r, schedule.size() - 1)];
  out.root_voxel_size_m = round.root_voxel_size_m;
  out.plane_threshold = round.plane_threshold;
  return out;
}

namespace {
bool fail(std::string* why, const std::string& message) {
  if (why) *why = message;
  return false;
}
}  // namespace

bool VoxelSettings::isValid(std::string* why) const {
  if (!(root_voxel_size_m > 0.0) || !std::isfinite(root_voxel_size_m))
    return fail(why, "root_voxel_size_m must be a positive number of metres");
  if (max_depth < 0 || max_depth > 16) return fail(why, "max_depth must be in [0, 16]");
  if (!(plane_threshold > 0.0 && plane_threshold <= 1.0))
    return fail(why, "plane_threshold (lambda_3 / lambda_2) must be in (0, 1]");
  if (!(line_floor >= 0.0 && line_floor < 1.0))
    return fail(why, "line_floor (lambda_2 / lambda_1) must be in [0, 1)");
  if (!(outlier_sigma == 0.0 || outlier_sigma >= 1.0))
    return fail(why, "outlier_sigma must be 0 (off) or at least 1");
  if (outlier_iterations < 1) return fail(why, "outlier_iterations must be at least 1");
  if (min_points < 3) return fail(why, "min_points must be at least 3");
  if (min_scans < 1) return fail(why, "min_scans must be at least 1");
  if (num_threads < 1) return fail(why, "num_threads must be at least 1");
  if (!(grid_reuse_tolerance_m >= 0.0)) return fail(why, "grid_reuse_tolerance_m must be >= 0");
  for (const AssociationRound& r : schedule) {
    if (!(r.root_voxel_size_m > 0.0) || !(r.plane_threshold > 0.0 && r.plane_threshold <= 1.0))
      return fail(why, "every schedule round needs root_voxel_size_m > 0 and plane_threshold in (0, 1]");
  }
  return true;
}

}  // namespace rigcal
