#pragma once
// The keypoint type every later stage consumes (odometry, features, map).
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace debias::cloud {

/// Bit flags of a keypoint.
///
/// A keypoint is kept when `kIntensity` is set, or when `kPlanar` is set and `kGround` is not
/// (paper, "Point-cloud downsampling": ground points are ignored when selecting planar points).
/// `kPlanar` describes the surface, not the reason for keeping: a ground point kept for its
/// intensity (a lane marking) is still flagged planar when its neighbourhood is, so it can be
/// matched point-to-plane and counted by the normal features.
///
/// `kGroundSample` marks the keypoints that are not the paper's: ground points added for the
/// odometry (ExtractionConfig::ground_samples), which needs upward-facing planes to fix z, roll
/// and pitch. They come after all of the paper's keypoints in a KeypointCloud, so those stay
/// exactly what the paper's rule selects; code that must see only the paper's keypoints (the
/// GP features) skips them (Keypoint::paper(), paper_keypoints()).
enum KeypointFlags : std::uint8_t {
  kPlanar = 1,        ///< (l1 + l2 + l3) / l1 > eps_p: the neighbourhood is a plane
  kIntensity = 2,     ///< I r^2 > eps_I
  kGround = 4,        ///< classified as ground
  kGroundSample = 8,  ///< added ground point, not selected by the paper's rule (also kGround, kPlanar)
};
/// The flags as the stores' `convention` attribute and schemas/store.md spell them.
inline constexpr const char* kKeypointFlagsDoc = "1 planar, 2 intensity, 4 ground, 8 ground sample";

/// Keypoint::laser when the scan's ring structure is unknown.
inline constexpr std::uint16_t kUnknownLaser = 0xFFFF;

/// A keypoint in the sensor frame of its scan.
struct Keypoint {
  Eigen::Vector3f position = Eigen::Vector3f::Zero();  ///< metres, sensor frame
  Eigen::Vector3f normal = Eigen::Vector3f::UnitZ();   ///< unit normal of the neighbourhood (smallest eigenvector),
                                                       ///< oriented toward the sensor
  float planarity = 0.0F;  ///< (l1 + l2 + l3) / l1 of the k-neighbour covariance (0 when it has too few neighbours)
  float normalized_intensity = 0.0F;  ///< I r^2
  float time = 0.0F;                  ///< seconds relative to the frame stamp (0 when the scan has none)
  std::uint8_t flags = 0;             ///< KeypointFlags
  std::uint32_t index = 0;            ///< index of the point in its io::Scan
  /// The laser that measured it: its ring counted from the bottom (0 the lowest), from the scan's
  /// point order (RangeImage::ring_ordered); kUnknownLaser when the order does not give rings.
  std::uint16_t laser = kUnknownLaser;

  [[nodiscard]] bool planar() const { return (flags & kPlanar) != 0; }
  [[nodiscard]] bool ground() const { return (flags & kGround) != 0; }
  [[nodiscard]] bool intensity() const { return (flags & kIntensity) != 0; }
  /// Selected by the paper's rule (not an added ground sample).
  [[nodiscard]] bool paper() const { return (flags & kGroundSample) == 0; }
};

/// The keypoints of one frame: the paper's in the order of the scan's points, then the added
/// ground samples (if any), also in scan order.
struct KeypointCloud {
  std::vector<Keypoint> points;
  bool has_times = false;         ///< true when keypoints carry per-point times
  std::size_t input_points = 0;   ///< points of the scan they were selected from
  std::size_t ground_points = 0;  ///< points of the scan classified as ground

  [[nodiscard]] std::size_t size() const { return points.size(); }
  [[nodiscard]] bool empty() const { return points.empty(); }
};

/// The cloud without its added ground samples: exactly the paper's keypoints.
[[nodiscard]] inline KeypointCloud paper_keypoints(const KeypointCloud& cloud) {
  KeypointCloud out;
  out.has_times = cloud.has_times;
  out.input_points = cloud.input_points;
  out.ground_points = cloud.ground_points;
  out.points.reserve(cloud.points.size());
  for (const Keypoint& k : cloud.points) {
    if (k.paper()) out.points.push_back(k);
  }
  return out;
}

}  // namespace debias::cloud
