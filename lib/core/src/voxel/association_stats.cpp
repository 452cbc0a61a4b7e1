#include "rigcal/core/voxel/association_stats.h"

#include <algorithm>

namespace rigcal {

const char* toString(VoxelRejection r) {
  switch (r) {
    case VoxelRejection::kTooFewPoints: return "too_few_points";
    case VoxelRejection::kTooFewScans: return "too_few_scans";
    case VoxelRejection::kNotPlanar: return "not_planar";
    case VoxelRejection::kLineLike: return "line_like";
    case VoxelRejection::kOutliers: return "outliers";
  }
  return "unknown";
}

double associationPurity(const std::vector<FeatureLabels>& labels) {
  std::size_t total = 0, majority = 0;
  for (const FeatureLabels& f : labels) {
    std::uint32_t best = 0;
    for (const LabelCount& c : f) {
      total += c.count;
      if (c.label >= 0) best = std::max(best, c.count);
    }
    majority += best;
  }
  return total == 0 ? 1.0 : static_cast<double>(majority) / static_cast<double>(total);
}

std::map<std::int32_t, std::size_t> clusteredPointsPerLabel(const std::vector<FeatureLabels>& labels) {
  std::map<std::int32_t, std::size_t> out;
  for (const FeatureLabels& f : labels)
    for (const LabelCount& c : f) out[c.label] += c.count;
  return out;
}

}  // namespace rigcal
