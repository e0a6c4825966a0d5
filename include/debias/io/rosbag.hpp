#pragma once
// ROS 1 bags (Debian's librosbag-dev): the clouds of one sensor_msgs/PointCloud2 topic as frames,
// read one message at a time (the bag is never loaded whole), and stamped poses of a
// geometry_msgs/PoseStamped or nav_msgs/Odometry topic.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "debias/io/point_fields.hpp"
#include "debias/io/scan.hpp"
#include "debias/io/tum.hpp"

namespace debias::io {

namespace fs = std::filesystem;

struct BagOptions {
  fs::path bag;
  std::string topic;  ///< sensor_msgs/PointCloud2
  PointTimeOptions point_times;
};

/// Validated on open (the topic exists with type sensor_msgs/PointCloud2, its header stamps
/// increase); the first cloud resolves the per-point times' unit and reference.
class BagSequence {
 public:
  BagSequence(std::string name, const BagOptions& options);
  ~BagSequence();
  BagSequence(const BagSequence&) = delete;
  BagSequence& operator=(const BagSequence&) = delete;

  [[nodiscard]] const std::string& name() const { return name_; }
  [[nodiscard]] std::size_t size() const { return times_.size(); }
  /// Header stamps in seconds (mid-sweep: plus half a frame period when the per-point times
  /// are measured from the sweep's start).
  [[nodiscard]] const std::vector<double>& times() const { return times_; }
  [[nodiscard]] const PointTimeOptions& point_times() const { return point_times_; }
  /// Cloud `frame` of the topic; thread-safe (the bag is read under a lock, decoded outside it).
  [[nodiscard]] Scan read_scan(std::size_t frame) const;

 private:
  struct Impl;
  std::string name_;
  std::unique_ptr<Impl> impl_;
  std::vector<double> times_;
  PointTimeOptions point_times_;
};

/// The poses of a geometry_msgs/PoseStamped or nav_msgs/Odometry topic by their header stamps.
/// InputError naming the bag and topic when it is missing, of another type or its stamps do not
/// increase.
StampedTrajectory read_bag_poses(const fs::path& bag, const std::string& topic);

}  // namespace debias::io
