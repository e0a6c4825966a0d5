// Real KITTI frames (../shared/data/kitti-snippets): auto thresholds hit the target fraction,
// and results do not depend on repetition or on the thread count.
#include <gtest/gtest.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <cstring>
#include <filesystem>

#include "debias/cloud/extract.hpp"
#include "debias/features/registry.hpp"
#include "debias/io/kitti.hpp"
#include "shared_data.hpp"

namespace {

using namespace debias;
namespace fs = std::filesystem;

const fs::path kSnippets = fs::path(DEBIAS_DATA_DIR) / "kitti-snippets";

std::vector<io::Scan> read_sequence(const std::string& seq) {
  const io::KittiSequence s(kSnippets, seq);
  std::vector<io::Scan> scans;
  for (std::size_t f = 0; f < s.size(); ++f) scans.push_back(s.read_scan(f));
  return scans;
}

void expect_same(const cloud::KeypointCloud& a, const cloud::KeypointCloud& b) {
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(a.ground_points, b.ground_points);
  for (std::size_t i = 0; i < a.size(); ++i) {
    const auto& x = a.points[i];
    const auto& y = b.points[i];
    ASSERT_EQ(x.index, y.index);
    EXPECT_EQ(x.flags, y.flags);
    EXPECT_EQ(std::memcmp(x.normal.data(), y.normal.data(), sizeof(float) * 3), 0);
    EXPECT_EQ(std::memcmp(&x.planarity, &y.planarity, sizeof(float)), 0);
  }
}

class Snippets : public ::testing::TestWithParam<std::string> {};

TEST_P(Snippets, AutoThresholdsHitTheTargetFraction) {
  DEBIAS_REQUIRE_SHARED_DATA("kitti-snippets");
  const auto scans = read_sequence(GetParam());
  ASSERT_EQ(scans.size(), 10U);
  std::vector<io::Scan> sample;
  for (std::size_t f = 0; f < scans.size(); f += 2) sample.push_back(scans[f]);
  cloud::ExtractionConfig config;
  const double target = 0.05;
  config.set_thresholds(cloud::choose_thresholds(sample, target, config));
  std::size_t kept = 0, total = 0, sample_kept = 0, sample_total = 0;
  for (std::size_t f = 0; f < scans.size(); ++f) {
    const auto kp = cloud::extract_keypoints(scans[f], config);
    kept += kp.size();
    total += scans[f].size();
    if (f % 2 == 0) {
      sample_kept += kp.size();
      sample_total += scans[f].size();
    }
    EXPECT_NEAR(static_cast<double>(kp.size()) / static_cast<double>(scans[f].size()), target, 0.02) << "frame " << f;
  }
  EXPECT_NEAR(static_cast<double>(sample_kept) / static_cast<double>(sample_total), target, 0.0005);
  EXPECT_NEAR(static_cast<double>(kept) / static_cast<double>(total), target, 0.005);
}

INSTANTIATE_TEST_SUITE_P(Kitti, Snippets, ::testing::Values("00", "01", "02", "03", "04", "05"));

TEST(SnippetsDeterminism, RepeatAndThreadCountGiveIdenticalKeypointsAndFeatures) {
  DEBIAS_REQUIRE_SHARED_DATA("kitti-snippets");
  const auto scans = read_sequence("00");
  cloud::ExtractionConfig config;
  config.set_thresholds(cloud::choose_thresholds({scans[0], scans[5]}, 0.05, config));
  const auto a = cloud::extract_keypoints(scans[3], config);
  const auto b = cloud::extract_keypoints(scans[3], config);
  expect_same(a, b);
  const auto c = cloud::extract_keypoints_parallel(scans[3], config);
  expect_same(a, c);
  tbb::task_arena one(1);
  cloud::Thresholds t1;
  one.execute([&] { t1 = cloud::choose_thresholds({scans[0], scans[5]}, 0.05, config); });
  EXPECT_EQ(t1.eps_intensity, config.eps_intensity);
  EXPECT_EQ(t1.eps_planarity, config.eps_planarity);
  for (const auto& name : features::feature_registry().names()) {
    EXPECT_EQ(features::compute_feature(name, a), features::compute_feature(name, c)) << name;
  }
}

TEST(SnippetsDeterminism, NestedParallelFramesMatchSerial) {
  DEBIAS_REQUIRE_SHARED_DATA("kitti-snippets");
  // One task per frame, each internally parallel: the thread-local workspaces must not be
  // shared between a waiting frame and one it picks up.
  const auto scans = read_sequence("02");
  cloud::ExtractionConfig config;
  config.set_thresholds(cloud::choose_thresholds({scans[0]}, 0.05, config));
  std::vector<cloud::KeypointCloud> serial, nested(scans.size()), flat(scans.size());
  for (const auto& s : scans) serial.push_back(cloud::extract_keypoints(s, config));
  tbb::parallel_for(std::size_t{0}, scans.size(), [&](std::size_t f) {
    nested[f] = cloud::extract_keypoints_parallel(scans[f], config);
    flat[f] = cloud::extract_keypoints(scans[f], config);
  });
  for (std::size_t f = 0; f < scans.size(); ++f) {
    expect_same(serial[f], nested[f]);
    expect_same(serial[f], flat[f]);
  }
}

TEST(SnippetsStructure, EveryFrameIsSixtyFourRings) {
  DEBIAS_REQUIRE_SHARED_DATA("kitti-snippets");
  for (const std::string seq : {"00", "03"}) {
    const io::KittiSequence s(kSnippets, seq);
    const auto image = cloud::build_range_image(s.read_scan(0));
    EXPECT_TRUE(image.ring_ordered);
    EXPECT_EQ(image.rows, 64) << seq;
  }
}

}  // namespace
