// Features of hand-made keypoint clouds, computed by hand.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <set>

#include "debias/features/registry.hpp"

namespace {

using namespace debias;
using cloud::Keypoint;
using cloud::KeypointCloud;

Keypoint kp(Eigen::Vector3f p, Eigen::Vector3f n, bool planar, bool bright = false) {
  Keypoint k;
  k.position = p;
  k.normal = n.normalized();
  k.flags = static_cast<std::uint8_t>((planar ? cloud::kPlanar : 0) | (bright ? cloud::kIntensity : 0));
  return k;
}

// Four keypoints: three planar (one facing up, one horizontal, one tilted with |n_z| = 0.95).
KeypointCloud hand_cloud() {
  KeypointCloud c;
  const float nz = 0.95F, ny = std::sqrt(1.0F - 0.95F * 0.95F);
  c.points = {kp({1, 0, 0}, {0, 0, 1}, true),          // azimuth 0      -> slice 0
              kp({0, 2, 0}, {0.6F, 0.8F, 0}, true),    // azimuth 90 deg -> slice 4
              kp({-3, 0, 0}, {1, 0, 0}, false, true),  // not planar: ignored by normals
              kp({1, -1, 0}, {0, ny, nz}, true)};      // azimuth 315    -> slice 14
  c.input_points = 40;
  c.ground_points = 10;
  return c;
}

TEST(Features, Normals3ByHand) {
  const auto x = features::compute_feature("normals3", hand_cloud());
  ASSERT_EQ(x.size(), 3);
  const double ny = std::sqrt(1.0 - 0.95 * 0.95);
  EXPECT_NEAR(x(0), 0.6 / 4.0, 1e-6);
  EXPECT_NEAR(x(1), (0.8 + ny) / 4.0, 1e-6);
  EXPECT_NEAR(x(2), (1.0 + 0.95) / 4.0, 1e-6);
}

TEST(Features, Azimuth16ByHand) {
  const auto x = features::compute_feature("azimuth16", hand_cloud());
  ASSERT_EQ(x.size(), 16);
  Eigen::VectorXd expected = Eigen::VectorXd::Zero(16);
  expected(0) = 0.25;   // up-facing at azimuth 0
  expected(14) = 0.25;  // |n_z| = 0.95 > 0.9 at azimuth 315 deg
  EXPECT_TRUE(x.isApprox(expected)) << x.transpose();
  const auto all = features::compute_feature("planar_azimuth16", hand_cloud());
  EXPECT_DOUBLE_EQ(all(4), 0.25);  // the horizontal normal counts without the |n_z| test
  EXPECT_DOUBLE_EQ(all.sum(), 0.75);
}

TEST(Features, AzimuthSliceBoundaries) {
  KeypointCloud c;
  const double step = 2.0 * M_PI / 16.0;
  for (int s = 0; s < 16; ++s) {
    const double a = step * (s + 0.5);
    c.points.push_back(kp({static_cast<float>(std::cos(a)), static_cast<float>(std::sin(a)), 0}, {0, 0, 1}, true));
  }
  c.points.push_back(kp({1, -1e-4F, 0}, {0, 0, 1}, true));  // just below azimuth 0 -> last slice
  const auto x = features::azimuth16(c);
  for (int s = 0; s < 15; ++s) EXPECT_DOUBLE_EQ(x(s), 1.0 / 17.0) << s;
  EXPECT_DOUBLE_EQ(x(15), 2.0 / 17.0);
}

TEST(Features, InformationMatrixByHand) {
  // p1 = (2,0,0), n1 = x; p2 = (0,2,0), n2 = z; L = 2 so p' = p/2.
  // J1 = [p1' x n1; n1] = [0 0 0 1 0 0], J2 = [p2' x n2; n2] = [1 0 0 0 0 1].
  // H = (J1 J1^T + J2 J2^T) / 2 has eigenvalues 0 (x4), 1/2 (J1), 1 (J2, |J2|^2 = 2).
  KeypointCloud c;
  c.points = {kp({2, 0, 0}, {1, 0, 0}, true), kp({0, 2, 0}, {0, 0, 1}, true), kp({5, 5, 5}, {1, 0, 0}, false)};
  const auto e = features::compute_feature("information6", c);
  Eigen::VectorXd expected(6);
  expected << 0, 0, 0, 0, 0.5, 1.0;
  EXPECT_LT((e - expected).cwiseAbs().maxCoeff(), 1e-12) << e.transpose();
  const auto d = features::compute_feature("degeneracy3", c);
  EXPECT_NEAR(d(0), 0.0, 1e-12);
}

TEST(Features, InformationEigenvaluesAreRotationInvariant) {
  KeypointCloud c;
  for (int i = 0; i < 20; ++i) {
    const float a = 0.3F * static_cast<float>(i);
    c.points.push_back(kp({5 * std::cos(a), 5 * std::sin(a), -1.0F + 0.1F * static_cast<float>(i % 3)},
                          {std::cos(2 * a), std::sin(a), 0.3F + 0.05F * static_cast<float>(i)}, true));
  }
  const Eigen::Matrix3f r = Eigen::AngleAxisf(0.7F, Eigen::Vector3f(0.2F, -0.3F, 1.0F).normalized()).toRotationMatrix();
  KeypointCloud rotated = c;
  for (auto& k : rotated.points) {
    k.position = r * k.position;
    k.normal = r * k.normal;
  }
  const auto a = features::information6(c);
  const auto b = features::information6(rotated);
  EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-5 * a.maxCoeff());
  EXPECT_GT(a(0), 0.0);  // 20 generic planes constrain all six directions
  // Zhang's degeneracy factor is the smallest of them.
  EXPECT_DOUBLE_EQ(features::degeneracy3(c)(0), a(0));
}

TEST(Features, NormalScatterOfThreeAxes) {
  KeypointCloud c;
  c.points = {kp({1, 0, 0}, {1, 0, 0}, true), kp({0, 1, 0}, {0, 1, 0}, true), kp({0, 0, 1}, {0, 0, 1}, true)};
  const auto e = features::normal_scatter3(c);
  EXPECT_TRUE(e.isApprox(Eigen::Vector3d::Constant(1.0 / 3.0)));
}

TEST(Features, NormalHistogramFoldsOppositeNormals) {
  KeypointCloud c;
  c.points = {kp({1, 0, 0}, {1, 0, 0}, true), kp({-1, 0, 0}, {-1, 0, 0}, true),  // both bin 0
              kp({0, 1, 0}, {0, 1, 0}, true),                                    // 90 deg -> bin 4
              kp({0, 0, 1}, {0, 0.5F, 0.8F}, true),                              // |n_z| = 0.848 -> bin 8
              kp({0, 0, 1}, {0, 0, 1}, true)};                                   // bin 9
  const auto h = features::normal_histogram10(c);
  EXPECT_DOUBLE_EQ(h(0), 0.4);
  EXPECT_DOUBLE_EQ(h(4), 0.2);
  EXPECT_DOUBLE_EQ(h(8), 0.2);
  EXPECT_DOUBLE_EQ(h(9), 0.2);
  EXPECT_DOUBLE_EQ(h.sum(), 1.0);
}

TEST(Features, RangeStatsAndCounts) {
  const auto c = hand_cloud();  // ranges 1, 2, 3, sqrt 2
  const auto r = features::range_stats6(c);
  const double mean = (1.0 + 2.0 + 3.0 + std::sqrt(2.0)) / 4.0;
  EXPECT_NEAR(r(0), mean, 1e-6);
  EXPECT_NEAR(r(2), 2.0, 1e-6);  // upper median of 4
  EXPECT_DOUBLE_EQ(r(3), 1.0);   // all closer than 10 m
  EXPECT_DOUBLE_EQ(r(4), 0.0);
  const auto k = features::counts4(c);
  EXPECT_DOUBLE_EQ(k(0), 4.0 / 40.0);
  EXPECT_DOUBLE_EQ(k(1), 0.75);
  EXPECT_DOUBLE_EQ(k(2), 0.25);
  EXPECT_DOUBLE_EQ(k(3), 10.0 / 40.0);
}

TEST(Features, EmptyCloudGivesZerosOfTheRightSize) {
  const KeypointCloud empty;
  for (const auto& spec : features::feature_registry().specs()) {
    const auto x = features::compute_feature(spec.name, empty);
    EXPECT_EQ(x.size(), spec.dimension) << spec.name;
    EXPECT_TRUE(x.isZero()) << spec.name;
  }
}

TEST(Registry, NamesDimensionsAndErrors) {
  const auto& reg = features::feature_registry();
  const auto names = reg.names();
  EXPECT_EQ(std::set<std::string>(names.begin(), names.end()).size(), names.size());
  EXPECT_EQ(reg.at("normals3").dimension, 3);
  EXPECT_EQ(reg.at("azimuth16").dimension, 16);
  for (const auto& spec : reg.specs()) {
    EXPECT_FALSE(spec.description.empty());
    EXPECT_EQ(features::compute_feature(spec.name, hand_cloud()).size(), spec.dimension) << spec.name;
  }
  EXPECT_THROW(features::compute_feature("no_such_feature", hand_cloud()), std::out_of_range);
  features::FeatureRegistry mine;
  mine.add({"one", 1, "constant", [](const KeypointCloud&) { return Eigen::VectorXd::Ones(1); }});
  EXPECT_THROW(mine.add({"one", 1, "again", [](const KeypointCloud&) { return Eigen::VectorXd::Ones(1); }}),
               std::invalid_argument);
}

}  // namespace
