#include "debias/cloud/local_geometry.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>

namespace debias::cloud {

LocalGeometry local_geometry(const Eigen::Vector3f* points, std::size_t count, const Eigen::Vector3f& query,
                             const Eigen::Vector3f& origin) {
  LocalGeometry g;
  if (count < 3) return g;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < count; ++i) {
    const Eigen::Vector3d d = (points[i] - query).cast<double>();
    sum += d;
    outer.noalias() += d * d.transpose();
  }
  const double inv = 1.0 / static_cast<double>(count);
  const Eigen::Vector3d mean = sum * inv;
  const Eigen::Matrix3d cov = outer * inv - mean * mean.transpose();
  // computeDirect (closed form) is several times faster than the iterative solver on 3x3 and
  // accurate enough in double for the ratio we need (l1 / trace down to ~1e-10).
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(cov);
  const Eigen::Vector3d ev = es.eigenvalues().cwiseMax(0.0);  // ascending
  Eigen::Vector3d n = es.eigenvectors().col(0).normalized();
  if (n.dot((origin - query).cast<double>()) < 0.0) n = -n;
  g.normal = n.cast<float>();
  g.eigenvalues = ev.cast<float>();
  const double trace = ev.sum();
  const double ratio = ev(0) > 0.0 ? trace / ev(0) : static_cast<double>(kMaxPlanarity);
  g.planarity = trace > 0.0 ? static_cast<float>(std::min(ratio, static_cast<double>(kMaxPlanarity))) : 0.0F;
  g.valid = true;
  return g;
}

}  // namespace debias::cloud
