#include "rigcal/core/covariance_terms.h"

#include <cmath>

#include "rigcal/core/covariance.h"

namespace rigcal {

Eigen::VectorXd extrinsicDifference(const std::vector<SE3>& a, const std::vector<SE3>& b,
                                    const std::vector<int>& index, Eigen::Index n) {
  Eigen::VectorXd d = Eigen::VectorXd::Zero(n);
  for (std::size_t k = 0; k < index.size() && k < a.size() && k < b.size(); ++k) {
    if (index[k] < 0) continue;
    d.segment<6>(index[k]) = boxminus(b[k], a[k]);
  }
  return d;
}

Eigen::MatrixXd jackknifeCovariance(const std::vector<Eigen::VectorXd>& deltas) {
  if (deltas.empty()) return {};
  const double G = static_cast<double>(deltas.size());
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(deltas[0].size());
  for (const auto& d : deltas) mean += d / G;
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(mean.size(), mean.size());
  for (const auto& d : deltas) C += (d - mean) * (d - mean).transpose();
  return (G - 1.0) / G * C;
}

Eigen::MatrixXd spreadCovariance(const std::vector<Eigen::VectorXd>& deltas) {
  if (deltas.empty()) return {};
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(deltas[0].size(), deltas[0].size());
  for (const auto& d : deltas) C += d * d.transpose();
  return C / static_cast<double>(deltas.size());
}

Eigen::MatrixXd considerCovariance(const std::vector<Eigen::VectorXd>& responses) {
  if (responses.empty()) return {};
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(responses[0].size(), responses[0].size());
  for (const auto& s : responses) C += s * s.transpose();
  return C;
}

PointCluster intrinsicErrorCluster(const PointCluster& c, const IntrinsicError& e) {
  PointCluster out;
  out.N = c.N;
  const double f = 1.0 + e.range_scale;
  out.P = f * f * c.P;
  out.v = f * c.v;
  if (c.N <= 0.0 || out.v.norm() <= 0.0) return out;
  const Vec3 u = out.v.normalized();
  if (e.range_offset_m != 0.0) {
    // p -> p + b u: sum (p + b u)(p + b u)^T.
    const double b = e.range_offset_m;
    out.P += b * (u * out.v.transpose() + out.v * u.transpose()) + c.N * b * b * u * u.transpose();
    out.v += c.N * b * u;
  }
  Mat3 R = Mat3::Identity();
  const Vec3 axis = Vec3::UnitZ().cross(u);
  if (e.elevation_rad != 0.0 && axis.norm() > 1e-6) R = expSO3(e.elevation_rad * axis.normalized());
  if (e.azimuth_rad != 0.0) R = expSO3(e.azimuth_rad * Vec3::UnitZ()) * R;
  out.P = R * out.P * R.transpose();
  out.v = R * out.v;
  return out;
}

Features withIntrinsicError(const Features& features, int lidar, const IntrinsicError& error) {
  Features out = features;
  for (Feature& f : out)
    for (ClusterObservation& o : f.observations)
      if (o.lidar == lidar) o.cluster = intrinsicErrorCluster(o.cluster, error);
  return out;
}

Features withoutKeyframes(const Features& features, const std::vector<char>& drop) {
  Features out;
  out.reserve(features.size());
  for (const Feature& f : features) {
    Feature g;
    g.kind = f.kind;
    g.label = f.label;
    for (const ClusterObservation& o : f.observations) {
      const bool dropped = o.keyframe >= 0 && o.keyframe < static_cast<int>(drop.size()) && drop[o.keyframe];
      if (!dropped) g.observations.push_back(o);
    }
    if (g.observations.size() >= 2) out.push_back(std::move(g));
  }
  return out;
}

Eigen::MatrixXd coveringOf(const Eigen::MatrixXd& base, const std::vector<Eigen::MatrixXd>& terms) {
  Eigen::MatrixXd C = base;
  for (const Eigen::MatrixXd& t : terms)
    if (t.size() > 0 && t.rows() == C.rows()) C = coveringCovariance(C, t);
  return C;
}

}  // namespace rigcal
