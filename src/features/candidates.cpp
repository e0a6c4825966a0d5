// Candidate feature sets from the literature on ICP conditioning (Gelfand et al. 2003, Zhang
// et al. 2016) and cheap scene statistics. Each is one function; registry.cpp lists them.
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "debias/features/registry.hpp"

namespace debias::features {
namespace {

// H = (1/P) sum [p' x n; n][p' x n; n]^T with p' = p / L (L = mean range of planar keypoints).
Eigen::Matrix<double, 6, 6> information_matrix(const cloud::KeypointCloud& cloud) {
  Eigen::Matrix<double, 6, 6> h = Eigen::Matrix<double, 6, 6>::Zero();
  double range_sum = 0.0;
  std::size_t planar = 0;
  for (const auto& kp : cloud.points) {
    if (!kp.planar()) continue;
    range_sum += static_cast<double>(kp.position.norm());
    ++planar;
  }
  if (planar == 0 || range_sum <= 0.0) return h;
  const double inv_l = static_cast<double>(planar) / range_sum;
  for (const auto& kp : cloud.points) {
    if (!kp.planar()) continue;
    const Eigen::Vector3d p = kp.position.cast<double>() * inv_l;
    const Eigen::Vector3d n = kp.normal.cast<double>();
    Eigen::Matrix<double, 6, 1> j;
    j << p.cross(n), n;
    h.noalias() += j * j.transpose();
  }
  return h / static_cast<double>(planar);
}

Eigen::VectorXd ascending_eigenvalues(const Eigen::MatrixXd& m) {
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(m, Eigen::EigenvaluesOnly);
  return es.eigenvalues();
}

}  // namespace

Eigen::VectorXd information6(const cloud::KeypointCloud& cloud) {
  return ascending_eigenvalues(information_matrix(cloud));
}

Eigen::VectorXd degeneracy3(const cloud::KeypointCloud& cloud) {
  const Eigen::Matrix<double, 6, 6> h = information_matrix(cloud);
  Eigen::VectorXd x(3);
  // Rows 0..2 of J are the rotation part (p x n), rows 3..5 the translation part (n).
  x << ascending_eigenvalues(h)(0), ascending_eigenvalues(h.bottomRightCorner<3, 3>())(0),
      ascending_eigenvalues(h.topLeftCorner<3, 3>())(0);
  return x;
}

Eigen::VectorXd normal_scatter3(const cloud::KeypointCloud& cloud) {
  Eigen::Matrix3d s = Eigen::Matrix3d::Zero();
  std::size_t planar = 0;
  for (const auto& kp : cloud.points) {
    if (!kp.planar()) continue;
    const Eigen::Vector3d n = kp.normal.cast<double>();
    s.noalias() += n * n.transpose();
    ++planar;
  }
  if (planar == 0) return Eigen::Vector3d::Zero();
  return ascending_eigenvalues(s / static_cast<double>(planar));
}

Eigen::VectorXd normal_histogram10(const cloud::KeypointCloud& cloud) {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(10);
  if (cloud.empty()) return x;
  for (const auto& kp : cloud.points) {
    if (!kp.planar()) continue;
    const double nz = std::fabs(static_cast<double>(kp.normal.z()));
    if (nz >= 0.9) {
      x(9) += 1.0;
    } else if (nz >= 0.7) {
      x(8) += 1.0;
    } else {
      double a = std::atan2(static_cast<double>(kp.normal.y()), static_cast<double>(kp.normal.x()));
      // Fold to [0, pi): n and -n constrain the same direction.
      if (a < 0.0) a += std::numbers::pi;
      if (a >= std::numbers::pi) a -= std::numbers::pi;
      const int b = std::min(7, static_cast<int>(a / std::numbers::pi * 8.0));
      x(b) += 1.0;
    }
  }
  return x / static_cast<double>(cloud.size());
}

Eigen::VectorXd range_stats6(const cloud::KeypointCloud& cloud) {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(6);
  if (cloud.empty()) return x;
  std::vector<double> r;
  r.reserve(cloud.size());
  double sum = 0.0, sum2 = 0.0, z = 0.0;
  std::size_t near = 0, far = 0;
  for (const auto& kp : cloud.points) {
    const double d = static_cast<double>(kp.position.norm());
    r.push_back(d);
    sum += d;
    sum2 += d * d;
    z += static_cast<double>(kp.position.z());
    near += d < 10.0 ? 1 : 0;
    far += d > 30.0 ? 1 : 0;
  }
  const double m = static_cast<double>(cloud.size());
  const auto mid = r.begin() + static_cast<std::ptrdiff_t>(r.size() / 2);
  std::nth_element(r.begin(), mid, r.end());
  const double mean = sum / m;
  x << mean, std::sqrt(std::max(0.0, sum2 / m - mean * mean)), *mid, static_cast<double>(near) / m,
      static_cast<double>(far) / m, z / m;
  return x;
}

Eigen::VectorXd counts4(const cloud::KeypointCloud& cloud) {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(4);
  if (cloud.input_points > 0) {
    x(0) = static_cast<double>(cloud.size()) / static_cast<double>(cloud.input_points);
    x(3) = static_cast<double>(cloud.ground_points) / static_cast<double>(cloud.input_points);
  }
  if (cloud.empty()) return x;
  std::size_t planar = 0, bright = 0;
  for (const auto& kp : cloud.points) {
    planar += kp.planar() ? 1 : 0;
    bright += kp.intensity() ? 1 : 0;
  }
  x(1) = static_cast<double>(planar) / static_cast<double>(cloud.size());
  x(2) = static_cast<double>(bright) / static_cast<double>(cloud.size());
  return x;
}

Eigen::VectorXd mean_normal3(const cloud::KeypointCloud& cloud) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  if (cloud.empty()) return sum;
  for (const auto& kp : cloud.points) {
    if (kp.planar()) sum += kp.normal.cast<double>();
  }
  return sum / static_cast<double>(cloud.size());
}

}  // namespace debias::features
