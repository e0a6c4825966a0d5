#include "debias/cloud/local_geometry.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>

namespace debias::cloud {

namespace {

// Covariance of the points about their mean, from sums of offsets from the query.
Eigen::Matrix3d covariance(const Eigen::Vector3f* points, std::size_t count, const Eigen::Vector3f& query) {
  // Float sums are enough here: offsets from the query are below a metre, so the second
  // moments keep ~7 digits, far more than the planarity thresholds (~1e2..1e4) need.
  float sx = 0, sy = 0, sz = 0, xx = 0, xy = 0, xz = 0, yy = 0, yz = 0, zz = 0;
  for (std::size_t i = 0; i < count; ++i) {
    const float dx = points[i].x() - query.x();
    const float dy = points[i].y() - query.y();
    const float dz = points[i].z() - query.z();
    sx += dx;
    sy += dy;
    sz += dz;
    xx += dx * dx;
    xy += dx * dy;
    xz += dx * dz;
    yy += dy * dy;
    yz += dy * dz;
    zz += dz * dz;
  }
  const double inv = 1.0 / static_cast<double>(count);
  const double mx = sx * inv, my = sy * inv, mz = sz * inv;
  Eigen::Matrix3d cov;
  cov(0, 0) = xx * inv - mx * mx;
  cov(0, 1) = xy * inv - mx * my;
  cov(0, 2) = xz * inv - mx * mz;
  cov(1, 1) = yy * inv - my * my;
  cov(1, 2) = yz * inv - my * mz;
  cov(2, 2) = zz * inv - mz * mz;
  cov(1, 0) = cov(0, 1);
  cov(2, 0) = cov(0, 2);
  cov(2, 1) = cov(1, 2);
  return cov;
}

// Eigenvalues only: the smallest root of the characteristic polynomial
//   q(l) = l^3 - c2 l^2 + c1 l - c0   (c2 = trace, c1 = sum of 2x2 principal minors, c0 = det)
// by Newton from l = 0. For a PSD matrix q is increasing and concave on [0, l1], so the
// iterates rise monotonically to l1; on planar neighbourhoods (l1 << l2, l3) the first step
// c0 / c1 is already within a few ulps. Hand-written because the closed-form solver's
// acos/sincos cost more than the whole neighbourhood sum, and this runs for every candidate.
void set_eigenvalues(const Eigen::Matrix3d& cov, LocalGeometry& g) {
  const double c2 = cov.trace();
  const double c1 = cov(0, 0) * cov(1, 1) - cov(0, 1) * cov(0, 1) + cov(0, 0) * cov(2, 2) - cov(0, 2) * cov(0, 2) +
                    cov(1, 1) * cov(2, 2) - cov(1, 2) * cov(1, 2);
  const double c0 = std::max(0.0, cov.determinant());
  double l = 0.0;
  for (int it = 0; it < 32; ++it) {
    const double q = ((l - c2) * l + c1) * l - c0;
    const double dq = (3.0 * l - 2.0 * c2) * l + c1;
    if (dq <= 0.0) break;
    const double next = l - q / dq;
    if (!(next > l)) break;
    const bool done = next - l <= 1e-12 * c2;
    l = next;
    if (done) break;
  }
  const double l1 = std::max(0.0, l);
  // l2 + l3 = c2 - l1 and l2 l3 = c1 - l1 (l2 + l3).
  const double s = std::max(0.0, c2 - l1);
  const double pr = std::max(0.0, c1 - l1 * s);
  const double disc = std::sqrt(std::max(0.0, s * s - 4.0 * pr));
  g.eigenvalues = Eigen::Vector3f(static_cast<float>(l1), static_cast<float>(0.5 * (s - disc)),
                                  static_cast<float>(0.5 * (s + disc)));
  const double ratio = l1 > 0.0 ? c2 / l1 : static_cast<double>(kMaxPlanarity);
  g.planarity = c2 > 0.0 ? static_cast<float>(std::min(ratio, static_cast<double>(kMaxPlanarity))) : 0.0F;
}

// Eigenvalues and the normal, turned towards `origin`.
void set_eigenvalues_and_normal(const Eigen::Matrix3d& cov, const Eigen::Vector3f& query, const Eigen::Vector3f& origin,
                                LocalGeometry& g) {
  // computeDirect (closed form) is several times faster than the iterative solver on 3x3 and
  // accurate enough in double for the ratio we need.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(cov, Eigen::ComputeEigenvectors);
  const Eigen::Vector3d ev = es.eigenvalues().cwiseMax(0.0);  // ascending
  g.eigenvalues = ev.cast<float>();
  const double trace = ev.sum();
  const double ratio = ev(0) > 0.0 ? trace / ev(0) : static_cast<double>(kMaxPlanarity);
  g.planarity = trace > 0.0 ? static_cast<float>(std::min(ratio, static_cast<double>(kMaxPlanarity))) : 0.0F;
  Eigen::Vector3d n = es.eigenvectors().col(0).normalized();
  if (n.dot((origin - query).cast<double>()) < 0.0) n = -n;
  g.normal = n.cast<float>();
  g.has_normal = true;
}

}  // namespace

LocalGeometry local_geometry(const Eigen::Vector3f* points, std::size_t count, const Eigen::Vector3f& query,
                             const Eigen::Vector3f& origin, bool want_normal) {
  LocalGeometry g;
  if (count < 3) return g;
  const Eigen::Matrix3d cov = covariance(points, count, query);
  g.valid = true;
  if (want_normal) {
    set_eigenvalues_and_normal(cov, query, origin, g);
  } else {
    set_eigenvalues(cov, g);
  }
  return g;
}

}  // namespace debias::cloud
