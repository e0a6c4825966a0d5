#include "debias/map/occupancy_map.hpp"

#include <octomap/OcTree.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>
#include <unordered_map>

#include "debias/base/error.hpp"
#include "debias/base/for_blocks.hpp"
#include "debias/base/text_file.hpp"

namespace debias::map {
namespace {

// Points (and rays) per block of base::for_blocks: each block fills its own slot and the slots
// are merged in block order, so nothing depends on how many threads ran.
constexpr std::size_t kBlock = 2048;
// Scans between inner-node updates and pruning: memory of unpruned free space vs. traversals.
constexpr std::size_t kTidyEvery = 8;

std::size_t occupied_volume(const octomap::OcTree& tree) {
  std::size_t n = 0;
  const unsigned depth = tree.getTreeDepth();
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (tree.isNodeOccupied(*it)) n += std::size_t{1} << (3U * (depth - it.getDepth()));
  }
  return n;
}

std::vector<Voxel> occupied_leaves(const octomap::OcTree& tree) {
  std::vector<Voxel> out;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    out.push_back(
        {Eigen::Vector3f(static_cast<float>(it.getX()), static_cast<float>(it.getY()), static_cast<float>(it.getZ())),
         static_cast<float>(it.getSize())});
  }
  return out;
}

}  // namespace

void MapConfig::validate() const {
  auto need = [](bool ok, const char* what) {
    if (!ok) throw InputError(std::string("map: ") + what);
  };
  need(resolution > 0.0 && std::isfinite(resolution), "resolution must be > 0");
  need(max_range > 0.0, "max_range must be > 0");
  need(min_range >= 0.0 && min_range < max_range, "min_range must be in [0, max_range)");
  need(prob_hit > 0.5 && prob_hit < 1.0, "prob_hit must be in (0.5, 1)");
  need(prob_miss > 0.0 && prob_miss < 0.5, "prob_miss must be in (0, 0.5)");
  need(clamp_min > 0.0 && clamp_min < clamp_max && clamp_max < 1.0, "need 0 < clamp_min < clamp_max < 1");
}

namespace {
struct ScanEnds;
}  // namespace

struct OccupancyMap::Impl {
  MapConfig config;
  octomap::OcTree tree;
  // Frames that hit each voxel (one count per frame, however many returns fell into it).
  std::unordered_map<octomap::OcTreeKey, std::uint32_t, octomap::OcTreeKey::KeyHash> hits;
  std::size_t frames = 0, points = 0;
  // "Already listed in this scan" bits of the cube of voxels within max_range of the sensor.
  // OctoMap's KeySet (a node-allocating hash set) took a third of the insertion time; a bitmap
  // of the local cube dedupes the ray voxels of a scan with one atomic OR per voxel, in parallel.
  // Empty when the cube would be too large (fine resolution, long range): KeySet path then.
  std::unique_ptr<std::atomic<std::uint64_t>[]> bits;
  int half = 0, side = 0;
  // Inner nodes are updated lazily (OctoMap's lazy_eval) and the tree is pruned every few scans
  // and before it is read: per-update pruning (getMaxChildLogOdds, pruneNode) was the other third.
  bool dirty = false;
  std::size_t since_tidy = 0;

  explicit Impl(const MapConfig& c) : config(c), tree(c.resolution) {
    tree.setProbHit(c.prob_hit);
    tree.setProbMiss(c.prob_miss);
    tree.setClampingThresMin(c.clamp_min);
    tree.setClampingThresMax(c.clamp_max);
    half = static_cast<int>(std::ceil(c.max_range / c.resolution)) + 2;
    side = 2 * half + 1;
    const double words = std::pow(static_cast<double>(side), 3) / 64.0 + 1.0;
    if (words * 8.0 <= c.max_bitmap_bytes)
      bits.reset(new std::atomic<std::uint64_t>[static_cast<std::size_t>(words)]());
  }

  void tidy() {
    if (!dirty) return;
    tree.updateInnerOccupancy();
    tree.prune();
    dirty = false;
    since_tidy = 0;
  }

  // Index of `k` in the cube centred on `o`, or -1 outside it.
  [[nodiscard]] std::int64_t cell(const octomap::OcTreeKey& k, const octomap::OcTreeKey& o) const {
    std::int64_t idx = 0;
    for (int i = 0; i < 3; ++i) {
      const int d =
          static_cast<int>(k[static_cast<unsigned>(i)]) - static_cast<int>(o[static_cast<unsigned>(i)]) + half;
      if (d < 0 || d >= side) return -1;
      idx = idx * side + d;
    }
    return idx;
  }
  // Sets the bit of `k`; true when it was not set before.
  bool claim(std::int64_t idx) {
    if (idx < 0) return false;
    const auto bit = std::uint64_t{1} << static_cast<unsigned>(idx & 63);
    return (bits[static_cast<std::size_t>(idx >> 6)].fetch_or(bit, std::memory_order_relaxed) & bit) == 0;
  }
  void release(std::int64_t idx) {
    if (idx >= 0) bits[static_cast<std::size_t>(idx >> 6)].store(0, std::memory_order_relaxed);
  }
  // The free voxels of one scan's rays, each listed once: deduplicated by the bitmap around the
  // sensor, or by hash sets when there is none.
  std::vector<octomap::OcTreeKey> free_by_bitmap(const ScanEnds& s, const octomap::point3d& origin,
                                                 const octomap::OcTreeKey& origin_key);
  [[nodiscard]] std::vector<octomap::OcTreeKey> free_by_hash_set(const ScanEnds& s,
                                                                 const octomap::point3d& origin) const;
};

OccupancyMap::OccupancyMap(const MapConfig& config) {
  config.validate();
  impl_ = std::make_unique<Impl>(config);
}
OccupancyMap::~OccupancyMap() = default;
OccupancyMap::OccupancyMap(OccupancyMap&&) noexcept = default;
OccupancyMap& OccupancyMap::operator=(OccupancyMap&&) noexcept = default;

const MapConfig& OccupancyMap::config() const { return impl_->config; }

namespace {

// The ray ends of one scan: one per voxel a return fell into (OctoMap's discretize = true), in
// block order; those within max_range are also the voxels marked occupied.
struct ScanEnds {
  std::vector<octomap::OcTreeKey> ends, occupied;
  std::vector<char> within;  // per end: 1 within max_range
  std::size_t returns = 0;   // returns that fell into the tree
};

ScanEnds end_voxels(const octomap::OcTree& tree, const std::vector<Eigen::Vector3f>& points,
                    const geometry::Mat4& T_w_s, const octomap::point3d& origin, const MapConfig& c) {
  const Eigen::Matrix3d R = T_w_s.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = T_w_s.topRightCorner<3, 1>();
  const double min2 = c.min_range * c.min_range;
  const std::size_t nb = base::block_count(points.size(), kBlock);
  std::vector<std::vector<octomap::OcTreeKey>> block_ends(nb);
  base::for_blocks(points.size(), kBlock, [&](std::size_t begin, std::size_t end, std::size_t b) {
    for (std::size_t i = begin; i < end; ++i) {
      const Eigen::Vector3d p = points[i].cast<double>();
      if (!p.allFinite() || p.squaredNorm() < min2) continue;
      const Eigen::Vector3d w = R * p + t;
      octomap::OcTreeKey key;
      if (tree.coordToKeyChecked(w.x(), w.y(), w.z(), key)) block_ends[b].push_back(key);
    }
  });
  ScanEnds s;
  octomap::KeySet end_set;
  for (std::size_t b = 0; b < nb; ++b) {
    s.returns += block_ends[b].size();
    for (const auto& k : block_ends[b])
      if (end_set.insert(k).second) s.ends.push_back(k);
  }
  s.within.resize(s.ends.size());
  for (std::size_t i = 0; i < s.ends.size(); ++i) {
    s.within[i] = (tree.keyToCoord(s.ends[i]) - origin).norm() <= c.max_range ? 1 : 0;
    if (s.within[i] != 0) s.occupied.push_back(s.ends[i]);
  }
  return s;
}

// Where the ray to end i stops: the end voxel's centre, or the point at max_range on the way
// (an end beyond max_range marks nothing occupied).
octomap::point3d ray_target(const octomap::OcTree& tree, const ScanEnds& s, std::size_t i,
                            const octomap::point3d& origin, double max_range) {
  octomap::point3d target = tree.keyToCoord(s.ends[i]);
  if (s.within[i] == 0) target = origin + (target - origin) * static_cast<float>(max_range / (target - origin).norm());
  return target;
}

}  // namespace

std::vector<octomap::OcTreeKey> OccupancyMap::Impl::free_by_bitmap(const ScanEnds& s, const octomap::point3d& origin,
                                                                   const octomap::OcTreeKey& origin_key) {
  for (const auto& k : s.occupied) claim(cell(k, origin_key));
  std::vector<std::vector<octomap::OcTreeKey>> block_free(base::block_count(s.ends.size(), kBlock));
  base::for_blocks(s.ends.size(), kBlock, [&](std::size_t begin, std::size_t end, std::size_t b) {
    octomap::KeyRay ray;
    for (std::size_t i = begin; i < end; ++i) {
      if (!tree.computeRayKeys(origin, ray_target(tree, s, i, origin, config.max_range), ray)) continue;
      for (const auto& k : ray) {
        const std::int64_t idx = cell(k, origin_key);
        if (claim(idx)) block_free[b].push_back(k);
      }
    }
  });
  // Which block listed a voxel first depends on the threads; the sorted union does not.
  std::vector<octomap::OcTreeKey> free_cells;
  for (const auto& v : block_free) free_cells.insert(free_cells.end(), v.begin(), v.end());
  for (const auto& k : free_cells) release(cell(k, origin_key));
  for (const auto& k : s.occupied) release(cell(k, origin_key));
  return free_cells;
}

std::vector<octomap::OcTreeKey> OccupancyMap::Impl::free_by_hash_set(const ScanEnds& s,
                                                                     const octomap::point3d& origin) const {
  std::vector<octomap::KeySet> block_free(base::block_count(s.ends.size(), kBlock));
  base::for_blocks(s.ends.size(), kBlock, [&](std::size_t begin, std::size_t end, std::size_t b) {
    octomap::KeyRay ray;
    for (std::size_t i = begin; i < end; ++i)
      if (tree.computeRayKeys(origin, ray_target(tree, s, i, origin, config.max_range), ray))
        block_free[b].insert(ray.begin(), ray.end());
  });
  octomap::KeySet all;
  for (const auto& b : block_free) all.insert(b.begin(), b.end());
  const octomap::KeySet occ(s.occupied.begin(), s.occupied.end());
  std::vector<octomap::OcTreeKey> free_cells;
  for (const auto& k : all)
    if (occ.find(k) == occ.end()) free_cells.push_back(k);
  return free_cells;
}

void OccupancyMap::insert(const std::vector<Eigen::Vector3f>& points, const geometry::Mat4& T_w_s) {
  Impl& im = *impl_;
  octomap::OcTree& tree = im.tree;
  const octomap::point3d origin(static_cast<float>(T_w_s(0, 3)), static_cast<float>(T_w_s(1, 3)),
                                static_cast<float>(T_w_s(2, 3)));
  octomap::OcTreeKey origin_key;
  if (!tree.coordToKeyChecked(origin, origin_key)) throw std::invalid_argument("map: sensor origin outside the octree");

  // 1. End voxels; 2. rays from the sensor to each of them. A voxel that is an end of this scan is
  //    never also free (occupied wins, as in OctoMap's computeUpdate).
  ScanEnds s = end_voxels(tree, points, T_w_s, origin, im.config);
  im.points += s.returns;
  std::vector<octomap::OcTreeKey> free_cells =
      im.bits ? im.free_by_bitmap(s, origin, origin_key) : im.free_by_hash_set(s, origin);
  // A fixed update order (x, y, z major) also walks the tree with some locality.
  const auto less = [](const octomap::OcTreeKey& a, const octomap::OcTreeKey& b) {
    return std::tie(a[0], a[1], a[2]) < std::tie(b[0], b[1], b[2]);
  };
  tbb::parallel_sort(free_cells.begin(), free_cells.end(), less);
  std::sort(s.occupied.begin(), s.occupied.end(), less);

  // 3. Updates: each voxel once per scan. Per-voxel log-odds sums do not depend on the order.
  for (const auto& k : free_cells) tree.updateNode(k, false, /*lazy_eval=*/true);
  for (const auto& k : s.occupied) {
    tree.updateNode(k, true, /*lazy_eval=*/true);
    ++im.hits[k];
  }
  im.dirty = true;
  ++im.frames;
  if (++im.since_tidy >= kTidyEvery) im.tidy();
}

MapStats OccupancyMap::stats() const {
  impl_->tidy();
  const octomap::OcTree& tree = impl_->tree;
  MapStats s;
  s.frames = impl_->frames;
  s.points = impl_->points;
  s.occupied_voxels = occupied_volume(tree);
  s.leaves = tree.getNumLeafNodes();
  s.memory_bytes = tree.memoryUsage();
  std::size_t occ = 0, multi = 0;
  for (const auto& [key, count] : impl_->hits) {
    const octomap::OcTreeNode* n = tree.search(key);
    if (n == nullptr || !tree.isNodeOccupied(n)) continue;
    ++occ;
    multi += count > 1 ? 1 : 0;
  }
  s.multi_view_fraction = occ > 0 ? static_cast<double>(multi) / static_cast<double>(occ) : 0.0;
  return s;
}

std::vector<Voxel> OccupancyMap::occupied() const {
  impl_->tidy();
  return occupied_leaves(impl_->tree);
}

void OccupancyMap::write_bt(const std::filesystem::path& path) {
  impl_->tidy();
  std::ostringstream bytes;
  // Serialising to memory fails only on a bug; the file's failures are write_file_atomically's.
  if (!impl_->tree.writeBinary(bytes)) throw std::runtime_error("map: OctoMap could not serialise " + path.string());
  base::write_file_atomically(path, bytes.view());
}

namespace {
octomap::OcTree read_tree(const std::filesystem::path& path) {
  octomap::OcTree tree(0.1);
  if (!std::filesystem::exists(path) || !tree.readBinary(path.string())) {
    throw InputError("map: cannot read OctoMap binary tree " + path.string());
  }
  return tree;
}
}  // namespace

std::vector<Voxel> read_bt_occupied(const std::filesystem::path& path, double* resolution) {
  const octomap::OcTree tree = read_tree(path);
  if (resolution != nullptr) *resolution = tree.getResolution();
  return occupied_leaves(tree);
}

std::size_t count_bt_occupied_voxels(const std::filesystem::path& path) { return occupied_volume(read_tree(path)); }

}  // namespace debias::map
