#include "path_index.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace debias::sim {

PathIndex::PathIndex(const geometry::Trajectory& T_w_s, double spacing, double cell) : cell_(cell) {
  for (const auto& T : T_w_s) {
    const Eigen::Vector3d p = T.block<3, 1>(0, 3);
    if (samples_.empty()) {
      samples_.push_back(p);
      continue;
    }
    const Eigen::Vector3d a = samples_.back();
    const double len = (p - a).head<2>().norm();
    if (len < 0.05) continue;  // standing still: nothing new to lay out
    const int steps = std::max(1, static_cast<int>(std::ceil(len / spacing)));
    for (int s = 1; s <= steps; ++s) samples_.push_back(a + (p - a) * (static_cast<double>(s) / steps));
  }
  if (samples_.size() == 1) {
    // A trajectory that never moves still needs a direction to lay a road along: use the heading.
    const Eigen::Vector3d fwd = T_w_s.front().block<3, 1>(0, 0);
    samples_.push_back(samples_.front() + Eigen::Vector3d(fwd.x(), fwd.y(), 0).normalized() * spacing);
  }
  for (std::uint32_t i = 0; i < samples_.size(); ++i)
    grid_[key(cell_of(samples_[i].x()), cell_of(samples_[i].y()))].push_back(i);
}

std::int64_t PathIndex::cell_of(double v) const { return static_cast<std::int64_t>(std::floor(v / cell_)); }
std::uint64_t PathIndex::key(std::int64_t ix, std::int64_t iy) {
  return (static_cast<std::uint64_t>(ix) << 32) ^ (static_cast<std::uint64_t>(iy) & 0xFFFFFFFFULL);
}

PathIndex::Nearest PathIndex::nearest(const Eigen::Vector2d& q, double max_dist) const {
  Nearest best;
  double best_d2 = max_dist * max_dist;
  std::size_t best_seg = 0;
  double best_u = 0.0;
  const std::int64_t cx = cell_of(q.x()), cy = cell_of(q.y());
  const auto max_ring = static_cast<std::int64_t>(std::ceil(max_dist / cell_)) + 1;
  auto test_segment = [&](std::size_t i) {
    if (i + 1 >= samples_.size()) return;
    const Eigen::Vector2d a = samples_[i].head<2>(), b = samples_[i + 1].head<2>();
    const Eigen::Vector2d ab = b - a;
    const double l2 = ab.squaredNorm();
    const double u = l2 > 0 ? std::clamp((q - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
    const double d2 = (a + u * ab - q).squaredNorm();
    // Ties (equidistant segments) go to the lower index so the answer is order-independent.
    if (d2 < best_d2 || (best.found && d2 == best_d2 && i < best_seg)) {
      best_d2 = d2;
      best_seg = i;
      best_u = u;
      best.found = true;
    }
  };
  for (std::int64_t ring = 0; ring <= max_ring; ++ring) {
    for (std::int64_t ix = cx - ring; ix <= cx + ring; ++ix) {
      for (std::int64_t iy = cy - ring; iy <= cy + ring; ++iy) {
        if (std::max(std::abs(ix - cx), std::abs(iy - cy)) != ring) continue;
        const auto it = grid_.find(key(ix, iy));
        if (it == grid_.end()) continue;
        for (const auto i : it->second) {
          test_segment(i);
          if (i > 0) test_segment(i - 1);
        }
      }
    }
    // Everything outside this ring is at least ring * cell away.
    if (best.found && std::sqrt(best_d2) <= static_cast<double>(ring) * cell_) break;
  }
  if (!best.found) return best;
  const Eigen::Vector3d a = samples_[best_seg], b = samples_[best_seg + 1];
  best.dist = std::sqrt(best_d2);
  best.foot = (a + best_u * (b - a)).head<2>();
  best.z = a.z() + best_u * (b.z() - a.z());
  best.tangent = (b - a).head<2>().normalized();
  const Eigen::Vector2d left(-best.tangent.y(), best.tangent.x());
  best.normal = best.dist > 1e-9 ? Eigen::Vector2d((q - best.foot) / best.dist) : left;
  return best;
}

}  // namespace debias::sim
