// Ground samples (ExtractionConfig::ground_samples): extra to the paper's keypoints, which they
// leave untouched, spread over the ground, upward normals, and off by default.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>

#include "debias/cloud/extract.hpp"
#include "debias/features/registry.hpp"
#include "debias/io/kitti.hpp"
#include "shared_data.hpp"
#include "synthetic_scan.hpp"

namespace {

using namespace debias;

cloud::ExtractionConfig scene_config() {
  cloud::ExtractionConfig c;
  c.eps_intensity = 1e9;  // nothing bright
  c.eps_planarity = 50.0;
  return c;
}

TEST(GroundSamples, OffByDefault) {
  EXPECT_EQ(cloud::ExtractionConfig{}.ground_samples.count, 0);
  const auto s = test::make_scene();
  const auto kp = cloud::extract_keypoints(s.scan, scene_config());
  for (const auto& k : kp.points) EXPECT_TRUE(k.paper());
}

TEST(GroundSamples, AppendedAfterTheUnchangedPaperKeypoints) {
  const auto s = test::make_scene();
  auto config = scene_config();
  const auto paper = cloud::extract_keypoints(s.scan, config);
  config.ground_samples.count = 400;
  const auto both = cloud::extract_keypoints(s.scan, config);
  ASSERT_GT(both.size(), paper.size());
  for (std::size_t i = 0; i < paper.size(); ++i) {
    const auto& a = paper.points[i];
    const auto& b = both.points[i];
    ASSERT_EQ(a.index, b.index);
    EXPECT_EQ(a.flags, b.flags);
    EXPECT_EQ(std::memcmp(a.normal.data(), b.normal.data(), sizeof(float) * 3), 0);
  }
  const auto added = both.size() - paper.size();
  EXPECT_LE(added, 400U);
  EXPECT_GE(added, 150U);  // the wall 12 m ahead hides the ground behind it
  std::uint32_t last = 0;
  std::size_t on_ground = 0, upward = 0;
  for (std::size_t i = paper.size(); i < both.size(); ++i) {
    const auto& k = both.points[i];
    EXPECT_FALSE(k.paper());
    EXPECT_TRUE(k.planar());
    EXPECT_TRUE(k.ground());
    on_ground += s.surface[k.index] == test::Surface::kGround ? 1 : 0;
    upward += k.normal.z() > 0.99F ? 1 : 0;  // the true normal is +z, toward the sensor
    EXPECT_GE(k.index, last);                // scan order
    last = k.index;
  }
  // A few sit at the foot of the wall, their neighbourhoods half on it.
  EXPECT_GE(on_ground, added * 95 / 100);
  EXPECT_GE(upward, added * 90 / 100);
  // paper_keypoints() gives back exactly the cloud without samples, and so the same features.
  const auto stripped = cloud::paper_keypoints(both);
  ASSERT_EQ(stripped.size(), paper.size());
  for (const char* f : {"normals3", "azimuth16"}) {
    EXPECT_EQ(features::compute_feature(f, stripped), features::compute_feature(f, paper)) << f;
  }
}

TEST(GroundSamples, SpreadEvenlyInsteadOfNearTheSensor) {
  // Half of the scan's ground returns lie within about 6 m; the samples are spread over the
  // whole ground disc in x-y, so well over half of them are farther than that.
  test::SceneOptions o;
  o.wall_x = 200.0F;  // no wall
  const auto s = test::make_scene(o);
  auto config = scene_config();
  config.ground_samples.count = 300;
  config.ground_samples.max_range = 30.0F;
  const auto kp = cloud::extract_keypoints(s.scan, config);
  std::size_t samples = 0, far = 0;
  for (const auto& k : kp.points) {
    if (k.paper()) continue;
    ++samples;
    EXPECT_LT(k.position.head<2>().norm(), 30.0F);
    far += k.position.head<2>().norm() > 10.0F ? 1 : 0;
  }
  ASSERT_GT(samples, 100U);
  EXPECT_GT(static_cast<double>(far) / static_cast<double>(samples), 0.5);
}

TEST(GroundSamples, SerialAndParallelAgree) {
  const auto s = test::make_scene();
  auto config = scene_config();
  config.ground_samples.count = 300;
  const auto a = cloud::extract_keypoints(s.scan, config);
  const auto b = cloud::extract_keypoints_parallel(s.scan, config);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a.points[i].index, b.points[i].index);
}

TEST(GroundSamples, ThresholdsIgnoreThem) {
  const auto s = test::make_scene();
  auto config = scene_config();
  const auto t0 = cloud::choose_thresholds({s.scan}, 0.05, config);
  config.ground_samples.count = 500;
  const auto t1 = cloud::choose_thresholds({s.scan}, 0.05, config);
  EXPECT_EQ(t0.eps_intensity, t1.eps_intensity);
  EXPECT_EQ(t0.eps_planarity, t1.eps_planarity);
}

TEST(GroundSamples, MostRealSamplesGetAPlanarNormal) {
  DEBIAS_REQUIRE_SHARED_DATA("kitti-snippets");
  // A real road (KITTI snippet 02): the samples reach 50 m, where the rings are metres apart;
  // their wider neighbour distance still gives most of them a normal that passes eps_p, most facing up.
  const io::KittiSequence seq(std::filesystem::path(DEBIAS_DATA_DIR) / "kitti-snippets", "02");
  std::vector<io::Scan> scans;
  for (std::size_t f = 0; f < seq.size(); f += 3) scans.push_back(seq.read_scan(f));
  cloud::ExtractionConfig config;
  config.set_thresholds(cloud::choose_thresholds(scans, 0.05, config));
  config.ground_samples.count = 1000;
  const auto kp = cloud::extract_keypoints(scans[0], config);
  std::size_t samples = 0, upward = 0;
  for (const auto& k : kp.points) {
    if (k.paper()) continue;
    ++samples;
    upward += k.normal.z() > 0.9F ? 1 : 0;
  }
  EXPECT_GT(samples, 600U);             // 715 when written; 345 with the default 1 m neighbour distance
  EXPECT_GT(upward, samples * 8 / 10);  // 88 %: curbs and verges are ground too
}

}  // namespace
