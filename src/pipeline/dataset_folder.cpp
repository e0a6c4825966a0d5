// `folder` datasets: a folder of .bin, .pcd or .ply scans a sequence.
#include <algorithm>

#include "dataset_sources.hpp"
#include "debias/base/error.hpp"
#include "debias/io/kitti.hpp"
#include "debias/io/scan_folder.hpp"
#include "debias/io/tum.hpp"
#include "digest.hpp"

namespace debias::pipeline {

namespace {

// A ground truth sampled at least every half second is interpolated between its stamps.
constexpr double kMaxGroundTruthGap = 0.5;

geometry::Trajectory from_first_frame(geometry::Trajectory gt, const geometry::Mat4& Tr) {
  if (!gt.empty() && gt.front() != geometry::Mat4::Identity()) {
    const geometry::Mat4 first_inv = geometry::se3_inverse(gt.front());
    for (auto& T : gt) T = first_inv * T;
  }
  return io::camera_to_velodyne(gt, Tr);
}

}  // namespace

geometry::Trajectory ground_truth_at_times(const io::StampedTrajectory& poses, const std::vector<double>& times,
                                           const geometry::Mat4& Tr, const std::string& where) {
  return from_first_frame(io::poses_at_times(poses, times, kMaxGroundTruthGap, where), Tr);
}

geometry::Trajectory read_ground_truth(const fs::path& file, const std::vector<double>& times, std::size_t frames,
                                       const geometry::Mat4& Tr, const std::string& where) {
  if (!fs::exists(file)) throw InputError(where + ": ground truth file '" + file.string() + "' does not exist");
  if (io::detect_pose_format(file) == io::PoseFormat::kTum) {
    return ground_truth_at_times(io::read_tum(file), times, Tr, "pose file '" + file.string() + "' for " + where);
  }
  geometry::Trajectory gt = io::read_poses(file);
  if (gt.size() != frames) {
    throw InputError("pose file '" + file.string() + "' has " + std::to_string(gt.size()) + " poses for the " +
                     std::to_string(frames) + " frames of " + where +
                     " (a KITTI pose file holds one pose a frame; a TUM file is associated by time)");
  }
  // As given, like the kitti kind's: a KITTI pose file starts at the identity already.
  return io::camera_to_velodyne(gt, Tr);
}

namespace {

class FolderSource final : public SequenceSource {
 public:
  FolderSource(const DatasetSpec& spec, const FolderSequenceSpec& seq)
      : folder_(seq.name, options(spec, seq)), Tr_(spec.Tr.value_or(geometry::Mat4::Identity())) {
    io::check_Tr(Tr_, "sequence " + seq.name + ": the job's dataset.Tr");
    n_ = spec.max_frames > 0 ? std::min(spec.max_frames, folder_.size()) : folder_.size();
    times_.assign(folder_.times().begin(), folder_.times().begin() + static_cast<long>(n_));
    std::string text;
    const fs::path root = spec.resolve(seq.scans);
    for (std::size_t f = 0; f < n_; ++f) text += file_identity(folder_.scan_path(f), root) + "\n";
    if (seq.times) text += "times " + content_identity(spec.resolve(*seq.times), root) + "\n";
    if (seq.poses) {
      const fs::path poses = spec.resolve(*seq.poses);
      text += "poses " + content_identity(poses, root) + "\n";
      gt_ = read_ground_truth(poses, times_, folder_.size(), Tr_, "sequence " + seq.name);
      gt_.resize(n_);
    }
    identity_ = digest(text);
  }
  const std::string& name() const override { return folder_.name(); }
  std::size_t size() const override { return n_; }
  io::Scan scan(std::size_t frame) const override { return folder_.read_scan(frame); }
  const std::vector<double>& times() const override { return times_; }
  bool has_ground_truth() const override { return !gt_.empty(); }
  const geometry::Trajectory& ground_truth_velodyne() const override { return gt_; }
  const geometry::Mat4& Tr() const override { return Tr_; }
  std::string input_identity() const override { return identity_; }

 private:
  static io::ScanFolderOptions options(const DatasetSpec& spec, const FolderSequenceSpec& seq) {
    io::ScanFolderOptions o;
    o.scans = spec.resolve(seq.scans);
    if (seq.times) o.times = spec.resolve(*seq.times);
    o.rate_hz = seq.rate_hz;
    o.point_times = spec.point_time;
    return o;
  }

  io::ScanFolder folder_;
  geometry::Mat4 Tr_;
  std::size_t n_ = 0;
  std::vector<double> times_;
  geometry::Trajectory gt_;
  std::string identity_;
};

}  // namespace

std::shared_ptr<SequenceSource> open_folder_sequence(const DatasetSpec& spec, const FolderSequenceSpec& seq) {
  return std::make_shared<FolderSource>(spec, seq);
}

}  // namespace debias::pipeline
