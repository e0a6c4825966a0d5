// `rosbag` datasets: a sensor_msgs/PointCloud2 topic of a ROS 1 bag a sequence.
#include <algorithm>

#include "dataset_sources.hpp"
#include "debias/base/error.hpp"
#include "debias/io/kitti.hpp"
#include "debias/io/rosbag.hpp"
#include "digest.hpp"

namespace debias::pipeline {
namespace {

class BagSource final : public SequenceSource {
 public:
  BagSource(const DatasetSpec& spec, const BagSequenceSpec& seq)
      : bag_(seq.name, options(spec, seq)), Tr_(spec.Tr.value_or(geometry::Mat4::Identity())) {
    io::check_Tr(Tr_, "sequence " + seq.name + ": the job's dataset.Tr");
    n_ = spec.max_frames > 0 ? std::min(spec.max_frames, bag_.size()) : bag_.size();
    times_.assign(bag_.times().begin(), bag_.times().begin() + static_cast<long>(n_));
    const fs::path bag = spec.resolve(seq.bag);
    std::string text = file_identity(bag, bag.parent_path()) + "\ntopic " + seq.topic + "\n";
    const std::string where = "sequence " + seq.name;
    if (seq.poses) {
      const fs::path poses = spec.resolve(*seq.poses);
      text += "poses " + content_identity(poses, poses.parent_path()) + "\n";
      gt_ = read_ground_truth(poses, times_, bag_.size(), Tr_, where);
    } else if (!seq.pose_topic.empty()) {
      text += "pose_topic " + seq.pose_topic + "\n";
      gt_ = ground_truth_at_times(io::read_bag_poses(bag, seq.pose_topic), times_, Tr_,
                                  "bag '" + bag.string() + "' topic " + seq.pose_topic + " for " + where);
    }
    gt_.resize(gt_.empty() ? 0 : n_);
    identity_ = digest(text);
  }
  const std::string& name() const override { return bag_.name(); }
  std::size_t size() const override { return n_; }
  io::Scan scan(std::size_t frame) const override { return bag_.read_scan(frame); }
  const std::vector<double>& times() const override { return times_; }
  bool has_ground_truth() const override { return !gt_.empty(); }
  const geometry::Trajectory& ground_truth_velodyne() const override { return gt_; }
  const geometry::Mat4& Tr() const override { return Tr_; }
  std::string input_identity() const override { return identity_; }

 private:
  static io::BagOptions options(const DatasetSpec& spec, const BagSequenceSpec& seq) {
    io::BagOptions o;
    o.bag = spec.resolve(seq.bag);
    o.topic = seq.topic;
    o.point_times = spec.point_time;
    return o;
  }

  io::BagSequence bag_;
  geometry::Mat4 Tr_;
  std::size_t n_ = 0;
  std::vector<double> times_;
  geometry::Trajectory gt_;
  std::string identity_;
};

}  // namespace

std::shared_ptr<SequenceSource> open_bag_sequence(const DatasetSpec& spec, const BagSequenceSpec& seq) {
  return std::make_shared<BagSource>(spec, seq);
}

}  // namespace debias::pipeline
