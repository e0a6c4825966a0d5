#include "debias/pipeline/dataset.hpp"

#include <Eigen/Geometry>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <sstream>

#include "dataset_sources.hpp"
#include "debias/io/kitti.hpp"
#include "debias/io/tum.hpp"
#include "debias/sim/simulator.hpp"
#include "debias/sim/trajectory.hpp"
#include "digest.hpp"

namespace debias::pipeline {

std::string file_identity(const fs::path& file, const fs::path& root) {
  std::error_code ec;
  const std::string name = file.lexically_relative(root).string();
  const auto size = fs::file_size(file, ec);
  if (ec) return name + " missing";
  const auto mtime = fs::last_write_time(file, ec).time_since_epoch().count();
  return name + " " + std::to_string(size) + " " + std::to_string(mtime);
}

std::string content_identity(const fs::path& file, const fs::path& root) {
  const std::string name = file.lexically_relative(root).string();
  std::ifstream in(file, std::ios::binary);
  if (!in) return name + " missing";
  std::ostringstream text;
  text << in.rdbuf();
  return name + " " + std::to_string(text.str().size()) + " " + digest(text.str());
}

namespace {

class KittiSource final : public SequenceSource {
 public:
  KittiSource(const DatasetSpec& spec, const std::string& name, bool use_ground_truth)
      : seq_(spec.root, name, spec.Tr), vertical_deg_(spec.vertical_angle_correction_deg) {
    n_ = spec.max_frames > 0 ? std::min(spec.max_frames, seq_.size()) : seq_.size();
    identity_ = identity(spec.root, name, use_ground_truth);
    times_.assign(seq_.times().begin(), seq_.times().begin() + static_cast<long>(n_));
    if (use_ground_truth && seq_.has_ground_truth()) {
      gt_.assign(seq_.ground_truth_velodyne().begin(), seq_.ground_truth_velodyne().begin() + static_cast<long>(n_));
    }
  }
  const std::string& name() const override { return seq_.name(); }
  std::size_t size() const override { return n_; }
  io::Scan scan(std::size_t frame) const override {
    io::Scan s = seq_.read_scan(frame);
    if (vertical_deg_ != 0.0) correct_vertical_angle(s, vertical_deg_);
    return s;
  }
  const std::vector<double>& times() const override { return times_; }
  bool has_ground_truth() const override { return !gt_.empty(); }
  const geometry::Trajectory& ground_truth_velodyne() const override { return gt_; }
  const geometry::Mat4& Tr() const override { return seq_.calib().Tr; }
  std::string input_identity() const override { return identity_; }

 private:
  [[nodiscard]] std::string identity(const fs::path& root, const std::string& name, bool use_ground_truth) const {
    std::string text;
    for (std::size_t f = 0; f < n_; ++f) text += file_identity(seq_.scan_path(f), root) + "\n";
    const fs::path dir = root / "sequences" / name;
    text += content_identity(dir / "calib.txt", root) + "\n" + content_identity(dir / "times.txt", root) + "\n";
    if (use_ground_truth) text += content_identity(root / "poses" / (name + ".txt"), root) + "\n";
    return digest(text);
  }

  io::KittiSequence seq_;
  double vertical_deg_;
  std::size_t n_ = 0;
  std::vector<double> times_;
  geometry::Trajectory gt_;
  std::string identity_;
};

class SimSource final : public SequenceSource {
 public:
  SimSource(const DatasetSpec& spec, const SimSequenceSpec& seq) : name_(seq.name) {
    sim::SimTrajectory traj = seq.poses
                                  ? sim::load_kitti_trajectory(*seq.poses, seq.calib, std::nullopt, seq.max_frames)
                                  : sim::builtin_path(seq.path);
    if (seq.max_frames > 0 && traj.T_w_s.size() > seq.max_frames) {
      traj.T_w_s.resize(seq.max_frames);
      traj.times.resize(seq.max_frames);
    }
    Tr_ = traj.calib.Tr;
    times_ = traj.times;
    // The scans see the world from the simulator's poses; the ground truth is the same motion
    // seen from frame 0, where the odometry starts.
    if (seq.ground_truth) gt_ = sim::from_first_pose(traj.T_w_s);
    config_ = spec.sim;
    config_.world = seq.world;
    config_.world_seed = seq.world_seed;
    poses_ = std::move(traj.T_w_s);
    if (seq.poses) identity_ = digest(content_identity(*seq.poses, seq.poses->parent_path()));
    if (seq.calib) identity_ += digest(content_identity(*seq.calib, seq.calib->parent_path()));
  }
  const std::string& name() const override { return name_; }
  std::size_t size() const override { return poses_.size(); }
  io::Scan scan(std::size_t frame) const override { return simulator().frame(frame); }
  const std::vector<double>& times() const override { return times_; }
  bool has_ground_truth() const override { return !gt_.empty(); }
  const geometry::Trajectory& ground_truth_velodyne() const override { return gt_; }
  const geometry::Mat4& Tr() const override { return Tr_; }
  std::string input_identity() const override { return identity_; }

 private:
  // The world is built on the first scan asked for: stages that only read the store
  // (odometry, cv, report) never pay for it.
  const sim::Simulator& simulator() const {
    std::call_once(built_, [&] { sim_ = std::make_unique<sim::Simulator>(config_, poses_, times_); });
    return *sim_;
  }

  std::string name_;
  sim::SimConfig config_;
  geometry::Trajectory poses_;
  mutable std::once_flag built_;
  mutable std::unique_ptr<sim::Simulator> sim_;
  geometry::Mat4 Tr_ = geometry::Mat4::Identity();
  std::vector<double> times_;
  geometry::Trajectory gt_;
  std::string identity_;
};

}  // namespace

void write_trajectory_files(const fs::path& dir, const SequenceSource& seq, const geometry::Trajectory& T_w_velo) {
  const geometry::Trajectory cam = io::velodyne_to_camera(T_w_velo, seq.Tr());
  io::write_poses(dir / (seq.name() + ".txt"), cam);
  io::write_tum(dir / (seq.name() + ".tum"), seq.times(), cam);
}

void correct_vertical_angle(io::Scan& scan, double degrees) {
  const double angle = degrees * M_PI / 180.0;
  for (auto& p : scan.points) {
    const Eigen::Vector3d v(p.x, p.y, p.z);
    const Eigen::Vector3d axis = v.cross(Eigen::Vector3d::UnitZ());
    if (axis.norm() < 1e-9) continue;
    const Eigen::Vector3d r = Eigen::AngleAxisd(angle, axis.normalized()) * v;
    p.x = static_cast<float>(r.x());
    p.y = static_cast<float>(r.y());
    p.z = static_cast<float>(r.z());
  }
}

std::vector<std::shared_ptr<SequenceSource>> open_sequences(const Job& job) {
  std::vector<std::shared_ptr<SequenceSource>> out;
  const auto& d = job.dataset;
  if (d.kind == DatasetSpec::Kind::kKitti) {
    for (const auto& s : d.sequences) out.push_back(std::make_shared<KittiSource>(d, s, true));
    for (const auto& s : d.test_sequences) out.push_back(std::make_shared<KittiSource>(d, s, false));
  } else if (d.kind == DatasetSpec::Kind::kFolder) {
    for (const auto& s : d.folder_sequences) out.push_back(open_folder_sequence(d, s));
  } else if (d.kind == DatasetSpec::Kind::kRosbag) {
    for (const auto& s : d.bag_sequences) out.push_back(open_bag_sequence(d, s));
  } else {
    for (const auto& s : d.sim_sequences) out.push_back(std::make_shared<SimSource>(d, s));
  }
  return out;
}

}  // namespace debias::pipeline
