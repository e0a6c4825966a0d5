#include "training_data.hpp"

#include "debias/base/error.hpp"
#include "debias/io/store.hpp"
#include "inputs.hpp"
#include "stage_common.hpp"
#include "store_layout.hpp"

namespace debias::pipeline {

SequenceData load_sequence_data(const Job& job, const std::string& seq, bool with_errors) {
  std::set<std::string> needed;
  for (const auto& [dof, feature] : job.cv.features) needed.insert(feature);
  return load_sequence_data(job, seq, with_errors, needed, job.cv.inputs, job.cv.input_smoothing, job.cv.slow_inputs);
}

SequenceData load_sequence_data(const Job& job, const std::string& seq, bool with_errors,
                                const std::set<std::string>& features, InputWindow window, int smoothing,
                                int slow_average) {
  io::H5Store store(job.store_path(seq), io::H5Store::Mode::kRead);
  if (!store.is_complete(kExtract, job.hash("extract", seq))) {
    throw InputError("sequence " + seq + ": " + store.path().string() + " has no complete extract stage for this job");
  }
  SequenceData d;
  d.name = seq;
  for (const auto& f : features) {
    const Eigen::MatrixXd all = read_frame_inputs(store, f, seq);
    d.frames = static_cast<std::size_t>(all.rows());
    if (all.rows() <= job.kappa) {
      throw InputError("sequence " + seq + ": " + std::to_string(all.rows()) +
                       " frames, fewer than kappa + 1 = " + std::to_string(job.kappa + 1));
    }
    d.inputs[f] = window_inputs(all, job.kappa, window, smoothing, slow_average);
  }
  d.odometry = read_odometry(job, seq);
  d.window_length = window_lengths(d.odometry, job.kappa);
  if (d.window_length.size() != static_cast<Eigen::Index>(d.frames) - job.kappa) {
    throw InputError("sequence " + seq + ": the odometry has " + std::to_string(d.window_length.size() + job.kappa) +
                     " poses but the extract stage " + std::to_string(d.frames) + " frames");
  }
  if (with_errors) {
    if (!store.is_complete(kErrors, job.hash("errors", seq))) {
      throw InputError("sequence " + seq + ": no complete errors stage in " + store.path().string());
    }
    d.xi = store.read_matrix(kErrors + "/xi");
  }
  return d;
}

Eigen::VectorXd window_lengths(const geometry::Trajectory& odometry, int kappa) {
  const auto n = static_cast<Eigen::Index>(odometry.size());
  Eigen::VectorXd out = Eigen::VectorXd::Zero(std::max<Eigen::Index>(0, n - kappa));
  for (Eigen::Index tau = kappa; tau < n; ++tau) {
    const auto a = static_cast<std::size_t>(tau - kappa), b = static_cast<std::size_t>(tau);
    // |t_b - t_a| rotated into b: the translation of T_b^-1 T_a, without forming the product.
    out(tau - kappa) = (odometry[a].block<3, 1>(0, 3) - odometry[b].block<3, 1>(0, 3)).norm();
  }
  return out;
}

void attach_trajectories(const SequenceSource& source, SequenceData& d) {
  d.ground_truth = source.ground_truth_velodyne();
  d.Tr = source.Tr();
}

void stack(const std::vector<const SequenceData*>& parts, const std::string& feature, int dof, Eigen::MatrixXd& X,
           Eigen::VectorXd& y) {
  Eigen::Index rows = 0, cols = 0;
  for (const auto* p : parts) {
    rows += p->inputs.at(feature).rows();
    cols = p->inputs.at(feature).cols();
  }
  X.resize(rows, cols);
  y.resize(rows);
  Eigen::Index at = 0;
  for (const auto* p : parts) {
    const auto& in = p->inputs.at(feature);
    X.middleRows(at, in.rows()) = in;
    if (p->xi.size() > 0) y.segment(at, in.rows()) = p->xi.col(dof);
    at += in.rows();
  }
}

void stack_training(const std::vector<const SequenceData*>& parts, const std::string& feature, int dof,
                    double target_clip, Eigen::MatrixXd& X, Eigen::VectorXd& y) {
  stack(parts, feature, dof, X, y);
  y = clip_targets(y, target_clip);
}

}  // namespace debias::pipeline
