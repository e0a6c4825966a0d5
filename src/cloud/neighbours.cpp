#include "neighbours.hpp"

#include <algorithm>
#include <array>
#include <nanoflann.hpp>

namespace debias::cloud::detail {
namespace {

Eigen::Vector3f xyz(const io::PointXYZI& p) { return {p.x, p.y, p.z}; }

// nanoflann adaptor over the valid points of a scan.
struct ScanAdaptor {
  const io::Scan* scan = nullptr;
  std::vector<std::size_t> ids;
  [[nodiscard]] std::size_t kdtree_get_point_count() const { return ids.size(); }
  [[nodiscard]] float kdtree_get_pt(std::size_t idx, std::size_t dim) const {
    const auto& p = scan->points[ids[idx]];
    return dim == 0 ? p.x : (dim == 1 ? p.y : p.z);
  }
  template <class BBox>
  bool kdtree_get_bbox(BBox& /*bb*/) const {
    return false;
  }
};
using KdTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, ScanAdaptor>, ScanAdaptor, 3>;

}  // namespace

struct NeighbourFinder::Tree {
  ScanAdaptor adaptor;
  std::unique_ptr<KdTree> index;
};

NeighbourFinder::NeighbourFinder(const io::Scan& scan, const RangeImage& image, const ExtractionConfig& config)
    : scan_(scan), image_(image), config_(config) {
  const int k = std::max(3, config.k);
  if (config.search == NeighbourSearch::kKdTree) {
    capacity_ = static_cast<std::size_t>(k);
    tree_ = std::make_unique<Tree>();
    tree_->adaptor.scan = &scan;
    for (std::size_t i = 0; i < scan.points.size(); ++i) {
      if (image.valid[i] != 0U) tree_->adaptor.ids.push_back(i);
    }
    tree_->index = std::make_unique<KdTree>(3, tree_->adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(16));
    tree_->index->buildIndex();
  } else {
    const int rings = 2 * std::max(0, config.ring_window) + 1;
    per_ring_ = std::max(1, (k - 1 + rings - 1) / rings);
    capacity_ = 1 + static_cast<std::size_t>(rings * per_ring_);
  }
}

NeighbourFinder::~NeighbourFinder() = default;

std::size_t NeighbourFinder::gather(std::size_t i, Eigen::Vector3f* out, std::vector<std::size_t>& scratch) const {
  return tree_ ? gather_tree(i, out, scratch) : gather_image(i, out);
}

std::size_t NeighbourFinder::gather_tree(std::size_t i, Eigen::Vector3f* out, std::vector<std::size_t>& scratch) const {
  const auto& p = scan_.points[i];
  const float q[3] = {p.x, p.y, p.z};
  std::vector<float> d2(capacity_);
  const std::size_t found = tree_->index->knnSearch(q, capacity_, scratch.data(), d2.data());
  const float max_d2 = config_.max_neighbour_distance * config_.max_neighbour_distance;
  std::size_t n = 0;
  for (std::size_t j = 0; j < found; ++j) {
    if (d2[j] <= max_d2) out[n++] = xyz(scan_.points[tree_->adaptor.ids[scratch[j]]]);
  }
  return n;
}

// Hand-written rather than a generic k-NN: this is the hot loop of extraction (one call per
// candidate point, ~60k a frame), and the ring structure bounds the search to a few dozen pixels.
std::size_t NeighbourFinder::gather_image(std::size_t i, Eigen::Vector3f* out) const {
  const auto& p = scan_.points[i];
  const Eigen::Vector3f query = xyz(p);
  out[0] = query;
  std::size_t n = 1;
  const int r0 = image_.row[i];
  const int c0 = image_.column[i];
  const int cols = image_.columns;
  const int cw = std::min(config_.column_window, cols / 2 - 1);
  const float max_d2 = config_.max_neighbour_distance * config_.max_neighbour_distance;
  constexpr int kMaxPerRing = 32;
  const int m = std::min(per_ring_, kMaxPerRing);
  int rings = 1;
  for (int r = std::max(0, r0 - config_.ring_window); r <= std::min(image_.rows - 1, r0 + config_.ring_window); ++r) {
    // m smallest distances on this ring, kept sorted by insertion (m is ~4).
    std::array<float, kMaxPerRing> best_d;
    std::array<std::int32_t, kMaxPerRing> best_i;
    int count = 0;
    const std::int32_t* row = image_.pixels.data() + static_cast<std::ptrdiff_t>(r) * cols;
    for (int dc = -cw; dc <= cw; ++dc) {
      int c = c0 + dc;
      c += c < 0 ? cols : (c >= cols ? -cols : 0);
      const std::int32_t j = row[c];
      if (j < 0 || static_cast<std::size_t>(j) == i) continue;
      const auto& q = scan_.points[static_cast<std::size_t>(j)];
      const float dx = q.x - p.x;
      const float dy = q.y - p.y;
      const float dz = q.z - p.z;
      const float d2 = dx * dx + dy * dy + dz * dz;
      if (d2 > max_d2 || (count == m && d2 >= best_d[static_cast<std::size_t>(m - 1)])) continue;
      int pos = count < m ? count++ : m - 1;
      while (pos > 0 && best_d[static_cast<std::size_t>(pos - 1)] > d2) {
        best_d[static_cast<std::size_t>(pos)] = best_d[static_cast<std::size_t>(pos - 1)];
        best_i[static_cast<std::size_t>(pos)] = best_i[static_cast<std::size_t>(pos - 1)];
        --pos;
      }
      best_d[static_cast<std::size_t>(pos)] = d2;
      best_i[static_cast<std::size_t>(pos)] = j;
    }
    if (count > 0 && r != r0) ++rings;
    for (int t = 0; t < count; ++t) out[n++] = xyz(scan_.points[static_cast<std::size_t>(best_i[static_cast<std::size_t>(t)])]);
  }
  return rings >= config_.min_rings ? n : 0;
}

}  // namespace debias::cloud::detail
