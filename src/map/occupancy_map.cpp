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
};

OccupancyMap::OccupancyMap(const MapConfig& config) {
  config.validate();
  impl_ = std::make_unique<Impl>(config);
}
OccupancyMap::~OccupancyMap() = default;
OccupancyMap::OccupancyMap(OccupancyMap&&) noexcept = default;
OccupancyMap& OccupancyMap::operator=(OccupancyMap&&) noexcept = default;

const MapConfig& OccupancyMap::config() const { return impl_->config; }

void OccupancyMap::insert(const std::vector<Eigen::Vector3f>& points, const geometry::Mat4& T_w_s) {
  Impl& im = *impl_;
  octomap::OcTree& tree = im.tree;
  const MapConfig& c = im.config;
  const Eigen::Matrix3d R = T_w_s.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = T_w_s.topRightCorner<3, 1>();
  const octomap::point3d origin(static_cast<float>(t.x()), static_cast<float>(t.y()), static_cast<float>(t.z()));
  octomap::OcTreeKey origin_key;
  if (!tree.coordToKeyChecked(origin, origin_key)) throw std::invalid_argument("map: sensor origin outside the octree");
  const double min2 = c.min_range * c.min_range;

  // 1. End voxels (OctoMap's discretize = true): one ray per voxel a return fell into.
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
  octomap::KeySet end_set;
  std::vector<octomap::OcTreeKey> ends;
  for (std::size_t b = 0; b < nb; ++b) {
    im.points += block_ends[b].size();
    for (const auto& k : block_ends[b])
      if (end_set.insert(k).second) ends.push_back(k);
  }
  std::vector<char> within(ends.size());
  std::vector<octomap::OcTreeKey> occupied;
  for (std::size_t i = 0; i < ends.size(); ++i) {
    within[i] = (tree.keyToCoord(ends[i]) - origin).norm() <= c.max_range ? 1 : 0;
    if (within[i] != 0) occupied.push_back(ends[i]);
  }

  // 2. Rays from the sensor to each end voxel's centre; ends beyond max_range are cut there and
  //    mark nothing occupied. A voxel that is an end of this scan is never also free (occupied
  //    wins, as in OctoMap's computeUpdate).
  std::vector<octomap::OcTreeKey> free_cells;
  const std::size_t ne = base::block_count(ends.size(), kBlock);
  if (im.bits) {
    for (const auto& k : occupied) im.claim(im.cell(k, origin_key));
    std::vector<std::vector<octomap::OcTreeKey>> block_free(ne);
    base::for_blocks(ends.size(), kBlock, [&](std::size_t begin, std::size_t end, std::size_t b) {
      octomap::KeyRay ray;
      for (std::size_t i = begin; i < end; ++i) {
        octomap::point3d target = tree.keyToCoord(ends[i]);
        if (within[i] == 0)
          target = origin + (target - origin) * static_cast<float>(c.max_range / (target - origin).norm());
        if (!tree.computeRayKeys(origin, target, ray)) continue;
        for (const auto& k : ray) {
          const std::int64_t idx = im.cell(k, origin_key);
          if (im.claim(idx)) block_free[b].push_back(k);
        }
      }
    });
    // Which block listed a voxel first depends on the threads; the sorted union does not.
    for (const auto& v : block_free) free_cells.insert(free_cells.end(), v.begin(), v.end());
    for (const auto& k : free_cells) im.release(im.cell(k, origin_key));
    for (const auto& k : occupied) im.release(im.cell(k, origin_key));
  } else {
    std::vector<octomap::KeySet> block_free(ne);
    base::for_blocks(ends.size(), kBlock, [&](std::size_t begin, std::size_t end, std::size_t b) {
      octomap::KeyRay ray;
      for (std::size_t i = begin; i < end; ++i) {
        octomap::point3d target = tree.keyToCoord(ends[i]);
        if (within[i] == 0)
          target = origin + (target - origin) * static_cast<float>(c.max_range / (target - origin).norm());
        if (tree.computeRayKeys(origin, target, ray)) block_free[b].insert(ray.begin(), ray.end());
      }
    });
    octomap::KeySet all;
    for (const auto& s : block_free) all.insert(s.begin(), s.end());
    const octomap::KeySet occ(occupied.begin(), occupied.end());
    for (const auto& k : all)
      if (occ.find(k) == occ.end()) free_cells.push_back(k);
  }
  // A fixed update order (x, y, z major) also walks the tree with some locality.
  const auto less = [](const octomap::OcTreeKey& a, const octomap::OcTreeKey& b) {
    return std::tie(a[0], a[1], a[2]) < std::tie(b[0], b[1], b[2]);
  };
  tbb::parallel_sort(free_cells.begin(), free_cells.end(), less);
  std::sort(occupied.begin(), occupied.end(), less);

  // 3. Updates: each voxel once per scan. Per-voxel log-odds sums do not depend on the order.
  for (const auto& k : free_cells) tree.updateNode(k, false, /*lazy_eval=*/true);
  for (const auto& k : occupied) {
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
