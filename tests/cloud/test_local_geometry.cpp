// Known answers for the neighbourhood eigen-analysis: plane, cylinder, corner.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "debias/cloud/local_geometry.hpp"

namespace {

using debias::cloud::local_geometry;
using Eigen::Vector3f;

TEST(LocalGeometry, TiltedPlaneHasItsNormalAndHugePlanarity) {
  // z = 0.2 x + 0.1 y + 3 around (1, 2, 3.4); normal of the plane (-0.2, -0.1, 1)/|.|,
  // oriented toward the origin, which lies below the plane.
  std::vector<Vector3f> pts;
  for (int i = -3; i <= 3; ++i) {
    for (int j = -3; j <= 3; ++j) {
      const float x = 1.0F + 0.05F * static_cast<float>(i);
      const float y = 2.0F + 0.07F * static_cast<float>(j);
      pts.emplace_back(x, y, 0.2F * x + 0.1F * y + 3.0F);
    }
  }
  const Vector3f q = pts[24];
  const auto g = local_geometry(pts.data(), pts.size(), q);
  ASSERT_TRUE(g.valid);
  ASSERT_TRUE(g.has_normal);
  const Vector3f expected = -Vector3f(-0.2F, -0.1F, 1.0F).normalized();
  EXPECT_GT(g.normal.dot(expected), 1.0F - 1e-5F);
  EXPECT_GT(g.planarity, 1.0e4F);
  EXPECT_LE(g.eigenvalues(0), g.eigenvalues(1));
  EXPECT_LE(g.eigenvalues(1), g.eigenvalues(2));
  // Eigenvalues-only path agrees.
  const auto e = local_geometry(pts.data(), pts.size(), q, Vector3f::Zero(), false);
  EXPECT_FALSE(e.has_normal);
  EXPECT_NEAR(e.eigenvalues(1), g.eigenvalues(1), 1e-6F);
  EXPECT_NEAR(e.eigenvalues(2), g.eigenvalues(2), 1e-6F);
}

TEST(LocalGeometry, NoisyPlanePlanarityMatchesNoiseVariance) {
  // Uniform grid of spacing h on z = 0 with Gaussian noise sigma in z: l1 ~= sigma^2 and
  // l2 = l3 = var of the grid coordinate, so planarity ~= 1 + 2 var / sigma^2.
  std::mt19937 rng(7);
  std::normal_distribution<float> noise(0.0F, 0.002F);
  std::vector<Vector3f> pts;
  for (int i = -10; i <= 10; ++i) {
    for (int j = -10; j <= 10; ++j)
      pts.emplace_back(0.01F * static_cast<float>(i), 0.01F * static_cast<float>(j), noise(rng) - 2.0F);
  }
  const auto g = local_geometry(pts.data(), pts.size(), Vector3f(0, 0, -2));
  const double var = 0.01 * 0.01 * (10.0 * 11.0 / 3.0);  // (1/21) sum_{-10..10} (0.01 i)^2
  const double expected = 1.0 + 2.0 * var / (0.002 * 0.002);
  EXPECT_NEAR(g.planarity, expected, 0.15 * expected);
  EXPECT_GT(g.normal.z(), 0.99F);  // toward the origin above
  EXPECT_NEAR(g.eigenvalues(1), var, 0.02 * var);
}

TEST(LocalGeometry, CylinderPatchNormalIsRadialAndPlanarityMatchesTheArc) {
  // Patch of a vertical cylinder radius R about the z axis, around (R, 0, 0): the covariance is
  // diagonal with var_x = R^2 var(cos phi), var_y = R^2 var(sin phi), var_z = var(z).
  const double R = 2.0;
  std::vector<Vector3f> pts;
  std::vector<double> phis, zs;
  for (int i = -5; i <= 5; ++i) {
    const double phi = 0.02 * i;
    for (int j = -2; j <= 2; ++j) {
      const double z = 0.05 * j;
      pts.emplace_back(static_cast<float>(R * std::cos(phi)), static_cast<float>(R * std::sin(phi)),
                       static_cast<float>(z));
      phis.push_back(phi);
      zs.push_back(z);
    }
  }
  auto variance = [](const std::vector<double>& v, auto f) {
    double s = 0, s2 = 0;
    for (double x : v) {
      s += f(x);
      s2 += f(x) * f(x);
    }
    const double m = s / static_cast<double>(v.size());
    return s2 / static_cast<double>(v.size()) - m * m;
  };
  const double vx = R * R * variance(phis, [](double p) { return std::cos(p); });
  const double vy = R * R * variance(phis, [](double p) { return std::sin(p); });
  const double vz = variance(zs, [](double z) { return z; });
  const auto g = local_geometry(pts.data(), pts.size(), Vector3f(static_cast<float>(R), 0, 0));
  EXPECT_GT(g.normal.dot(-Vector3f::UnitX()), 0.9999F);  // radial, toward the axis (sensor at origin)
  EXPECT_NEAR(g.eigenvalues(0), vx, 1e-3 * vx + 1e-9);
  EXPECT_NEAR(g.planarity, (vx + vy + vz) / vx, 0.02 * (vx + vy + vz) / vx);
  // A wider arc is less planar.
  std::vector<Vector3f> wide;
  for (int i = -5; i <= 5; ++i) {
    for (int j = -2; j <= 2; ++j) {
      wide.emplace_back(static_cast<float>(R * std::cos(0.1 * i)), static_cast<float>(R * std::sin(0.1 * i)),
                        0.05F * static_cast<float>(j));
    }
  }
  EXPECT_LT(local_geometry(wide.data(), wide.size(), Vector3f(static_cast<float>(R), 0, 0)).planarity,
            g.planarity / 10.0F);
}

TEST(LocalGeometry, CornerIsNotPlanarButItsFacesAre) {
  // Three orthogonal faces x = 0, y = 0, z = 0 sampled alike: by symmetry two eigenvalues are
  // equal and the covariance is far from flat: planarity close to 3 (isotropic) rather than huge.
  std::vector<Vector3f> corner;
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 5; ++j) {
      const float a = 0.05F * static_cast<float>(i), b = 0.05F * static_cast<float>(j);
      corner.emplace_back(0.0F, a, b);
      corner.emplace_back(a, 0.0F, b);
      corner.emplace_back(a, b, 0.0F);
    }
  }
  const auto g = local_geometry(corner.data(), corner.size(), Vector3f::Zero(), Vector3f(1, 1, 1));
  EXPECT_LT(g.planarity, 8.0F);
  EXPECT_GT(g.planarity, 3.0F);  // >= 3 always; = 3 only when isotropic
  // The smallest-variance direction of a symmetric corner is the diagonal (1,1,1)/sqrt(3).
  EXPECT_GT(std::fabs(g.normal.dot(Vector3f(1, 1, 1).normalized())), 0.999F);
  // One face alone is a plane.
  std::vector<Vector3f> face;
  for (std::size_t i = 0; i < corner.size(); i += 3) face.push_back(corner[i]);
  const auto f = local_geometry(face.data(), face.size(), face[12], Vector3f(1, 1, 1));
  EXPECT_GT(f.planarity, 1.0e5F);
  EXPECT_GT(f.normal.x(), 0.9999F);
}

TEST(LocalGeometry, TooFewPointsIsInvalid) {
  const std::vector<Vector3f> two{{0, 0, 0}, {1, 0, 0}};
  const auto g = local_geometry(two.data(), two.size(), two[0]);
  EXPECT_FALSE(g.valid);
  EXPECT_EQ(g.planarity, 0.0F);
}

}  // namespace
