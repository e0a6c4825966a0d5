#pragma once
// The keypoint type every later stage consumes (odometry, features, map).
#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace debias::cloud {

/// Bit flags of a keypoint.
enum KeypointFlags : std::uint8_t {
  kPlanar = 1,     ///< selected because (l1 + l2 + l3) / l1 > eps_p (off the ground)
  kIntensity = 2,  ///< selected because I r^2 > eps_I
  kGround = 4,     ///< classified as ground
};

/// A keypoint in the sensor frame of its scan.
struct Keypoint {
  Eigen::Vector3f position = Eigen::Vector3f::Zero();  ///< metres, sensor frame
  Eigen::Vector3f normal = Eigen::Vector3f::UnitZ();   ///< unit normal of the neighbourhood (smallest eigenvector)
  float planarity = 0.0F;            ///< (l1 + l2 + l3) / l1 of the k-neighbour covariance
  float normalized_intensity = 0.0F; ///< I r^2
  float time = 0.0F;                 ///< seconds relative to the frame stamp (0 when the scan has none)
  std::uint8_t flags = 0;            ///< KeypointFlags

  [[nodiscard]] bool planar() const { return (flags & kPlanar) != 0; }
  [[nodiscard]] bool ground() const { return (flags & kGround) != 0; }
};

/// The keypoints of one frame.
struct KeypointCloud {
  std::vector<Keypoint> points;
  bool has_times = false;             ///< true when keypoints carry per-point times
  std::size_t input_points = 0;       ///< points of the scan they were selected from
  std::size_t ground_points = 0;      ///< points of the scan classified as ground
};

}  // namespace debias::cloud
