// The input formats beside the KITTI layout: point fields in any layout (PCD, PLY, PointCloud2),
// per-point time units and references, folders of scans, TUM trajectories and association by time.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>

#include "debias/base/error.hpp"
#include "debias/io/kitti.hpp"
#include "debias/io/point_fields.hpp"
#include "debias/io/pointcloud_files.hpp"
#include "debias/io/scan_folder.hpp"
#include "debias/io/tum.hpp"
#include "test_tmpdir.hpp"

using namespace debias;
using namespace debias::io;

namespace {

template <class F>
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

// Points of a double z, a uint8 intensity, float y and x, and a uint32 time in ns, in that order.
struct Packed {
  double z;
  std::uint8_t intensity;
  float y, x;
  std::uint32_t t;
};

CloudLayout packed_layout(std::uint32_t n) {
  CloudLayout l;
  l.fields = {{"z", 0, 8, 1}, {"intensity", 8, 2, 1}, {"y", 12, 7, 1}, {"x", 16, 7, 1}, {"t", 20, 6, 1}};
  l.width = n;
  l.height = 1;
  l.point_step = sizeof(Packed);
  l.row_step = n * l.point_step;
  return l;
}

std::vector<std::uint8_t> bytes_of(const std::vector<Packed>& pts) {
  std::vector<std::uint8_t> out(pts.size() * sizeof(Packed));
  std::memcpy(out.data(), pts.data(), out.size());
  return out;
}

}  // namespace

TEST(PointFields, AnyOrderAndTypeGivesTheSamePoints) {
  const std::vector<Packed> pts = {{3.5, 200, 2.25F, 1.0F, 0}, {-1.0, 7, 0.5F, -4.0F, 50'000'000}};
  const auto data = bytes_of(pts);
  const DecodedCloud c = decode_cloud(packed_layout(2), data.data(), data.size(), "test cloud", {});
  ASSERT_EQ(c.scan.size(), 2U);
  EXPECT_EQ(c.scan.points[0].x, 1.0F);
  EXPECT_EQ(c.scan.points[0].y, 2.25F);
  EXPECT_EQ(c.scan.points[0].z, 3.5F);
  EXPECT_EQ(c.scan.points[0].reflectance, 200.0F);
  EXPECT_EQ(c.time_field, "t");
  ASSERT_EQ(c.raw_times.size(), 2U);
  EXPECT_EQ(c.raw_times[1], 50'000'000.0);
  PointTimeOptions off;
  off.enabled = false;
  EXPECT_TRUE(decode_cloud(packed_layout(2), data.data(), data.size(), "test cloud", off).raw_times.empty());
}

TEST(PointFields, MissingAxisOverlongFieldAndShortDataNameTheSource) {
  const auto data = bytes_of({{1, 1, 1, 1, 0}});
  CloudLayout l = packed_layout(1);
  l.fields.erase(l.fields.begin());  // no z
  expect_input_error([&] { decode_cloud(l, data.data(), data.size(), "scan 'a.pcd'", {}); },
                     {"scan 'a.pcd'", "no 'z' field", "found: intensity y x t"});
  l = packed_layout(1);
  l.fields[0].offset = 20;  // a double at 20 of a 24-byte point
  expect_input_error([&] { decode_cloud(l, data.data(), data.size(), "scan 'b.pcd'", {}); },
                     {"scan 'b.pcd'", "'z'", "reaches past"});
  l = packed_layout(2);
  expect_input_error([&] { decode_cloud(l, data.data(), data.size(), "scan 'c.pcd'", {}); },
                     {"scan 'c.pcd'", "do not fit"});
  l = packed_layout(1);
  l.big_endian = true;
  expect_input_error([&] { decode_cloud(l, data.data(), data.size(), "scan 'd'", {}); }, {"big-endian"});
}

TEST(PointFields, TimeUnitAndReferenceAreInferredAndChecked) {
  // Nanoseconds from the sweep's start (Ouster's offset_time): one 0.1 s sweep.
  std::vector<Packed> pts;
  for (std::uint32_t k = 0; k < 100; ++k) pts.push_back({1, 1, 1, 1, k * 1'000'000});
  auto data = bytes_of(pts);
  DecodedCloud c = decode_cloud(packed_layout(100), data.data(), data.size(), "scan", {});
  const PointTimeOptions r = resolve_point_times({}, c, 0.1, "scan");
  EXPECT_EQ(r.unit, TimeUnit::kNanoseconds);
  EXPECT_EQ(r.reference, TimeReference::kSweepStart);
  EXPECT_DOUBLE_EQ(r.shift, 0.05);
  convert_point_times(c, r, "scan");
  ASSERT_EQ(c.scan.times.size(), 100U);
  EXPECT_FLOAT_EQ(c.scan.times.front(), -0.05F);
  EXPECT_FLOAT_EQ(c.scan.times.back(), 0.049F);
  // Stated in seconds, the same numbers span 99e6 s: not one sweep.
  PointTimeOptions seconds;
  seconds.unit = TimeUnit::kSeconds;
  expect_input_error([&] { resolve_point_times(seconds, c, 0.1, "scan 'x.pcd'"); },
                     {"scan 'x.pcd'", "field 't'", "more than one sweep"});
  // A later scan with a time far outside the sweep names its point.
  pts[7].t = 900'000'000;
  data = bytes_of(pts);
  DecodedCloud later = decode_cloud(packed_layout(100), data.data(), data.size(), "scan", {});
  expect_input_error([&] { convert_point_times(later, r, "scan 'y.pcd'"); },
                     {"scan 'y.pcd' point 7", "outside one sweep"});
  // Times that are all equal carry nothing: the scan is taken as deskewed.
  for (auto& p : pts) p.t = 5;
  data = bytes_of(pts);
  DecodedCloud flat = decode_cloud(packed_layout(100), data.data(), data.size(), "scan", {});
  convert_point_times(flat, r, "scan");
  EXPECT_TRUE(flat.scan.times.empty());
}

TEST(PointCloudFiles, AsciiPlyWithReflectanceAndTimesInAnyOrder) {
  TempDir tmp;
  const fs::path ply = tmp.path() / "scan.ply";
  write_text(ply,
             "ply\nformat ascii 1.0\nelement vertex 3\nproperty float time\nproperty float z\nproperty float x\n"
             "property double y\nproperty float reflectance\nend_header\n"
             "-0.05 3 1 2 0.5\n0 6 4 5 0.25\n0.049 9 7 8 1\n");
  const DecodedCloud c = read_point_cloud_fields(ply, {});
  ASSERT_EQ(c.scan.size(), 3U);
  EXPECT_EQ(c.scan.points[1].x, 4.0F);
  EXPECT_EQ(c.scan.points[1].y, 5.0F);
  EXPECT_EQ(c.scan.points[1].z, 6.0F);
  EXPECT_EQ(c.scan.points[1].reflectance, 0.25F);
  EXPECT_EQ(c.time_field, "time");
  EXPECT_NEAR(c.raw_times[0], -0.05, 1e-8);
  const PointTimeOptions r = resolve_point_times({}, c, 0.1, "scan");
  EXPECT_EQ(r.unit, TimeUnit::kSeconds);
  EXPECT_EQ(r.reference, TimeReference::kStamp);  // negative times: already from the mid-sweep stamp
  EXPECT_EQ(r.shift, 0.0);
  const fs::path pcd = tmp.path() / "noz.pcd";
  write_text(pcd,
             "VERSION 0.7\nFIELDS x y intensity\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\n"
             "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\nDATA ascii\n1 2 3\n");
  expect_input_error([&] { read_point_cloud_file(pcd); }, {"noz.pcd", "no 'z' field", "found: x y intensity"});
}

TEST(ScanFolder, OrdersByNumberOrTimesFileAndRejectsMixedFormats) {
  TempDir tmp;
  const fs::path dir = tmp.path() / "scans";
  Scan s;
  s.points = {{1, 2, 3, 0.5F}};
  for (const char* n : {"2.bin", "10.bin", "1.bin"}) write_velodyne_bin(dir / n, s);
  ScanFolderOptions o;
  o.scans = dir;
  const ScanFolder by_number("a", o);
  ASSERT_EQ(by_number.size(), 3U);
  EXPECT_EQ(by_number.scan_path(1).filename(), "2.bin");
  EXPECT_EQ(by_number.scan_path(2).filename(), "10.bin");
  EXPECT_NEAR(by_number.times()[2], 0.2, 1e-12);
  // "name time" lines order the frames by time.
  write_text(tmp.path() / "times.txt", "10.bin 5.0\n1.bin 5.2\n2.bin 5.1\n");
  o.times = tmp.path() / "times.txt";
  const ScanFolder by_time("a", o);
  EXPECT_EQ(by_time.scan_path(0).filename(), "10.bin");
  EXPECT_EQ(by_time.scan_path(1).filename(), "2.bin");
  EXPECT_DOUBLE_EQ(by_time.times()[2], 5.2);
  write_text(tmp.path() / "times.txt", "0.0\n0.1\n");
  expect_input_error([&] { ScanFolder("a", o); }, {"times.txt", "2 times for 3 scans"});
  write_text(tmp.path() / "times.txt", "10.bin 5.0\n3.bin 5.2\n");
  expect_input_error([&] { ScanFolder("a", o); }, {"times.txt", "line 2", "no scan '3.bin'"});
  o.times.reset();
  write_pcd(dir / "4.pcd", s);
  expect_input_error([&] { ScanFolder("a", o); }, {"mixes scan formats", "3 .bin", "1 .pcd"});
  o.scans = tmp.path() / "none";
  expect_input_error([&] { ScanFolder("a", o); }, {"sequence a", "none", "does not exist"});
}

TEST(Tum, RoundTripDetectAndLineErrors) {
  TempDir tmp;
  const fs::path f = tmp.path() / "t.tum";
  geometry::Trajectory poses = {
      geometry::Mat4::Identity(),
      geometry::make_pose(geometry::so3_exp(geometry::Vec3(0.1, -0.2, 0.3)), geometry::Vec3(1, 2, 3))};
  write_tum(f, {10.0, 10.1}, poses);
  EXPECT_EQ(detect_pose_format(f), PoseFormat::kTum);
  const StampedTrajectory back = read_tum(f);
  ASSERT_EQ(back.poses.size(), 2U);
  EXPECT_DOUBLE_EQ(back.times[1], 10.1);
  EXPECT_LT((back.poses[1] - poses[1]).cwiseAbs().maxCoeff(), 1e-14);
  write_poses(tmp.path() / "k.txt", poses);
  EXPECT_EQ(detect_pose_format(tmp.path() / "k.txt"), PoseFormat::kKitti);
  write_text(f, "# header\n1.0 0 0 0 0 0 0 1\n1.1 0 0 0 0 0 1\n");
  expect_input_error([&] { read_tum(f); }, {"t.tum", "line 3", "expected 8 numbers"});
  write_text(f, "1.0 0 0 0 0 0 0 1\n1.0 0 0 0 0 0 0 1\n");
  expect_input_error([&] { read_tum(f); }, {"line 2", "does not increase"});
  write_text(f, "1.0 0 0 0 0 0 0 2\n");
  expect_input_error([&] { read_tum(f); }, {"line 1", "norm 2"});
  write_text(f, "1 2 3\n");
  expect_input_error([&] { detect_pose_format(f); }, {"t.tum", "line 1", "neither KITTI"});
}

TEST(Tum, AssociationAndInterpolationByTime) {
  const std::vector<long> m = associate_by_time({0.0, 0.1, 0.2, 0.3}, {-0.5, 0.099, 0.21, 0.35}, 0.011);
  EXPECT_EQ(m, (std::vector<long>{-1, 1, 2, -1}));
  StampedTrajectory gt;
  gt.times = {1.0, 2.0, 4.0};
  for (double x : {0.0, 1.0, 3.0}) gt.poses.push_back(geometry::make_pose(geometry::Mat3::Identity(), {x, 0, 0}));
  const auto at = poses_at_times(gt, {1.0, 1.5, 2.0}, 1.5, "gt");
  EXPECT_DOUBLE_EQ(at[0](0, 3), 0.0);
  EXPECT_NEAR(at[1](0, 3), 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(at[2](0, 3), 1.0);
  expect_input_error(
      [&] {
        poses_at_times(gt, {1.0, 4.5}, 1.5, "pose file 'g.tum'");
      },
      {"pose file 'g.tum' frame 1", "outside the ground truth"});
  expect_input_error([&] { poses_at_times(gt, {3.0}, 1.5, "gt"); }, {"frame 0", "gap"});
}
