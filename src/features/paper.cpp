// The paper's two feature sets (section "Input features") and a close variant.
#include <cmath>
#include <numbers>

#include "debias/features/registry.hpp"

namespace debias::features {
namespace {

int azimuth_slice(const Eigen::Vector3f& p, int slices) {
  double az = std::atan2(static_cast<double>(p.y()), static_cast<double>(p.x()));
  if (az < 0.0) az += 2.0 * std::numbers::pi;
  const int s = static_cast<int>(az / (2.0 * std::numbers::pi) * slices);
  return s < slices ? s : slices - 1;  // az == 2 pi after rounding
}

Eigen::VectorXd azimuth_counts(const cloud::KeypointCloud& cloud, bool vertical_only) {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(16);
  if (cloud.empty()) return x;
  for (const auto& kp : cloud.points) {
    if (!kp.planar()) continue;
    if (vertical_only && !(std::fabs(static_cast<double>(kp.normal.z())) > kVerticalNormalCos)) continue;
    x(azimuth_slice(kp.position, 16)) += 1.0;
  }
  return x / static_cast<double>(cloud.size());
}

}  // namespace

Eigen::VectorXd normals3(const cloud::KeypointCloud& cloud) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  if (cloud.empty()) return sum;
  for (const auto& kp : cloud.points) {
    if (kp.planar()) sum += kp.normal.cast<double>().cwiseAbs();
  }
  return sum / static_cast<double>(cloud.size());
}

Eigen::VectorXd azimuth16(const cloud::KeypointCloud& cloud) { return azimuth_counts(cloud, true); }

Eigen::VectorXd planar_azimuth16(const cloud::KeypointCloud& cloud) { return azimuth_counts(cloud, false); }

}  // namespace debias::features
