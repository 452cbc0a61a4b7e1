#include "rigcal/pipeline/deskew.h"

#include <cmath>

namespace rigcal {

DeskewResult deskew(const Scan& scan, const PoseTrack& base, const SE3& T_B_L, std::int64_t t_ref_ns,
                    std::int64_t max_extrapolation_ns) {
  DeskewResult r;
  if (!scan.hasTime() || scan.time_s.size() != scan.size()) {
    r.scan = scan;
    return r;
  }
  const std::optional<SE3> T_W_B_ref = base.at(t_ref_ns, max_extrapolation_ns);
  if (!T_W_B_ref) {
    r.scan = scan;
    r.scan.stamp_ns = t_ref_ns;
    r.scan.points.resize(3, 0);
    r.scan.intensity.clear();
    r.scan.time_s.clear();
    r.scan.label.clear();
    r.dropped = scan.size();
    r.applied = true;
    return r;
  }
  const SE3 T_Lref_W = (*T_W_B_ref * T_B_L).inverse();
  const bool has_i = scan.intensity.size() == scan.size();
  const bool has_l = scan.label.size() == scan.size();
  r.applied = true;
  r.scan.stamp_ns = t_ref_ns;
  r.scan.points.resize(3, static_cast<Eigen::Index>(scan.size()));
  std::size_t k = 0;
  // Points of one scan share few distinct times (one per firing): reuse the last transform.
  float last_time = std::nanf("");
  SE3 T_Lref_L = SE3::Identity();
  bool last_ok = false;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    const float t_rel = scan.time_s[i];
    if (!(t_rel == last_time)) {
      last_time = t_rel;
      const std::int64_t tau = scan.stamp_ns + std::llround(static_cast<double>(t_rel) * 1e9);
      const std::optional<SE3> T_W_B = base.at(tau, max_extrapolation_ns);
      last_ok = T_W_B.has_value();
      if (last_ok) T_Lref_L = T_Lref_W * (*T_W_B * T_B_L);  // T_W_L(t_ref)^-1 T_W_L(tau)
    }
    if (!last_ok) {
      ++r.dropped;
      continue;
    }
    const Vec3 p = scan.points.col(static_cast<Eigen::Index>(i)).cast<double>();
    const Vec3 q = T_Lref_L * p;
    r.max_shift_m = std::max(r.max_shift_m, (q - p).norm());
    r.scan.points.col(static_cast<Eigen::Index>(k)) = q.cast<float>();
    if (has_i) r.scan.intensity.push_back(scan.intensity[i]);
    if (has_l) r.scan.label.push_back(scan.label[i]);
    ++k;
  }
  r.scan.points.conservativeResize(3, static_cast<Eigen::Index>(k));
  return r;
}

}  // namespace rigcal
