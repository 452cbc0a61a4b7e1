#include "rigcal/core/voxel/voxel_grid.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace rigcal {

namespace {
constexpr double kMaxCell = 1e9;  // |p_W / L| beyond this (or non-finite) is not inserted

// The root voxel of a point given in root-voxel units (p_W / L).
VoxelKey keyOfCell(const Vec3& cell) {
  const Vec3 c = cell.array().floor();
  return VoxelKey{static_cast<std::int32_t>(c.x()), static_cast<std::int32_t>(c.y()),
                  static_cast<std::int32_t>(c.z())};
}
}  // namespace

void VoxelGrid::build(const std::vector<const Scan*>& scans, const std::vector<SE3>& G_W_L,
                      double root_size_m) {
  root_size_m_ = root_size_m;
  scans_ = scans;
  scan_sizes_.resize(scans.size());
  G_inserted_ = G_W_L;
  r_max_.assign(scans.size(), 0.0);
  index_.clear();
  roots_.clear();
  for (std::uint32_t s = 0; s < scans.size(); ++s) {
    scan_sizes_[s] = scans[s]->size();
    insertScan(s, nullptr);
  }
}

bool VoxelGrid::compatible(const std::vector<const Scan*>& scans, double root_size_m) const {
  if (root_size_m != root_size_m_ || scans != scans_) return false;
  for (std::size_t s = 0; s < scans.size(); ++s)
    if (scans[s]->size() != scan_sizes_[s]) return false;
  return true;
}

void VoxelGrid::insertScan(std::uint32_t s, std::vector<char>* touched) {
  const Scan& scan = *scans_[s];
  const Mat3 R = G_inserted_[s].linear();
  const Vec3 t = G_inserted_[s].translation();
  double r2_max = 0.0;
  // Consecutive points of a scan mostly share a voxel: remember the last one to skip the hash.
  bool have_last = false;
  VoxelKey last_key;
  std::uint32_t last_index = 0;
  for (Eigen::Index i = 0; i < scan.points.cols(); ++i) {
    const Vec3 p_L = scan.points.col(i).cast<double>();
    const Vec3 cell = (R * p_L + t) / root_size_m_;  // p_W in root-voxel units
    if (!cell.allFinite() || cell.cwiseAbs().maxCoeff() > kMaxCell) continue;
    r2_max = std::max(r2_max, p_L.squaredNorm());
    const VoxelKey key = keyOfCell(cell);
    if (!have_last || !(key == last_key)) {
      auto [it, inserted] = index_.try_emplace(key, static_cast<std::uint32_t>(roots_.size()));
      if (inserted) roots_.push_back(Root{key, {}});
      last_key = key;
      last_index = it->second;
      have_last = true;
    }
    roots_[last_index].refs.push_back(PointRef{s, static_cast<std::uint32_t>(i)});
    if (touched) {
      if (touched->size() < roots_.size()) touched->resize(roots_.size(), 0);
      (*touched)[last_index] = 1;
    }
  }
  r_max_[s] = std::sqrt(r2_max);
}

int VoxelGrid::update(const std::vector<SE3>& G_W_L, double tolerance_m) {
  std::vector<char> stale(scans_.size(), 0);
  int num_stale = 0;
  for (std::size_t s = 0; s < scans_.size(); ++s) {
    const double angle = rotationDistance(G_inserted_[s], G_W_L[s]);
    // |R_new p - R_old p| <= |R_new - R_old|_2 |p| = 2 sin(angle / 2) |p|
    const double bound = 2.0 * std::sin(0.5 * angle) * r_max_[s] + translationDistance(G_inserted_[s], G_W_L[s]);
    if (bound > tolerance_m) {
      stale[s] = 1;
      ++num_stale;
    }
  }
  if (num_stale == 0) return 0;
  std::vector<std::size_t> kept(roots_.size());
  for (std::size_t v = 0; v < roots_.size(); ++v) {
    auto& refs = roots_[v].refs;
    refs.erase(std::remove_if(refs.begin(), refs.end(), [&](const PointRef& r) { return stale[r.scan] != 0; }),
               refs.end());
    kept[v] = refs.size();
  }
  std::vector<char> touched(roots_.size(), 0);
  for (std::uint32_t s = 0; s < scans_.size(); ++s) {
    if (!stale[s]) continue;
    G_inserted_[s] = G_W_L[s];
    insertScan(s, &touched);
  }
  // The kept refs are sorted, and so are those appended (scans in order, points in order): a
  // merge restores the (scan, point) order. A root made by this update has no kept refs.
  kept.resize(roots_.size(), 0);
  for (std::size_t v = 0; v < touched.size(); ++v)
    if (touched[v]) {
      auto& refs = roots_[v].refs;
      std::inplace_merge(refs.begin(), refs.begin() + static_cast<std::ptrdiff_t>(kept[v]), refs.end());
    }
  compact();
  return num_stale;
}

void VoxelGrid::compact() {
  roots_.erase(std::remove_if(roots_.begin(), roots_.end(), [](const Root& r) { return r.refs.empty(); }),
               roots_.end());
  index_.clear();
  for (std::uint32_t v = 0; v < roots_.size(); ++v) index_.emplace(roots_[v].key, v);
}

std::vector<std::uint32_t> VoxelGrid::sortedOrder() const {
  std::vector<std::uint32_t> order(roots_.size());
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return roots_[a].key < roots_[b].key; });
  return order;
}

}  // namespace rigcal
