// ICP settings (pipeline/icp.h runs them): plain struct, in-class defaults, a unit on every field.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace rigcal {

enum class IcpMethod {
  kPointToPointFs3r,  ///< minimise sum w |q - T p|^2; each iteration solved by FS3R
  kPointToPlane,      ///< minimise sum w (n_q^T (T p - q))^2; target normals by PCA
};

enum class IcpRobustKernel {
  kNone,     ///< every gated correspondence weight 1
  kHuber,    ///< w = min(1, huber_delta_m / |r|)
  kTrimmed,  ///< keep the trimmed_fraction with the smallest residuals, weight 1
};

struct IcpSettings {
  IcpMethod method = IcpMethod::kPointToPointFs3r;
  IcpRobustKernel kernel = IcpRobustKernel::kHuber;
  int max_iterations = 60;                       ///< [iterations]
  double max_correspondence_distance_m = 1.0;    ///< gate on |q - T p| [m]
  /// Per iteration the gate shrinks to max(min_correspondence_distance_m, gate_rmse_factor *
  /// rmse of the previous iteration) (0 disables the shrinking) [-].
  double gate_rmse_factor = 0.0;
  double min_correspondence_distance_m = 0.0;    ///< lower bound of the shrinking gate [m]
  double huber_delta_m = 0.05;                   ///< Huber threshold on |r| [m]
  double trimmed_fraction = 0.9;                 ///< kept share for kTrimmed [-]
  int normal_neighbors = 12;                     ///< k of the target normal PCA [points]
  double source_voxel_m = 0.0;                   ///< source voxel-grid downsampling, 0 = off [m]
  double convergence_rotation_rad = 1e-7;        ///< stop when an update rotates less [rad]
  double convergence_translation_m = 1e-7;       ///< ... and translates less [m]
  std::size_t min_correspondences = 10;          ///< fewer is status kTooFewCorrespondences
  /// True when every field is in range; else false with the field and the value in *why.
  bool isValid(std::string* why = nullptr) const;
};


}  // namespace rigcal
