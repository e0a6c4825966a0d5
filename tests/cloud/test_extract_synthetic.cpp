// Range image, ground and keypoints on a simulated 64-ring sweep whose truth is known.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <random>

#include "cloud/synthetic_scan.hpp"
#include "debias/base/error.hpp"
#include "debias/cloud/extract.hpp"

namespace {

using namespace debias;
using test::Surface;

TEST(RangeImage, FindsTheRingsOfAKittiOrderedScan) {
  const auto s = test::make_scene();
  const auto image = cloud::build_range_image(s.scan);
  EXPECT_TRUE(image.ring_ordered);
  EXPECT_EQ(image.rows, 64);
  // Row 0 is the top ring: points of row 0 are above those of row 63 in elevation.
  EXPECT_EQ(image.row.front(), 0);
  EXPECT_EQ(image.row.back(), 63);
}

TEST(RangeImage, FindsRingsThatStartBehindAndTurnClockwise) {
  test::SceneOptions o;
  o.clockwise_from_back = true;
  o.back_wall_x = -15.0F;  // rings above the horizon need returns behind to show their wrap
  const auto s = test::make_scene(o);
  const auto image = cloud::build_range_image(s.scan);
  EXPECT_TRUE(image.ring_ordered);
  EXPECT_EQ(image.rows, 64);
  EXPECT_EQ(image.row.front(), 0);
  EXPECT_EQ(image.row.back(), 63);
}

TEST(RangeImage, FallsBackToElevationBinsWhenShuffled) {
  auto s = test::make_scene();
  std::mt19937 rng(3);
  std::shuffle(s.scan.points.begin(), s.scan.points.end(), rng);
  const auto image = cloud::build_range_image(s.scan);
  EXPECT_FALSE(image.ring_ordered);
  EXPECT_EQ(image.rows, 64);
}

double ground_accuracy(const test::SyntheticScan& s, const std::vector<std::uint8_t>& ground) {
  std::size_t right = 0, counted = 0;
  for (std::size_t i = 0; i < ground.size(); ++i) {
    const auto& p = s.scan.points[i];
    // Wall and pole returns within 15 cm of the floor are ambiguous by construction.
    if (s.surface[i] != Surface::kGround && p.z < -1.73F + 0.15F + 0.2F * std::max(0.0F, p.x)) continue;
    ++counted;
    right += (ground[i] != 0U) == (s.surface[i] == Surface::kGround) ? 1 : 0;
  }
  return static_cast<double>(right) / static_cast<double>(counted);
}

TEST(Ground, SeparatesFloorFromWallAndPole) {
  const auto s = test::make_scene();
  const auto image = cloud::build_range_image(s.scan);
  EXPECT_GT(ground_accuracy(s, cloud::segment_ground(s.scan, image)), 0.995);
}

TEST(Ground, FollowsARampThatAGlobalPlaneWouldMiss) {
  test::SceneOptions o;
  o.ground_slope = 0.08F;  // 8 % climb ahead: 2.4 m higher at 30 m
  o.wall_x = 40.0F;
  const auto s = test::make_scene(o);
  const auto image = cloud::build_range_image(s.scan);
  const auto ground = cloud::segment_ground(s.scan, image);
  std::size_t far_ground = 0, far_found = 0;
  for (std::size_t i = 0; i < ground.size(); ++i) {
    if (s.surface[i] == Surface::kGround && s.scan.points[i].x > 20.0F) {
      ++far_ground;
      far_found += ground[i];
    }
  }
  ASSERT_GT(far_ground, 100U);
  EXPECT_GT(static_cast<double>(far_found) / static_cast<double>(far_ground), 0.98);
}

cloud::ExtractionConfig config(double eps_i, double eps_p) {
  cloud::ExtractionConfig c;
  c.eps_intensity = eps_i;
  c.eps_planarity = eps_p;
  return c;
}

TEST(Extract, WallAndGroundNormalsAreTheTruth) {
  const auto s = test::make_scene();
  for (const auto search : {cloud::NeighbourSearch::kRangeImage, cloud::NeighbourSearch::kKdTree}) {
    auto c = config(1e9, 50.0);
    c.search = search;
    const auto kp = cloud::extract_keypoints(s.scan, c);
    ASSERT_GT(kp.size(), 1000U);
    std::size_t wall = 0, wall_ok = 0;
    for (const auto& k : kp.points) {
      EXPECT_FALSE(k.ground());  // no intensity rule here, so ground is never kept
      EXPECT_TRUE(k.planar());
      EXPECT_NEAR(k.normal.norm(), 1.0F, 1e-5F);
      if (s.surface[k.index] == Surface::kWall) {
        ++wall;
        wall_ok += k.normal.dot(s.normal[k.index]) > 0.999F ? 1 : 0;
      }
    }
    EXPECT_GT(wall, 1000U);
    EXPECT_GT(static_cast<double>(wall_ok) / static_cast<double>(wall), 0.98) << "search " << static_cast<int>(search);
  }
}

TEST(Extract, PoleNormalsAreRadial) {
  const auto s = test::make_scene();
  const auto g = cloud::compute_geometry(s.scan, config(-1.0, 1e9));  // eps_I < 0: every point gets a normal
  std::size_t pole = 0, ok = 0;
  for (std::size_t i = 0; i < s.scan.size(); ++i) {
    if (s.surface[i] != Surface::kPole || !g.local[i].valid) continue;
    ++pole;
    ok += g.local[i].normal.dot(s.normal[i]) > 0.99F ? 1 : 0;
  }
  ASSERT_GT(pole, 200U);
  // The outer columns of the silhouette mix in returns from behind (~2 of ~35 columns a side).
  EXPECT_GT(static_cast<double>(ok) / static_cast<double>(pole), 0.9);
}

TEST(Extract, SelectionRuleAndFlags) {
  test::SceneOptions o;
  o.max_range = 20.0F;  // 0.3 r^2 stays below the bright strip's 0.95 * 12^2
  const auto s = test::make_scene(o);
  const double eps_i = 0.9 * 0.95 * 12.0 * 12.0;  // the bright wall strip at ~12 m passes, nothing else
  const auto c = config(eps_i, 1e9);
  const auto kp = cloud::extract_keypoints(s.scan, c);
  ASSERT_FALSE(kp.empty());
  EXPECT_EQ(kp.input_points, s.scan.size());
  for (const auto& k : kp.points) {
    EXPECT_TRUE(k.intensity());
    EXPECT_GT(k.normalized_intensity, eps_i);
    EXPECT_EQ(s.surface[k.index], Surface::kWall);
    EXPECT_LT(std::fabs(k.position.y()), 0.5F);
    const auto& p = s.scan.points[k.index];
    EXPECT_FLOAT_EQ(k.normalized_intensity, p.reflectance * (p.x * p.x + p.y * p.y + p.z * p.z));
  }
  // Keypoints come in scan order.
  EXPECT_TRUE(std::is_sorted(kp.points.begin(), kp.points.end(), [](auto& a, auto& b) { return a.index < b.index; }));
}

TEST(Extract, TimesAreCarried) {
  auto s = test::make_scene();
  s.scan.times.resize(s.scan.size());
  for (std::size_t i = 0; i < s.scan.size(); ++i)
    s.scan.times[i] = 0.1F * static_cast<float>(i) / static_cast<float>(s.scan.size());
  const auto kp = cloud::extract_keypoints(s.scan, config(1e9, 50.0));
  ASSERT_TRUE(kp.has_times);
  for (const auto& k : kp.points) EXPECT_EQ(k.time, s.scan.times[k.index]);
}

TEST(Extract, BadInput) {
  auto s = test::make_scene();
  s.scan.times.assign(10, 0.0F);  // not one per point
  EXPECT_THROW(cloud::extract_keypoints(s.scan, config(1e9, 50.0)), InputError);
  s.scan.times.clear();
  // Non-finite and too-close points are never keypoints and do not disturb the others.
  const auto before = cloud::extract_keypoints(s.scan, config(1e9, 50.0)).size();
  s.scan.points.push_back({std::numeric_limits<float>::quiet_NaN(), 1.0F, 0.0F, 1.0F});
  s.scan.points.push_back({0.1F, 0.0F, 0.0F, 1.0F});
  const auto after = cloud::extract_keypoints(s.scan, config(-1.0, 50.0));
  for (const auto& k : after.points) EXPECT_LT(k.index, s.scan.size() - 2);
  EXPECT_GE(after.size(), before);
}

TEST(Extract, EmptyScan) {
  const io::Scan empty;
  const auto kp = cloud::extract_keypoints(empty, config(1.0, 1.0));
  EXPECT_TRUE(kp.empty());
  EXPECT_EQ(kp.input_points, 0U);
}

TEST(Thresholds, TiesAtThePlanarityCapAreResolvedTowardTheTarget) {
  // Noise-free planes: most wall planarities sit at kMaxPlanarity. The kept fraction then
  // cannot be 5 % exactly, but it must be the nearer of "all ties" and "no ties".
  const auto s = test::make_scene();
  cloud::ExtractionConfig c;
  c.ground_samples.count = 0;
  cloud::ThresholdOptions o;
  o.intensity_share = 0.0;
  const cloud::Thresholds t = cloud::choose_thresholds({s.scan}, 0.05, c, o);
  c.set_thresholds(t);
  // The candidates' planarities, as choose_thresholds sees them (no point is bright here).
  cloud::ExtractionConfig candidates = c;
  candidates.eps_intensity = std::numeric_limits<double>::infinity();
  const cloud::FrameGeometry g = cloud::compute_geometry(s.scan, candidates);
  std::vector<float> planarity;
  for (std::size_t i = 0; i < g.computed.size(); ++i)
    if (g.computed[i] != 0U && g.local[i].valid) planarity.push_back(g.local[i].planarity);
  const auto budget = static_cast<std::size_t>(std::llround(0.05 * static_cast<double>(s.scan.size())));
  ASSERT_LT(budget, planarity.size());
  std::vector<float> sorted = planarity;
  std::sort(sorted.begin(), sorted.end(), std::greater<>());
  const float v = sorted[budget];  // the (budget+1)-th largest
  const auto above =
      static_cast<std::size_t>(std::count_if(sorted.begin(), sorted.end(), [&](float x) { return x > v; }));
  const auto at_or_above =
      static_cast<std::size_t>(std::count_if(sorted.begin(), sorted.end(), [&](float x) { return x >= v; }));
  ASSERT_GT(at_or_above, above + 1) << "the scene must have ties at the threshold for this test to mean anything";
  const std::size_t nearer = at_or_above - budget < budget - above ? at_or_above : above;
  const auto kept = static_cast<std::size_t>(std::count_if(
      planarity.begin(), planarity.end(), [&](float x) { return static_cast<double>(x) > t.eps_planarity; }));
  EXPECT_EQ(kept, nearer) << "budget " << budget << ", ties span " << above << ".." << at_or_above;
  std::size_t planar_keypoints = 0;
  for (const auto& k : cloud::extract_keypoints(s.scan, c).points) planar_keypoints += k.planar() ? 1 : 0;
  EXPECT_EQ(planar_keypoints, kept);
}

TEST(Config, ValidateNamesTheBadField) {
  cloud::ExtractionConfig c;
  EXPECT_NO_THROW(cloud::validate(c));
  c.k = 2;
  try {
    cloud::validate(c);
    FAIL() << "k = 2 accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("k must be"), std::string::npos);
  }
  c = {};
  c.min_rings = 4;  // more rings than the window has
  EXPECT_THROW(cloud::validate(c), InputError);
}

TEST(Thresholds, SampleFramesAndBadArguments) {
  EXPECT_EQ(cloud::threshold_sample_frames(10, 5), (std::vector<std::size_t>{0, 2, 4, 6, 8}));
  EXPECT_EQ(cloud::threshold_sample_frames(3, 20), (std::vector<std::size_t>{0, 1, 2}));
  EXPECT_TRUE(cloud::threshold_sample_frames(0, 20).empty());
  const auto s = test::make_scene();
  EXPECT_THROW(cloud::choose_thresholds({}, 0.05), std::invalid_argument);
  EXPECT_THROW(cloud::choose_thresholds({s.scan}, 0.0), std::invalid_argument);
  EXPECT_THROW(cloud::choose_thresholds({s.scan}, 1.0), std::invalid_argument);
}

TEST(Thresholds, HitTheTargetOnTheSyntheticScene) {
  test::SceneOptions opt;
  opt.range_noise = 0.01F;
  const auto s = test::make_scene(opt);
  for (const double share : {0.0, 0.25, 1.0}) {
    cloud::ExtractionConfig c;
    cloud::ThresholdOptions o;
    o.intensity_share = share;
    c.set_thresholds(cloud::choose_thresholds({s.scan}, 0.05, c, o));
    const auto kp = cloud::extract_keypoints(s.scan, c);
    EXPECT_NEAR(static_cast<double>(kp.size()) / static_cast<double>(s.scan.size()), 0.05, 0.002) << share;
  }
}

// The laser of each keypoint: its ring counted from the bottom, unless the ring count is not one
// a multi-beam lidar has (a ring split in two shifts every laser above it).
TEST(Keypoints, KnowTheirLaserOnlyWhenTheRingCountIsPlausible) {
  for (const int rings : {64, 65}) {
    test::SceneOptions o;
    o.rings = rings;
    const auto s = test::make_scene(o);
    const auto image = cloud::build_range_image(s.scan);
    ASSERT_EQ(image.rows, rings);
    cloud::ExtractionConfig config;
    config.eps_intensity = 1e9;  // planarity alone
    config.eps_planarity = 30.0;
    const auto kp = cloud::extract_keypoints(s.scan, config);
    ASSERT_FALSE(kp.empty());
    for (const auto& k : kp.points) {
      if (rings == 64) {
        ASSERT_EQ(k.laser, 63 - image.row[k.index]) << "point " << k.index;
      } else {
        ASSERT_EQ(k.laser, cloud::kUnknownLaser) << "point " << k.index;
      }
    }
  }
}

}  // namespace
