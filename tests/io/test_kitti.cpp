#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>

#include "debias/base/error.hpp"
#include "debias/io/kitti.hpp"
#include "debias/io/pointcloud_files.hpp"
#include "shared_data.hpp"
#include "test_tmpdir.hpp"

using namespace debias;
using namespace debias::io;

namespace {
const fs::path kSnippets = fs::path(DEBIAS_DATA_DIR) / "kitti-snippets";

// Expects `f` to throw InputError whose message contains every fragment.
template <typename F>
void expect_input_error(F&& f, std::initializer_list<std::string> fragments) {
  try {
    f();
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    for (const auto& frag : fragments) EXPECT_NE(std::string(e.what()).find(frag), std::string::npos) << e.what();
  }
}

void write_text(const fs::path& p, const std::string& s) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << s;
}

// A copy of one real snippet sequence that a test may damage.
fs::path copy_sequence(const fs::path& root, const std::string& seq) {
  fs::create_directories(root / "sequences");
  fs::create_directories(root / "poses");
  fs::copy(kSnippets / "sequences" / seq, root / "sequences" / seq, fs::copy_options::recursive);
  fs::copy(kSnippets / "poses" / (seq + ".txt"), root / "poses" / (seq + ".txt"));
  return root;
}
}  // namespace

TEST(Kitti, ReadsRealSnippets) {
  DEBIAS_REQUIRE_SHARED_DATA("kitti-snippets");
  for (const std::string seq : {"00", "01", "02", "03", "04", "05"}) {
    KittiSequence s(kSnippets, seq);
    EXPECT_EQ(s.size(), 10U);
    EXPECT_TRUE(s.has_ground_truth());
    EXPECT_TRUE(s.calib().has_Tr);
    const Scan scan = s.read_scan(0);
    EXPECT_GT(scan.size(), 100000U);
    EXPECT_LT(scan.size(), 140000U);
    EXPECT_FALSE(scan.has_times());
    // The first ground-truth pose is the identity in both frames.
    EXPECT_NEAR((s.ground_truth_velodyne()[0] - Mat4::Identity()).norm(), 0.0, 1e-6);
  }
}

TEST(Kitti, RoundTripsScansPosesCalibAndTimes) {
  DEBIAS_REQUIRE_SHARED_DATA("kitti-snippets");
  TempDir tmp;
  KittiSequence s(kSnippets, "04");
  const Scan scan = s.read_scan(3);
  write_velodyne_bin(tmp.path() / "a.bin", scan);
  const Scan back = read_velodyne_bin(tmp.path() / "a.bin");
  ASSERT_EQ(back.size(), scan.size());
  EXPECT_EQ(0, std::memcmp(back.points.data(), scan.points.data(), scan.size() * sizeof(PointXYZI)));

  write_poses(tmp.path() / "p.txt", s.ground_truth_camera());
  const Trajectory poses = read_poses(tmp.path() / "p.txt");
  ASSERT_EQ(poses.size(), s.ground_truth_camera().size());
  for (std::size_t i = 0; i < poses.size(); ++i) EXPECT_EQ(poses[i], s.ground_truth_camera()[i]);

  write_calib(tmp.path() / "calib.txt", s.calib());
  const Calibration c = read_calib(tmp.path() / "calib.txt");
  EXPECT_NEAR((c.Tr - s.calib().Tr).norm(), 0.0, 1e-11);
  EXPECT_EQ(c.projections.size(), 4U);

  write_times(tmp.path() / "times.txt", s.times());
  const auto t = read_times(tmp.path() / "times.txt");
  ASSERT_EQ(t.size(), s.times().size());
  for (std::size_t i = 0; i < t.size(); ++i) EXPECT_NEAR(t[i], s.times()[i], 1e-6);
}

TEST(Kitti, CameraVelodyneConversionIsInvertible) {
  DEBIAS_REQUIRE_SHARED_DATA("kitti-snippets");
  KittiSequence s(kSnippets, "02");
  const Trajectory back = velodyne_to_camera(s.ground_truth_velodyne(), s.calib().Tr);
  for (std::size_t i = 0; i < back.size(); ++i) EXPECT_NEAR((back[i] - s.ground_truth_camera()[i]).norm(), 0.0, 1e-9);
  // Velodyne frame: the car drives along +x (forward), not along camera +z.
  const geometry::Vec3 t = s.ground_truth_velodyne().back().topRightCorner<3, 1>();
  EXPECT_GT(std::abs(t.x()), std::abs(t.z()));
}

TEST(Kitti, TruncatedScanNamesFileAndSize) {
  TempDir tmp;
  const fs::path p = tmp.path() / "bad.bin";
  std::ofstream(p, std::ios::binary).write("0123456789012345678", 19);
  expect_input_error([&] { read_velodyne_bin(p); }, {"bad.bin", "19 bytes", "multiple of 16"});
}

TEST(Kitti, NonFinitePointsAreDroppedAndCounted) {
  TempDir tmp;
  Scan scan;
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  scan.points = {{1, 2, 3, 0.5F}, {nan, 0, 0, 0}, {0, inf, 0, 0}, {4, 5, 6, 0.1F}};
  write_velodyne_bin(tmp.path() / "n.bin", scan);
  const Scan back = read_velodyne_bin(tmp.path() / "n.bin");
  EXPECT_EQ(back.size(), 2U);
  EXPECT_EQ(back.dropped_nonfinite, 2U);
}

TEST(Kitti, BadPoseLineNamesFileAndLine) {
  TempDir tmp;
  write_text(tmp.path() / "p.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0 0 1 0 0 0 0 1\n");
  expect_input_error([&] { read_poses(tmp.path() / "p.txt"); }, {"p.txt", "line 2", "12 numbers"});
  write_text(tmp.path() / "q.txt", "1 0 0 0 0 1 0 0 0 0 1 x\n");
  expect_input_error([&] { read_poses(tmp.path() / "q.txt"); }, {"q.txt", "line 1"});
}

TEST(Kitti, MissingAndExtraPoseLines) {
  DEBIAS_REQUIRE_SHARED_DATA("kitti-snippets");
  TempDir tmp;
  copy_sequence(tmp.path(), "01");
  const fs::path poses = tmp.path() / "poses" / "01.txt";
  std::vector<std::string> lines;
  {
    std::ifstream in(poses);
    for (std::string l; std::getline(in, l);) lines.push_back(l);
  }
  {
    std::ofstream out(poses);
    for (std::size_t i = 0; i + 1 < lines.size(); ++i) out << lines[i] << "\n";
  }
  expect_input_error([&] { KittiSequence(tmp.path(), "01"); }, {"01.txt", "9 poses for 10 scans", "missing"});
  {
    std::ofstream out(poses);
    for (const auto& l : lines) out << l << "\n";
    out << lines.back() << "\n";
  }
  expect_input_error([&] { KittiSequence(tmp.path(), "01"); }, {"11 poses for 10 scans", "extra"});
}

TEST(Kitti, CalibrationWithoutTrIsAnErrorUnlessSupplied) {
  DEBIAS_REQUIRE_SHARED_DATA("kitti-snippets");
  TempDir tmp;
  copy_sequence(tmp.path(), "03");
  const fs::path calib = tmp.path() / "sequences" / "03" / "calib.txt";
  std::vector<std::string> keep;
  {
    std::ifstream in(calib);
    for (std::string l; std::getline(in, l);)
      if (l.rfind("Tr", 0) != 0) keep.push_back(l);
  }
  {
    std::ofstream out(calib);
    for (const auto& l : keep) out << l << "\n";
  }
  expect_input_error([&] { KittiSequence(tmp.path(), "03"); }, {"calib.txt", "no 'Tr'"});
  EXPECT_NO_THROW(KittiSequence(tmp.path(), "03", Mat4::Identity()));
  fs::remove(calib);
  expect_input_error([&] { KittiSequence(tmp.path(), "03"); }, {"no calibration", "calib.txt"});
}

TEST(Kitti, NonIncreasingTimesAndMissingSequence) {
  TempDir tmp;
  write_text(tmp.path() / "times.txt", "0.0\n0.1\n0.1\n");
  expect_input_error([&] { read_times(tmp.path() / "times.txt"); }, {"times.txt", "line 3", "does not increase"});
  expect_input_error([&] { KittiSequence(tmp.path(), "42"); }, {"sequences/42", "does not exist"});
}

TEST(Kitti, PosesMustHoldRotations) {
  DEBIAS_REQUIRE_SHARED_DATA("kitti-gt/poses");
  TempDir tmp;
  // Every real ground truth, printed with 7 digits, passes.
  for (const auto& e : fs::directory_iterator(fs::path(DEBIAS_DATA_DIR) / "kitti-gt" / "poses")) {
    EXPECT_NO_THROW(read_poses(e.path())) << e.path();
  }
  write_text(tmp.path() / "scaled.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n1.5 0 0 0 0 1.5 0 0 0 0 1.5 2\n");
  expect_input_error([&] { read_poses(tmp.path() / "scaled.txt"); }, {"scaled.txt", "line 2", "not orthonormal"});
  write_text(tmp.path() / "mirror.txt", "1 0 0 0 0 1 0 0 0 0 -1 0\n");
  expect_input_error([&] { read_poses(tmp.path() / "mirror.txt"); }, {"mirror.txt", "line 1", "reflection"});
}

TEST(Kitti, CalibrationTrMustBeFiniteAndInvertible) {
  DEBIAS_REQUIRE_SHARED_DATA("kitti-snippets");
  TempDir tmp;
  const std::string p0 = "P0: 1 0 0 0 0 1 0 0 0 0 1 0\n";
  write_text(tmp.path() / "nan.txt", p0 + "Tr: nan 0 0 0 0 1 0 0 0 0 1 0\n");
  expect_input_error([&] { read_calib(tmp.path() / "nan.txt"); }, {"nan.txt", "line 2", "'Tr'", "non-finite"});
  write_text(tmp.path() / "zero.txt", p0 + "Tr: 0 0 0 0 0 0 0 0 0 0 0 0\n");
  expect_input_error([&] { read_calib(tmp.path() / "zero.txt"); }, {"zero.txt", "singular"});
  write_text(tmp.path() / "inf.txt", "P0: inf 0 0 0 0 1 0 0 0 0 1 0\nTr: 1 0 0 0 0 1 0 0 0 0 1 0\n");
  expect_input_error([&] { read_calib(tmp.path() / "inf.txt"); }, {"inf.txt", "line 1", "'P0'"});
  expect_input_error([&] { check_Tr(Mat4::Zero(), "job x"); }, {"job x", "singular"});
  EXPECT_NO_THROW(read_calib(kSnippets / "sequences" / "00" / "calib.txt"));
}

TEST(Kitti, WithoutTimesAMissingScanKeepsItsTimeSlot) {
  DEBIAS_REQUIRE_SHARED_DATA("kitti-snippets");
  TempDir tmp;
  copy_sequence(tmp.path(), "02");
  const fs::path seq = tmp.path() / "sequences" / "02";
  fs::remove(seq / "times.txt");
  fs::remove(tmp.path() / "poses" / "02.txt");
  fs::remove(seq / "velodyne" / "000003.bin");
  const KittiSequence s(tmp.path(), "02");
  ASSERT_EQ(s.size(), 9U);
  EXPECT_NEAR(s.times()[2], 0.2, 1e-12);
  EXPECT_NEAR(s.times()[3], 0.4, 1e-12);  // 000004.bin
  // With ground truth the count differs, and the error says which scan is missing.
  fs::copy(kSnippets / "poses" / "02.txt", tmp.path() / "poses" / "02.txt");
  expect_input_error([&] { KittiSequence(tmp.path(), "02"); }, {"10 poses for 9 scans", "000002 .. 000004"});
}

TEST(PointCloudFiles, ReadsPcdAndPlyOfTheGicpPair) {
  DEBIAS_REQUIRE_SHARED_DATA("gicp-pair");
  const fs::path dir = fs::path(DEBIAS_DATA_DIR) / "gicp-pair";
  const Scan pcd = read_point_cloud_file(dir / "fast_gicp_251370668.pcd");
  const Scan ply = read_point_cloud_file(dir / "small_gicp_target.ply");
  EXPECT_GT(pcd.size(), 10000U);
  EXPECT_GT(ply.size(), 10000U);
  TempDir tmp;
  write_pcd(tmp.path() / "rt.pcd", pcd);
  const Scan back = read_point_cloud_file(tmp.path() / "rt.pcd");
  ASSERT_EQ(back.size(), pcd.size());
  EXPECT_EQ(back.points[100].x, pcd.points[100].x);
  expect_input_error([&] { read_point_cloud_file(dir / "nope.pcd"); }, {"nope.pcd", "does not exist"});
}

TEST(Kitti, PointTimesOutsideOneSweepNameFileAndPoint) {
  TempDir tmp;
  const fs::path path = tmp.path() / "000000.bin";
  write_point_times(path, {-0.05f, 0.0f, 0.049f});
  EXPECT_EQ(read_point_times(path, 3).size(), 3u);
  for (const float bad : {0.3f, -1.7e9f, std::numeric_limits<float>::quiet_NaN()}) {
    write_point_times(path, {0.0f, bad, 0.01f});
    expect_input_error([&] { (void)read_point_times(path, 3); }, {"000000.bin", "point 1", "outside one sweep"});
  }
}
