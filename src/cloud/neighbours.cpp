#include "neighbours.hpp"

#include <algorithm>
#include <array>
#include <limits>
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

std::size_t NeighbourFinder::gather(std::size_t i, Eigen::Vector3f* out, std::vector<std::uint32_t>& scratch) const {
  return tree_ ? gather_tree(i, out, scratch) : gather_image(i, out);
}

std::size_t NeighbourFinder::gather_tree(std::size_t i, Eigen::Vector3f* out,
                                         std::vector<std::uint32_t>& scratch) const {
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
// Distances of a ring's window are computed in one branch-free pass.
std::size_t NeighbourFinder::gather_image(std::size_t i, Eigen::Vector3f* out) const {
  const auto& p = scan_.points[i];
  out[0] = xyz(p);
  std::size_t n = 1;
  const int r0 = image_.row[i];
  const int c0 = image_.column[i];
  const int cols = image_.columns;
  constexpr int kMaxWindow = 64;
  const int cw = std::min({config_.column_window, cols / 2 - 1, (kMaxWindow - 1) / 2});
  const int width = 2 * cw + 1;
  const float max_d2 = config_.max_neighbour_distance * config_.max_neighbour_distance;
  const int m = std::min(per_ring_, width);
  const bool wraps = c0 - cw < 0 || c0 + cw >= cols;
  int rings = 1;
  constexpr float kInf = std::numeric_limits<float>::infinity();
  std::array<float, kMaxWindow> d2;
  std::array<const RangeImage::Cell*, kMaxWindow> cell;
  for (int r = std::max(0, r0 - config_.ring_window); r <= std::min(image_.rows - 1, r0 + config_.ring_window); ++r) {
    const RangeImage::Cell* row = image_.pixels.data() + static_cast<std::ptrdiff_t>(r) * cols;
    for (int t = 0; t < width; ++t) {
      int c = c0 - cw + t;
      if (wraps) c += c < 0 ? cols : (c >= cols ? -cols : 0);
      const RangeImage::Cell& q = row[c];
      const float dx = q.x - p.x;
      const float dy = q.y - p.y;
      const float dz = q.z - p.z;
      const float d = dx * dx + dy * dy + dz * dz;
      const bool usable = q.index >= 0 && static_cast<std::size_t>(q.index) != i && d <= max_d2;
      d2[static_cast<std::size_t>(t)] = usable ? d : kInf;
      cell[static_cast<std::size_t>(t)] = &q;
    }
    // Start at the nearest column and grow the run left or right, whichever side is nearer:
    // along a ring distances rise away from the nearest return on a surface, so this picks
    // the m nearest in O(width + m) without sorting.
    int best = 0;
    for (int t = 1; t < width; ++t)
      best = d2[static_cast<std::size_t>(t)] < d2[static_cast<std::size_t>(best)] ? t : best;
    int taken = 0;
    if (d2[static_cast<std::size_t>(best)] != kInf) {
      int lo = best - 1;
      int hi = best + 1;
      const RangeImage::Cell* q = cell[static_cast<std::size_t>(best)];
      out[n++] = Eigen::Vector3f(q->x, q->y, q->z);
      for (taken = 1; taken < m; ++taken) {
        const float dl = lo >= 0 ? d2[static_cast<std::size_t>(lo)] : kInf;
        const float dh = hi < width ? d2[static_cast<std::size_t>(hi)] : kInf;
        if (dl == kInf && dh == kInf) break;
        const int t = dl <= dh ? lo-- : hi++;
        q = cell[static_cast<std::size_t>(t)];
        out[n++] = Eigen::Vector3f(q->x, q->y, q->z);
      }
    }
    if (taken > 0 && r != r0) ++rings;
  }
  return rings >= config_.min_rings ? n : 0;
}

}  // namespace debias::cloud::detail
