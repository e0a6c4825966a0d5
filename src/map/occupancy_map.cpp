#include "debias/map/occupancy_map.hpp"

#include <octomap/OcTree.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include "debias/io/error.hpp"

namespace debias::map {
namespace {

// Fixed blocks, not TBB's automatic partitioning: each block fills its own slot and the slots
// are merged in block order, so nothing depends on how many threads ran.
constexpr std::size_t kBlock = 2048;

std::size_t blocks_of(std::size_t n) { return (n + kBlock - 1) / kBlock; }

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
    out.push_back({Eigen::Vector3f(static_cast<float>(it.getX()), static_cast<float>(it.getY()), static_cast<float>(it.getZ())),
                   static_cast<float>(it.getSize())});
  }
  return out;
}

}  // namespace

void MapConfig::validate() const {
  auto need = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("map: ") + what);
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

  explicit Impl(const MapConfig& c) : config(c), tree(c.resolution) {
    tree.setProbHit(c.prob_hit);
    tree.setProbMiss(c.prob_miss);
    tree.setClampingThresMin(c.clamp_min);
    tree.setClampingThresMax(c.clamp_max);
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
  octomap::OcTree& tree = impl_->tree;
  const MapConfig& c = impl_->config;
  const Eigen::Matrix3d R = T_w_s.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = T_w_s.topRightCorner<3, 1>();
  const octomap::point3d origin(static_cast<float>(t.x()), static_cast<float>(t.y()), static_cast<float>(t.z()));
  const double min2 = c.min_range * c.min_range;

  // 1. End voxels (OctoMap's discretize = true): one ray per voxel a return fell into.
  const std::size_t nb = blocks_of(points.size());
  std::vector<std::vector<octomap::OcTreeKey>> block_ends(nb);
  std::vector<std::size_t> block_points(nb, 0);
  tbb::parallel_for(std::size_t{0}, nb, [&](std::size_t b) {
    const std::size_t end = std::min(points.size(), (b + 1) * kBlock);
    for (std::size_t i = b * kBlock; i < end; ++i) {
      const Eigen::Vector3d p = points[i].cast<double>();
      if (!p.allFinite() || p.squaredNorm() < min2) continue;
      const Eigen::Vector3d w = R * p + t;
      octomap::OcTreeKey key;
      if (!tree.coordToKeyChecked(w.x(), w.y(), w.z(), key)) continue;
      block_ends[b].push_back(key);
      ++block_points[b];
    }
  });
  octomap::KeySet end_set;
  std::vector<octomap::OcTreeKey> ends;
  for (std::size_t b = 0; b < nb; ++b) {
    impl_->points += block_points[b];
    for (const auto& k : block_ends[b])
      if (end_set.insert(k).second) ends.push_back(k);
  }

  // 2. Rays from the sensor to each end voxel's centre; ends beyond max_range are cut there and
  //    mark nothing occupied.
  const std::size_t ne = blocks_of(ends.size());
  std::vector<octomap::KeySet> block_free(ne);
  std::vector<std::vector<octomap::OcTreeKey>> block_occ(ne);
  tbb::parallel_for(std::size_t{0}, ne, [&](std::size_t b) {
    octomap::KeyRay ray;
    const std::size_t end = std::min(ends.size(), (b + 1) * kBlock);
    for (std::size_t i = b * kBlock; i < end; ++i) {
      octomap::point3d target = tree.keyToCoord(ends[i]);
      const double range = (target - origin).norm();
      const bool within = range <= c.max_range;
      if (!within) target = origin + (target - origin) * static_cast<float>(c.max_range / range);
      if (tree.computeRayKeys(origin, target, ray)) block_free[b].insert(ray.begin(), ray.end());
      if (within) block_occ[b].push_back(ends[i]);
    }
  });
  octomap::KeySet occupied, free_cells;
  for (std::size_t b = 0; b < ne; ++b) {
    occupied.insert(block_occ[b].begin(), block_occ[b].end());
    free_cells.insert(block_free[b].begin(), block_free[b].end());
  }

  // 3. Updates: each voxel once per scan, occupied winning over free. Per-key log-odds sums do
  //    not depend on the order of the keys, so set iteration order does not matter.
  for (const auto& k : free_cells)
    if (occupied.find(k) == occupied.end()) tree.updateNode(k, false);
  for (const auto& k : occupied) {
    tree.updateNode(k, true);
    ++impl_->hits[k];
  }
  ++impl_->frames;
}

MapStats OccupancyMap::stats() const {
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

std::vector<Voxel> OccupancyMap::occupied() const { return occupied_leaves(impl_->tree); }

void OccupancyMap::write_bt(const std::filesystem::path& path) {
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
  if (!impl_->tree.writeBinary(path.string())) throw InputError("map: cannot write " + path.string());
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
