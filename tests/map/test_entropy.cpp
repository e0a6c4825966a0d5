// Mean map entropy: the Gaussian entropy formula, a noisy plane against its analytic value, and
// independence of the thread count.
#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <numbers>
#include <random>

#include "debias/map/entropy.hpp"

using namespace debias;

namespace {

// Uniform in [-half, half]^2, Gaussian noise sigma along z.
std::vector<Eigen::Vector3f> noisy_plane(double half, std::size_t n, double sigma, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-half, half);
  std::normal_distribution<double> g(0.0, sigma);
  std::vector<Eigen::Vector3f> pts(n);
  for (auto& p : pts) p = Eigen::Vector3d(u(rng), u(rng), g(rng)).cast<float>();
  return pts;
}

}  // namespace

TEST(MapEntropy, GaussianEntropyOfAnIsotropicGaussian) {
  const double s = 0.1;
  const double want = 1.5 * std::log(2.0 * std::numbers::pi * std::numbers::e * s * s);
  EXPECT_NEAR(map::gaussian_entropy(Eigen::Matrix3d::Identity() * s * s), want, 1e-12);
  EXPECT_TRUE(std::isnan(map::gaussian_entropy(Eigen::Matrix3d::Zero())));
}

TEST(MapEntropy, NoisyPlaneMatchesTheAnalyticValue) {
  // Neighbours of a point on the plane within r: in the plane a uniform disc of radius r
  // (variance r^2/4 per axis), across it the noise (sigma^2), so for sigma << r
  //   h = 1/2 ln((2 pi e)^3 (r^2/4)^2 sigma^2).
  const double r = 0.3;
  for (double sigma : {0.005, 0.02}) {
    const auto cloud = noisy_plane(2.0, 200000, sigma, 3);  // 12,500 points/m^2: ~3,500 in a disc
    std::vector<Eigen::Vector3f> queries;
    for (const auto& p : cloud)
      if (std::abs(p.x()) < 1.5 && std::abs(p.y()) < 1.5 && queries.size() < 3000) queries.push_back(p);
    map::EntropyConfig c;
    c.radius = r;
    const auto res = map::mean_map_entropy(cloud, queries, c);
    const double want = 0.5 * (3.0 * std::log(2.0 * std::numbers::pi * std::numbers::e) +
                               std::log(r * r / 4.0 * r * r / 4.0 * sigma * sigma));
    EXPECT_EQ(res.used, queries.size());
    EXPECT_NEAR(res.mean_entropy, want, 0.02) << "sigma " << sigma;
    EXPECT_NEAR(res.mean_neighbours, 12500.0 * std::numbers::pi * r * r, 150.0);
  }
}

TEST(MapEntropy, ThickerPlaneHasHigherEntropyByLnOfTheNoiseRatio) {
  // Only the normal variance changes: H(4 sigma) - H(sigma) = ln 4.
  map::EntropyConfig c;
  c.max_queries = 2000;
  const auto thin = map::mean_map_entropy(noisy_plane(1.0, 50000, 0.005, 1), c);
  const auto thick = map::mean_map_entropy(noisy_plane(1.0, 50000, 0.02, 1), c);
  EXPECT_NEAR(thick.mean_entropy - thin.mean_entropy, std::log(4.0), 0.05);
}

TEST(MapEntropy, SparsePointsAreSkippedAndEmptyCloudIsNaN) {
  const std::vector<Eigen::Vector3f> sparse = {{0, 0, 0}, {5, 0, 0}, {10, 0, 0}};
  const auto res = map::mean_map_entropy(sparse);
  EXPECT_EQ(res.queries, 3u);
  EXPECT_EQ(res.used, 0u);
  EXPECT_TRUE(std::isnan(res.mean_entropy));
  EXPECT_TRUE(std::isnan(map::mean_map_entropy({}).mean_entropy));
}

TEST(MapEntropy, SameValueOnOneAndTwoThreads) {
  const auto cloud = noisy_plane(1.5, 20000, 0.01, 9);
  map::EntropyResult a, b;
  tbb::task_arena(1).execute([&] { a = map::mean_map_entropy(cloud); });
  tbb::task_arena(2).execute([&] { b = map::mean_map_entropy(cloud); });
  EXPECT_EQ(a.used, b.used);
  EXPECT_EQ(a.mean_entropy, b.mean_entropy);  // bit for bit
}

TEST(MapEntropy, AppendWorldPointsAppliesPoseRangeAndStride) {
  const std::vector<Eigen::Vector3f> scan = {{1, 0, 0}, {3, 0, 0}, {5, 0, 0}, {50, 0, 0}, {7, 0, 0}};
  geometry::Mat4 T = geometry::Mat4::Identity();
  T(0, 3) = 10.0;
  std::vector<Eigen::Vector3f> out;
  map::append_world_points(scan, T, 1, 2.0, 40.0, out);
  ASSERT_EQ(out.size(), 3u);  // 1 m too near, 50 m too far
  EXPECT_FLOAT_EQ(out[0].x(), 13.0F);
  out.clear();
  map::append_world_points(scan, T, 2, 0.0, 100.0, out);  // indices 0, 2, 4
  ASSERT_EQ(out.size(), 3u);
  EXPECT_FLOAT_EQ(out[2].x(), 17.0F);
}
