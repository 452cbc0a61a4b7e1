// Settings of the map quality measure (pipeline/map_quality.h, docs/algorithms.md "Map quality").
#pragma once

namespace rigcal {

struct MapQualitySettings {
  double plane_voxel_m = 0.5;    ///< edge of the plane cubes [m]
  int min_points_per_lidar = 10; ///< points a lidar must put in a cube to count as seeing it [-]
  double plane_threshold = 0.04; ///< lambda_3 / lambda_2 below this is a plane [-] (BALM2's gamma)
  double cell_m = 0.1;           ///< edge of the occupancy cells [m]
};

}  // namespace rigcal
