#pragma once
// Eigen-analysis of a point's neighbourhood (paper, "Point-cloud downsampling").
#include <Eigen/Core>
#include <cstddef>

namespace debias::cloud {

/// Shape of a neighbourhood from its covariance C = (1/n) sum (q - mu)(q - mu)^T.
///
/// eigenvalues = (l1, l2, l3) with l1 <= l2 <= l3; normal = unit eigenvector of l1, oriented
/// toward the sensor (normal . (origin - query) >= 0); planarity = (l1 + l2 + l3) / l1, which is
/// large when the points lie on a plane (l1 << l2, l3). When l1 underflows, planarity is capped
/// at kMaxPlanarity so it stays a finite float.
struct LocalGeometry {
  Eigen::Vector3f normal = Eigen::Vector3f::UnitZ();
  Eigen::Vector3f eigenvalues = Eigen::Vector3f::Zero();
  float planarity = 0.0F;
  bool valid = false;       ///< false when there were fewer than 3 points (then planarity is 0)
  bool has_normal = false;  ///< normal was computed (local_geometry always; extraction only where needed)
};

inline constexpr float kMaxPlanarity = 1.0e9F;

/// Geometry of `count` points (the neighbourhood, usually including the query itself).
/// Coordinates are taken relative to `query` before summing, so points far from the origin keep
/// their precision in float; the 3x3 eigenproblem is solved in closed form in double.
/// `origin` is the sensor position the normal is oriented toward. With want_normal = false only
/// the eigenvalues and planarity are computed (about half the cost).
LocalGeometry local_geometry(const Eigen::Vector3f* points, std::size_t count, const Eigen::Vector3f& query,
                             const Eigen::Vector3f& origin = Eigen::Vector3f::Zero(), bool want_normal = true);

}  // namespace debias::cloud
