// The occupancy octree: ray casting from the sensor origin, max range, the .bt round trip
// through the OctoMap API, multi-view counting and independence of the thread count.
#include <gtest/gtest.h>
#include <octomap/OcTree.h>
#include <tbb/task_arena.h>

#include <fstream>
#include <iterator>

#include "debias/base/error.hpp"
#include "debias/map/occupancy_map.hpp"
#include "debias/map/topdown.hpp"
#include "test_tmpdir.hpp"

using namespace debias;

namespace {

// A wall x = d, |y| <= 3, |z| <= 1, sampled every 2 cm, in the sensor frame.
std::vector<Eigen::Vector3f> wall(float d) {
  std::vector<Eigen::Vector3f> pts;
  for (float y = -3.0F; y <= 3.0F; y += 0.02F)
    for (float z = -1.0F; z <= 1.0F; z += 0.02F) pts.emplace_back(d, y, z);
  return pts;
}

geometry::Mat4 at(double x, double y) {
  geometry::Mat4 T = geometry::Mat4::Identity();
  T(0, 3) = x;
  T(1, 3) = y;
  return T;
}

// Occupancy at a world point: 1 occupied, 0 free, -1 unknown.
int state(const octomap::OcTree& t, double x, double y, double z) {
  const octomap::OcTreeNode* n = t.search(x, y, z);
  if (n == nullptr) return -1;
  return t.isNodeOccupied(n) ? 1 : 0;
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

TEST(OccupancyMap, RaysCarveFreeSpaceAndEndInOccupiedVoxels) {
  map::MapConfig c;
  c.resolution = 0.2;
  map::OccupancyMap m(c);
  m.insert(wall(10.0F), at(0, 0));
  TempDir tmp;
  m.write_bt(tmp.path() / "wall.bt");
  octomap::OcTree t(0.1);
  ASSERT_TRUE(t.readBinary((tmp.path() / "wall.bt").string()));
  EXPECT_DOUBLE_EQ(t.getResolution(), 0.2);
  EXPECT_EQ(state(t, 10.05, 0.1, 0.1), 1);
  EXPECT_EQ(state(t, 5.0, 0.1, 0.1), 0);
  EXPECT_EQ(state(t, 12.0, 0.1, 0.1), -1);  // behind the wall: never seen
  const auto s = m.stats();
  EXPECT_EQ(s.frames, 1u);
  EXPECT_EQ(s.points, wall(10.0F).size());
  // The wall is 6 m x 2 m, one voxel thick (10.0 is a voxel boundary: 10.0-10.2).
  EXPECT_NEAR(static_cast<double>(s.occupied_voxels), 30.0 * 10.0, 40.0);
  EXPECT_DOUBLE_EQ(s.multi_view_fraction, 0.0);  // one frame
}

TEST(OccupancyMap, ReturnsBeyondMaxRangeOnlyCarveFreeSpace) {
  map::MapConfig c;
  c.max_range = 8.0;
  map::OccupancyMap m(c);
  m.insert(wall(10.0F), at(0, 0));
  EXPECT_EQ(m.stats().occupied_voxels, 0u);
  TempDir tmp;
  m.write_bt(tmp.path() / "far.bt");
  octomap::OcTree t(0.1);
  ASSERT_TRUE(t.readBinary((tmp.path() / "far.bt").string()));
  EXPECT_EQ(state(t, 5.0, 0.1, 0.1), 0);
  EXPECT_EQ(state(t, 9.0, 0.1, 0.1), -1);
}

TEST(OccupancyMap, BtFileLoadsBackWithTheSameOccupiedLeaves) {
  map::MapConfig c;
  c.resolution = 0.1;
  map::OccupancyMap m(c);
  for (int k = 0; k < 4; ++k) m.insert(wall(8.0F - 0.5F * static_cast<float>(k)), at(0.5 * k, 0.0));
  TempDir tmp;
  const auto path = tmp.path() / "walls.bt";
  m.write_bt(path);
  const auto mine = m.occupied();
  const auto stats = m.stats();
  octomap::OcTree t(0.5);
  ASSERT_TRUE(t.readBinary(path.string()));
  std::size_t occupied_leaves = 0;
  for (auto it = t.begin_leafs(); it != t.end_leafs(); ++it) occupied_leaves += t.isNodeOccupied(*it) ? 1 : 0;
  EXPECT_GT(occupied_leaves, 100u);
  EXPECT_EQ(occupied_leaves, mine.size());
  EXPECT_EQ(t.getNumLeafNodes(), stats.leaves);
  EXPECT_EQ(map::read_bt_occupied(path).size(), mine.size());
  EXPECT_EQ(map::count_bt_occupied_voxels(path), stats.occupied_voxels);
  // All four scans see the same wall (x = 8 in the world): every wall voxel hit four times.
  EXPECT_GT(stats.multi_view_fraction, 0.95);
  EXPECT_GT(stats.memory_bytes, 0u);
  EXPECT_THROW(map::read_bt_occupied(tmp.path() / "missing.bt"), debias::InputError);
}

// A .bt is a result like the reports: replaced by a rename (a hard-linked copy keeps the old
// map), and a path that cannot be written is bad input, not an internal failure.
TEST(OccupancyMap, BtFileIsReplacedWholeAndAnUnwritablePathIsBadInput) {
  map::MapConfig c;
  c.resolution = 0.1;
  map::OccupancyMap m(c);
  m.insert(wall(8.0F), at(0.0, 0.0));
  TempDir tmp;
  const auto path = tmp.path() / "maps" / "walls.bt";
  m.write_bt(path);
  const std::string first = slurp(path);
  std::filesystem::create_hard_link(path, tmp.path() / "copy.bt");
  m.insert(wall(6.0F), at(0.5, 0.0));
  m.write_bt(path);
  EXPECT_NE(slurp(path), first);
  EXPECT_EQ(slurp(tmp.path() / "copy.bt"), first);
  std::ofstream(tmp.path() / "file") << "not a folder";
  EXPECT_THROW(m.write_bt(tmp.path() / "file" / "walls.bt"), debias::InputError);
}

TEST(OccupancyMap, MisalignedScansAreHitFromFewerFrames) {
  map::MapConfig c;
  map::OccupancyMap good(c), bad(c);
  for (int k = 0; k < 4; ++k) {
    good.insert(wall(8.0F), at(0, 0));
    bad.insert(wall(8.0F), at(0.3 * k, 0));  // the wall moves by 30 cm a frame
  }
  EXPECT_GT(good.stats().multi_view_fraction, 0.95);
  EXPECT_LT(bad.stats().multi_view_fraction, 0.2);
}

TEST(OccupancyMap, SameFileOnOneAndTwoThreads) {
  TempDir tmp;
  auto build = [&](int threads, const std::string& name) {
    tbb::task_arena(threads).execute([&] {
      map::OccupancyMap m(map::MapConfig{});
      for (int k = 0; k < 3; ++k) m.insert(wall(9.0F), at(0.37 * k, 0.11 * k));
      m.write_bt(tmp.path() / name);
    });
    return slurp(tmp.path() / name);
  };
  const std::string a = build(1, "a.bt"), b = build(2, "b.bt");
  EXPECT_FALSE(a.empty());
  EXPECT_EQ(a, b);
}

TEST(OccupancyMap, BitmapAndHashSetDedupeGiveTheSameFile) {
  TempDir tmp;
  auto build = [&](double bitmap_bytes, const std::string& name) {
    map::MapConfig c;
    c.max_bitmap_bytes = bitmap_bytes;
    map::OccupancyMap m(c);
    for (int k = 0; k < 3; ++k) m.insert(wall(9.0F + 0.1F * static_cast<float>(k)), at(0.37 * k, 0.11 * k));
    m.write_bt(tmp.path() / name);
    return slurp(tmp.path() / name);
  };
  const std::string a = build(96e6, "bitmap.bt"), b = build(0.0, "hash.bt");
  EXPECT_FALSE(a.empty());
  EXPECT_EQ(a, b);
}

TEST(OccupancyMap, ConfigIsValidated) {
  map::MapConfig c;
  c.resolution = 0.0;
  EXPECT_THROW(map::OccupancyMap{c}, debias::InputError);
  c = {};
  c.min_range = 50.0;
  EXPECT_THROW(c.validate(), debias::InputError);
}

TEST(OccupancyMap, TopDownPictureIsWritten) {
  map::OccupancyMap m(map::MapConfig{});
  m.insert(wall(6.0F), at(0, 0));
  TempDir tmp;
  const auto path = tmp.path() / "top.png";
  map::write_topdown_png(path, {{"odometry", m.occupied()}, {"gt", m.occupied()}});
  const std::string f = slurp(path);
  ASSERT_GT(f.size(), 100u);
  EXPECT_EQ(f.substr(1, 3), "PNG");
}
