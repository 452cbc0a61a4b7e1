// The human report of a calibration: OUT/report.txt and OUT/report.html
// (self-contained: every image is an embedded base64 PNG data URI, no scripts, no external files).
//
// Both open with a summary table (per lidar: extrinsic, 1-sigma, change from the initial guess,
// residual RMS before -> after, features, observability), then per lidar the extrinsic and its
// inverse with the conventions in words and +- sigma, the lidar pairs, residual statistics before
// and after in mm, the plane-thickness histogram, the co-visibility matrix, the cost per iteration,
// the time per stage, observability in words, warnings and the resolved config. The HTML adds
// images rendered with OpenCV: top-down and side views of the merged map coloured by lidar, before
// and after, and a cross-section zoom on the thickest shared planes.
#pragma once

#include <string>
#include <vector>

#include "rigcal/core/calibration_result.h"
#include "rigcal/io/merged_cloud.h"

namespace rigcal::io {

struct ReportSettings {
  int map_image_width_px = 600;       ///< width of each map view [px]
  int map_image_max_height_px = 600;  ///< height limit of each map view [px]
  double plane_voxel_m = 1.0;         ///< voxel size of the shared-plane search for the zoom [m]
  int zoom_planes = 3;                ///< how many of the thickest shared planes to show
  int min_points_per_lidar = 30;      ///< a voxel is shared when >= 2 lidars have this many points
  double max_plane_ratio = 0.05;      ///< planar when sqrt(lambda3 / lambda2) of the after points is below
  int histogram_bins = 30;            ///< plane-thickness histogram bins
  /// True when the image sizes, zoom_planes' 0 or more, the thresholds and bins are in range; else
  /// false with the field and the value in *why.
  bool isValid(std::string* why = nullptr) const;
};

/// A voxel of the merged map where at least two lidars see one plane, with its RMS thickness
/// (root of the smallest eigenvalue of the points' covariance) before and after.
struct SharedPlane {
  Eigen::Vector3d centre_W = Eigen::Vector3d::Zero();  ///< after: centroid of the voxel's points [m]
  Eigen::Vector3d normal_W = Eigen::Vector3d::UnitZ();  ///< after: best-fit plane normal
  Eigen::Vector3d axis_W = Eigen::Vector3d::UnitX();    ///< after: direction of largest spread
  Eigen::Vector3d centre_before_W = Eigen::Vector3d::Zero();  ///< the same for the before points
  Eigen::Vector3d normal_before_W = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d axis_before_W = Eigen::Vector3d::UnitX();
  double half_extent_m = 0.5;        ///< half the voxel size [m]
  double thickness_before_m = 0.0;   ///< RMS distance to the best-fit plane [m]
  double thickness_after_m = 0.0;    ///< [m]
  std::vector<std::string> lidars;   ///< the lidars with enough points in it
};

/// The thickest shared planes of the after map (the worst remaining misalignment, or clutter), at
/// most settings.zoom_planes, at least two voxels apart. Before and after with the same point count
/// are taken as the same points in the same order, so the before thickness is of the same points.
std::vector<SharedPlane> thickestSharedPlanes(const MergedClouds& before, const MergedClouds& after,
                                              const ReportSettings& settings = {});

/// report.txt text (no images; the shared planes are listed as a table).
std::string reportText(const CalibrationResult& result, const std::vector<SharedPlane>& planes = {});

/// report.html text with the images embedded.
std::string reportHtml(const CalibrationResult& result, const MergedClouds& before, const MergedClouds& after,
                       const ReportSettings& settings = {});

/// Writes OUT/report.txt and OUT/report.html into an existing directory; returns the paths written.
/// Empty clouds are allowed (the map images are then left out with a note). Throws rigcal::Error
/// (kData) when a file cannot be written or a cloud is inconsistent.
std::vector<std::string> writeReport(const CalibrationResult& result, const MergedClouds& before,
                                     const MergedClouds& after, const std::string& out_dir,
                                     const ReportSettings& settings = {});

}  // namespace rigcal::io
