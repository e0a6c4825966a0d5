#include "debias/io/rosbag.hpp"
#include "text_parse.hpp"

#include <geometry_msgs/PoseStamped.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/PointCloud2.h>
#include <spdlog/spdlog.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <mutex>

#include "debias/base/error.hpp"

namespace debias::io {
namespace {

using detail::quoted;

// rosbag throws its own exceptions (rosbag::BagException, ros::Exception) for a file that is
// not a bag, is truncated or is encrypted; each becomes an InputError naming the bag.
template <class F>
auto guarded(const fs::path& bag, const std::string& what, F f) {
  try {
    return f();
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError("bag " + quoted(bag) + ": " + what + ": " + e.what());
  }
}

void open_bag(rosbag::Bag& bag, const fs::path& path) {
  if (!fs::exists(path)) throw InputError("bag " + quoted(path) + " does not exist");
  guarded(path, "cannot open it as a ROS 1 bag", [&] {
    bag.open(path.string(), rosbag::bagmode::Read);
    return 0;
  });
}

// The topics of a bag with their types, "a (type), b (type)", for errors.
std::string topic_list(const rosbag::Bag& bag) {
  rosbag::View all(bag);
  std::string out;
  for (const auto* c : all.getConnections()) {
    const std::string item = c->topic + " (" + c->datatype + ")";
    if (out.find(item) == std::string::npos) out += (out.empty() ? "" : ", ") + item;
  }
  return out.empty() ? "none" : out;
}

// The one datatype of `topic` in the bag; InputError when the topic is absent.
std::string topic_type(const rosbag::Bag& bag, const fs::path& path, const std::string& topic) {
  rosbag::View view(bag, rosbag::TopicQuery(topic));
  if (view.getConnections().empty()) {
    throw InputError("bag " + quoted(path) + " has no topic '" + topic + "' (topics: " + topic_list(bag) + ")");
  }
  return view.getConnections().front()->datatype;
}

CloudLayout layout_of(const sensor_msgs::PointCloud2& m) {
  CloudLayout l;
  l.width = m.width;
  l.height = m.height;
  l.point_step = m.point_step;
  l.row_step = m.row_step;
  l.big_endian = m.is_bigendian != 0;
  for (const auto& f : m.fields) l.fields.push_back({f.name, f.offset, f.datatype, f.count});
  return l;
}

// ros::Time::toSec multiplies the nanoseconds by 1e-9, which is not the nearest double to the
// stamp; dividing by 1e9 is (for whole seconds), so a stamp written from a times file reads back
// as the same double strtod gives for it.
double seconds(const ros::Time& t) { return static_cast<double>(t.sec) + static_cast<double>(t.nsec) / 1e9; }

double median_period(const std::vector<double>& times) {
  if (times.size() < 2) return 0.1;
  std::vector<double> dt(times.size() - 1);
  for (std::size_t k = 1; k < times.size(); ++k) dt[k - 1] = times[k] - times[k - 1];
  std::nth_element(dt.begin(), dt.begin() + static_cast<long>(dt.size() / 2), dt.end());
  return dt[dt.size() / 2];
}

}  // namespace

struct BagSequence::Impl {
  fs::path path;
  std::string topic;
  rosbag::Bag bag;
  /// Each frame's bag (receive) time and its rank among the topic's messages of that time:
  /// what finds it again without walking the bag from the start.
  std::vector<ros::Time> bag_times;
  std::vector<std::size_t> rank;
  mutable std::mutex mutex;

  [[nodiscard]] std::string where(std::size_t frame) const {
    return "bag " + quoted(path) + " topic " + topic + " message " + std::to_string(frame);
  }
  [[nodiscard]] sensor_msgs::PointCloud2::ConstPtr message(std::size_t frame) const {
    const std::lock_guard<std::mutex> lock(mutex);
    return guarded(path, "reading message " + std::to_string(frame) + " of " + topic, [&] {
      rosbag::View view(bag, rosbag::TopicQuery(topic), bag_times[frame], bag_times[frame]);
      std::size_t k = 0;
      for (const auto& m : view) {
        if (k++ != rank[frame]) continue;
        auto cloud = m.instantiate<sensor_msgs::PointCloud2>();
        if (cloud) return cloud;
        break;
      }
      throw InputError(where(frame) + " could not be read again as a sensor_msgs/PointCloud2");
    });
  }
};

BagSequence::BagSequence(std::string name, const BagOptions& options)
    : name_(std::move(name)), impl_(std::make_unique<Impl>()), point_times_(options.point_times) {
  Impl& I = *impl_;
  I.path = options.bag;
  I.topic = options.topic;
  open_bag(I.bag, I.path);
  const std::string type = topic_type(I.bag, I.path, I.topic);
  if (type != "sensor_msgs/PointCloud2") {
    throw InputError("bag " + quoted(I.path) + " topic '" + I.topic + "' is of type " + type +
                     ", not sensor_msgs/PointCloud2");
  }
  sensor_msgs::PointCloud2::ConstPtr first;
  guarded(I.path, "reading topic " + I.topic, [&] {
    rosbag::View view(I.bag, rosbag::TopicQuery(I.topic));
    for (const auto& m : view) {
      const auto cloud = m.instantiate<sensor_msgs::PointCloud2>();
      const std::size_t k = times_.size();
      if (!cloud) throw InputError(I.where(k) + " is not a sensor_msgs/PointCloud2");
      const double t = seconds(cloud->header.stamp);
      if (!times_.empty() && t <= times_.back()) {
        throw InputError(I.where(k) + ": header stamp " + std::to_string(t) + " does not increase (previous " +
                         std::to_string(times_.back()) + ")");
      }
      const ros::Time bag_time = m.getTime();
      I.rank.push_back(!I.bag_times.empty() && I.bag_times.back() == bag_time ? I.rank.back() + 1 : 0);
      I.bag_times.push_back(bag_time);
      times_.push_back(t);
      if (!first) first = cloud;
    }
    return 0;
  });
  if (times_.empty()) throw InputError("bag " + quoted(I.path) + " topic '" + I.topic + "' has no messages");
  if (!point_times_.enabled) return;
  const DecodedCloud decoded =
      decode_cloud(layout_of(*first), first->data.data(), first->data.size(), I.where(0), point_times_);
  if (decoded.raw_times.empty()) {
    point_times_.enabled = false;
    return;
  }
  point_times_ = resolve_point_times(point_times_, decoded, median_period(times_), I.where(0));
  for (double& t : times_) t += point_times_.shift;
  spdlog::info("sequence {}: per-point times from field '{}' in {}, {}", name_, decoded.time_field,
               to_string(point_times_.unit),
               point_times_.reference == TimeReference::kSweepStart ? "from the sweep's start" : "from the stamp");
}

BagSequence::~BagSequence() = default;

Scan BagSequence::read_scan(std::size_t frame) const {
  const auto cloud = impl_->message(frame);
  const std::string where = impl_->where(frame);
  DecodedCloud c = decode_cloud(layout_of(*cloud), cloud->data.data(), cloud->data.size(), where, point_times_);
  if (point_times_.enabled) convert_point_times(c, point_times_, where);
  return std::move(c.scan);
}

StampedTrajectory read_bag_poses(const fs::path& path, const std::string& topic) {
  rosbag::Bag bag;
  open_bag(bag, path);
  const std::string type = topic_type(bag, path, topic);
  if (type != "geometry_msgs/PoseStamped" && type != "nav_msgs/Odometry") {
    throw InputError("bag " + quoted(path) + " topic '" + topic + "' is of type " + type +
                     ", not geometry_msgs/PoseStamped or nav_msgs/Odometry");
  }
  StampedTrajectory out;
  guarded(path, "reading topic " + topic, [&] {
    rosbag::View view(bag, rosbag::TopicQuery(topic));
    for (const auto& m : view) {
      const std::string at = "bag " + quoted(path) + " topic " + topic + " message " + std::to_string(out.times.size());
      ros::Time stamp;
      geometry_msgs::Pose pose;
      if (const auto p = m.instantiate<geometry_msgs::PoseStamped>()) {
        stamp = p->header.stamp;
        pose = p->pose;
      } else if (const auto o = m.instantiate<nav_msgs::Odometry>()) {
        stamp = o->header.stamp;
        pose = o->pose.pose;
      } else {
        throw InputError(at + " is neither a PoseStamped nor an Odometry message");
      }
      const double t = seconds(stamp);
      if (!out.times.empty() && t <= out.times.back()) {
        throw InputError(at + ": header stamp " + std::to_string(t) + " does not increase (previous " +
                         std::to_string(out.times.back()) + ")");
      }
      Eigen::Quaterniond q(pose.orientation.w, pose.orientation.x, pose.orientation.y, pose.orientation.z);
      if (!(std::abs(q.norm() - 1.0) <= 1e-3)) {
        throw InputError(at + ": the orientation quaternion has norm " + std::to_string(q.norm()) + ", not 1");
      }
      q.normalize();
      out.times.push_back(t);
      out.poses.push_back(
          geometry::make_pose(q.toRotationMatrix(), geometry::Vec3(pose.position.x, pose.position.y, pose.position.z)));
    }
    return 0;
  });
  if (out.times.empty()) throw InputError("bag " + quoted(path) + " topic '" + topic + "' has no messages");
  return out;
}

}  // namespace debias::io
