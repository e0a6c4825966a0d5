#include "debias/map/entropy.hpp"

#include <tbb/parallel_for.h>
#include <Eigen/Dense>
#include <nanoflann.hpp>

#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>

namespace debias::map {
namespace {

struct CloudAdaptor {
  const std::vector<Eigen::Vector3f>& pts;
  [[nodiscard]] std::size_t kdtree_get_point_count() const { return pts.size(); }
  [[nodiscard]] float kdtree_get_pt(std::size_t i, std::size_t d) const { return pts[i][static_cast<Eigen::Index>(d)]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

using KdTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, CloudAdaptor>, CloudAdaptor, 3,
                                                   std::uint32_t>;

// Accumulates the neighbourhood moments during the search instead of collecting the indices:
// a KITTI neighbourhood at r = 0.3 m holds thousands of points, and the list would only be
// summed once. Offsets from the query keep the one-pass covariance free of cancellation.
struct MomentCallback {
  using DistanceType = float;
  using IndexType = std::uint32_t;
  const std::vector<Eigen::Vector3f>& pts;
  Eigen::Vector3f q;
  float radius2;
  std::size_t n = 0;
  Eigen::Vector3d s1 = Eigen::Vector3d::Zero();
  Eigen::Matrix3d s2 = Eigen::Matrix3d::Zero();

  void init() {}
  [[nodiscard]] std::size_t size() const { return n; }
  [[nodiscard]] bool full() const { return true; }
  [[nodiscard]] float worstDist() const { return radius2; }
  bool addPoint(float dist, std::uint32_t index) {
    if (dist < radius2) {
      const Eigen::Vector3d d = (pts[index] - q).cast<double>();
      s1 += d;
      s2.noalias() += d * d.transpose();
      ++n;
    }
    return true;
  }
};

constexpr std::size_t kBlock = 512;

}  // namespace

double gaussian_entropy(const Eigen::Matrix3d& covariance) {
  const double det = covariance.determinant();
  if (!(det > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  constexpr double k = 2.0 * std::numbers::pi * std::numbers::e;
  return 0.5 * (3.0 * std::log(k) + std::log(det));
}

EntropyResult mean_map_entropy(const std::vector<Eigen::Vector3f>& cloud, const std::vector<Eigen::Vector3f>& queries,
                               const EntropyConfig& config) {
  EntropyResult r;
  r.mean_entropy = std::numeric_limits<double>::quiet_NaN();
  r.queries = queries.size();
  if (cloud.empty() || queries.empty()) return r;
  const CloudAdaptor adaptor{cloud};
  const KdTree tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  const std::size_t nb = (queries.size() + kBlock - 1) / kBlock;
  struct Sum {
    double h = 0.0, neighbours = 0.0;
    std::size_t used = 0;
  };
  std::vector<Sum> sums(nb);
  const auto r2 = static_cast<float>(config.radius * config.radius);
  const std::size_t min_n = std::max<std::size_t>(config.min_neighbours, 4);
  tbb::parallel_for(std::size_t{0}, nb, [&](std::size_t b) {
    Sum s;
    const std::size_t end = std::min(queries.size(), (b + 1) * kBlock);
    for (std::size_t qi = b * kBlock; qi < end; ++qi) {
      MomentCallback cb{cloud, queries[qi], r2};
      tree.radiusSearchCustomCallback(queries[qi].data(), cb, nanoflann::SearchParams(32, 0.0F, false));
      if (cb.n < min_n) continue;
      const auto n = static_cast<double>(cb.n);
      const Eigen::Vector3d mean = cb.s1 / n;
      // Unbiased sample covariance of the neighbours (Razlaw et al., eq. 1).
      const Eigen::Matrix3d cov = (cb.s2 - n * mean * mean.transpose()) / (n - 1.0);
      const double h = gaussian_entropy(cov);
      if (!std::isfinite(h)) continue;
      s.h += h;
      s.neighbours += n;
      ++s.used;
    }
    sums[b] = s;
  });
  Sum total;  // block sums in block order: the same on any thread count
  for (const Sum& s : sums) {
    total.h += s.h;
    total.neighbours += s.neighbours;
    total.used += s.used;
  }
  r.used = total.used;
  if (total.used > 0) {
    r.mean_entropy = total.h / static_cast<double>(total.used);
    r.mean_neighbours = total.neighbours / static_cast<double>(total.used);
  }
  return r;
}

EntropyResult mean_map_entropy(const std::vector<Eigen::Vector3f>& cloud, const EntropyConfig& config) {
  const std::size_t cap = std::max<std::size_t>(1, config.max_queries);
  const std::size_t stride = std::max<std::size_t>(1, (cloud.size() + cap - 1) / cap);
  std::vector<Eigen::Vector3f> queries;
  queries.reserve(cloud.size() / stride + 1);
  for (std::size_t i = 0; i < cloud.size(); i += stride) queries.push_back(cloud[i]);
  return mean_map_entropy(cloud, queries, config);
}

void append_world_points(const std::vector<Eigen::Vector3f>& scan, const geometry::Mat4& T_w_s, std::size_t stride,
                         double min_range, double max_range, std::vector<Eigen::Vector3f>& out) {
  const Eigen::Matrix3d R = T_w_s.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = T_w_s.topRightCorner<3, 1>();
  const double lo = min_range * min_range, hi = max_range * max_range;
  stride = std::max<std::size_t>(1, stride);
  for (std::size_t i = 0; i < scan.size(); i += stride) {
    const Eigen::Vector3d p = scan[i].cast<double>();
    const double d2 = p.squaredNorm();
    if (!p.allFinite() || d2 < lo || d2 > hi) continue;
    out.emplace_back((R * p + t).cast<float>());
  }
}

}  // namespace debias::map
