// Whole sequences: procedural world, determinism, KITTI layout round trip.
#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <numbers>

#include "debias/eval/kitti_metric.hpp"
#include "debias/io/kitti.hpp"
#include "debias/sim/simulator.hpp"
#include "debias/sim/trajectory.hpp"
#include "shared_data.hpp"
#include "test_tmpdir.hpp"

using namespace debias;
namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Every file under `dir`, relative path -> bytes.
std::map<std::string, std::string> tree(const fs::path& dir) {
  std::map<std::string, std::string> m;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) m[fs::relative(e.path(), dir).string()] = slurp(e.path());
  return m;
}

sim::SimConfig quick_config(std::uint64_t seed) {
  sim::SimConfig c;
  c.seed = seed;
  c.sensor.azimuth_steps = 500;  // a quarter of the HDL-64E columns keeps the test quick
  c.biases = sim::BiasConfig::all();
  return c;
}

}  // namespace

TEST(SimSequence, SameSeedSameBytesOnAnyThreadCountAndOtherSeedDiffers) {
  sim::PathConfig pc;
  pc.kind = sim::PathKind::kLoop;
  pc.length = 120.0;
  const auto traj = sim::builtin_path(pc);
  TempDir tmp;
  auto write = [&](std::uint64_t seed, const std::string& sub, int threads) {
    tbb::task_arena arena(threads);
    arena.execute([&] {
      const sim::Simulator s(quick_config(seed), traj.T_w_s, traj.times);
      sim::WriteOptions o;
      o.calib = traj.calib;
      o.first = 3;
      o.last = 6;
      sim::write_kitti_sequence(s, tmp.path() / sub, "07", o);
    });
    return tree(tmp.path() / sub);
  };
  const auto a = write(7, "a", 2), b = write(7, "b", 1), c = write(8, "c", 2);
  ASSERT_EQ(a.size(), 3u + 3u + 4u);  // 3 scans, 3 time sidecars, calib, times, poses, sensor truth
  EXPECT_EQ(a, b);
  EXPECT_NE(a.at("sequences/07/velodyne/000000.bin"), c.at("sequences/07/velodyne/000000.bin"));
}

TEST(SimSequence, RevisitedPlaceLooksTheSame) {
  // A loop driven twice: frame k and frame k + one lap see the same world from the same pose.
  sim::PathConfig pc;
  pc.kind = sim::PathKind::kLoop;
  pc.length = 100.0;
  auto traj = sim::builtin_path(pc);
  const std::size_t lap = traj.T_w_s.size() - 1;  // last pose = first pose
  auto T = traj.T_w_s;
  auto t = traj.times;
  for (std::size_t k = 1; k <= 4; ++k) {
    T.push_back(traj.T_w_s[k]);
    t.push_back(t.back() + 0.1);
  }
  auto c = quick_config(3);
  c.biases = sim::BiasConfig::none();
  c.sensor.range_noise_sigma = 0.0;
  c.sensor.dropout_probability = 0.0;
  const sim::Simulator s(c, T, t);
  const auto f1 = s.frame(2), f2 = s.frame(lap + 2);
  ASSERT_EQ(f1.size(), f2.size());
  for (std::size_t i = 0; i < f1.size(); i += 97) {
    EXPECT_NEAR(f1.points[i].x, f2.points[i].x, 1e-3);
    EXPECT_NEAR(f1.points[i].z, f2.points[i].z, 1e-3);
  }
}

TEST(SimSequence, Kitti04LoadsWithTheKittiReader) {
  DEBIAS_REQUIRE_SHARED_DATA("kitti-gt");
  const fs::path poses = fs::path(DEBIAS_DATA_DIR) / "kitti-gt/poses/04.txt";
  const auto traj = sim::load_kitti_trajectory(poses, std::nullopt, std::nullopt, 4);
  ASSERT_EQ(traj.T_w_s.size(), 4u);
  sim::SimConfig c;  // full-resolution HDL-64E, ideal sensor
  const sim::Simulator s(c, traj.T_w_s, traj.times);
  TempDir tmp;
  sim::WriteOptions o;
  o.calib = traj.calib;
  sim::write_kitti_sequence(s, tmp.path(), "04", o);
  const io::KittiSequence seq(tmp.path(), "04");
  ASSERT_EQ(seq.size(), 4u);
  ASSERT_TRUE(seq.has_ground_truth());
  const auto gt = io::read_poses(poses);
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_LT((seq.ground_truth_camera()[k] - gt[k]).cwiseAbs().maxCoeff(), 1e-6) << k;
    EXPECT_NEAR(seq.times()[k], traj.times[k], 1e-6);
    const auto scan = seq.read_scan(k);
    EXPECT_GT(scan.size(), 60000u) << "frame " << k;
    EXPECT_LT(scan.size(), 128001u);
    EXPECT_FALSE(scan.has_times());
  }
}

TEST(SimSequence, RawMotionDistortedOutputHasPointTimes) {
  sim::PathConfig pc;
  pc.length = 30.0;
  const auto traj = sim::builtin_path(pc);
  auto c = quick_config(1);
  const sim::Simulator s(c, traj.T_w_s, traj.times);
  TempDir tmp;
  sim::WriteOptions o;
  o.calib = traj.calib;
  o.last = 2;
  sim::write_kitti_sequence(s, tmp.path(), "00", o);
  const io::KittiSequence seq(tmp.path(), "00");
  const auto scan = seq.read_scan(1);
  ASSERT_TRUE(scan.has_times());
  EXPECT_EQ(scan.times.size(), scan.size());
  for (float t : scan.times) {
    EXPECT_GE(t, -0.05f);
    EXPECT_LT(t, 0.05f);
  }
}

TEST(SimSequence, SensorTruthListsTheDrawnPerLaserErrorsFromTheLowestRing) {
  sim::PathConfig pc;
  pc.length = 30.0;
  const auto traj = sim::builtin_path(pc);
  const sim::Simulator s(quick_config(3), traj.T_w_s, traj.times);
  TempDir tmp;
  sim::WriteOptions o;
  o.calib = traj.calib;
  o.last = 1;
  sim::write_kitti_sequence(s, tmp.path(), "00", o);
  std::ifstream in(tmp.path() / "sequences/00/sensor_truth.txt");
  std::string header;
  std::getline(in, header);
  ASSERT_EQ(header.rfind("# per laser, ring from the bottom", 0), 0u) << header;
  const auto& table = s.lasers();
  const auto& truth = s.calibration();
  const int L = table.lasers();
  double previous = -1e9;
  int rows = 0;
  for (int ring, r = 0; in >> ring; ++r, ++rows) {
    double elevation_deg, d_elevation, d_azimuth, d_range;
    in >> elevation_deg >> d_elevation >> d_azimuth >> d_range;
    ASSERT_EQ(ring, r);
    EXPECT_GT(elevation_deg, previous) << "ring " << r << ": not lowest first";
    previous = elevation_deg;
    const auto l = static_cast<std::size_t>(L - 1 - r);  // the simulator's table lists the highest first
    EXPECT_NEAR(elevation_deg, table.elevation_rad[l] * 180.0 / std::numbers::pi, 1e-5);
    EXPECT_NEAR(d_elevation, truth.d_elevation_rad[l], 1e-12);
    EXPECT_NEAR(d_range, truth.d_range[l], 1e-12);
    EXPECT_NEAR(d_azimuth, truth.d_azimuth_rad[l], 1e-12);
  }
  EXPECT_EQ(rows, L);
  EXPECT_GT(std::abs(truth.d_range.front()) + std::abs(truth.d_elevation_rad.front()), 0.0) << "the bias is on";
}

TEST(SimSequence, WholeKitti04GroundTruthScoresZeroAgainstItself) {
  DEBIAS_REQUIRE_SHARED_DATA("kitti-gt");
  // All 271 frames at a coarse azimuth resolution: the written poses, read back through the
  // KITTI reader, evaluate to zero error against the original ground truth.
  const fs::path poses = fs::path(DEBIAS_DATA_DIR) / "kitti-gt/poses/04.txt";
  const auto traj = sim::load_kitti_trajectory(poses);
  sim::SimConfig c;
  c.sensor.azimuth_steps = 8;
  const sim::Simulator s(c, traj.T_w_s, traj.times);
  TempDir tmp;
  sim::WriteOptions o;
  o.calib = traj.calib;
  sim::write_kitti_sequence(s, tmp.path(), "04", o);
  const io::KittiSequence seq(tmp.path(), "04");
  ASSERT_EQ(seq.size(), 271u);
  const auto m = eval::evaluate_sequence("04", io::read_poses(poses), seq.ground_truth_camera());
  EXPECT_GT(m.metrics.segments, 40u);
  EXPECT_LT(m.metrics.t_err_pct, 1e-6);
  EXPECT_LT(m.metrics.r_err_deg_per_100m, 1e-6);
}
