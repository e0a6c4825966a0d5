#pragma once
// (features, kappa-window error) pairs of one sequence, as the GP sees them.
#include <Eigen/Core>
#include <set>
#include <string>

#include "debias/geometry/se3.hpp"
#include "debias/pipeline/dataset.hpp"
#include "debias/pipeline/job.hpp"

namespace debias::pipeline {

struct SequenceData {
  std::string name;
  std::size_t frames = 0;
  /// Inputs for the frames tau = kappa..N-1, per feature set name.
  std::map<std::string, Eigen::MatrixXd> inputs;
  /// xi_err rows for tau = kappa..N-1 (empty without ground truth).
  Eigen::MatrixXd xi;
  /// Per window tau = kappa..N-1: how far the odometry moved over it, |t| of T_odom(tau, tau-kappa)
  /// (m). Known without ground truth, so a correction may scale with it.
  Eigen::VectorXd window_length;
  /// Odometry (read with the inputs) and ground truth (T_w_velo) and velodyne -> camera, for
  /// scoring a correction with the KITTI metric (the ground truth and Tr set by
  /// attach_trajectories; empty otherwise).
  geometry::Trajectory odometry, ground_truth;
  geometry::Mat4 Tr = geometry::Mat4::Identity();
};

/// Reads what the GP needs for `seq` from its store (errors only when with_errors): the inputs
/// of every feature spec in `features` (default: the job's cv features), smoothed over `smoothing`
/// frames and windowed as `window` (default: the job's).
SequenceData load_sequence_data(const Job& job, const std::string& seq, bool with_errors);
SequenceData load_sequence_data(const Job& job, const std::string& seq, bool with_errors,
                                const std::set<std::string>& features, InputWindow window, int smoothing,
                                int slow_average);

/// |t| of T_odom(tau, tau-kappa) for tau = kappa..N-1 (see SequenceData::window_length).
Eigen::VectorXd window_lengths(const geometry::Trajectory& odometry, int kappa);

/// Adds the ground truth and Tr of `source` to `d` (its odometry came with load_sequence_data).
void attach_trajectories(const SequenceSource& source, SequenceData& d);

/// Stacks the inputs of feature set `feature` and column `dof` of xi over several sequences.
void stack(const std::vector<const SequenceData*>& parts, const std::string& feature, int dof, Eigen::MatrixXd& X,
           Eigen::VectorXd& y);

/// stack() for fitting: the pooled targets clipped by clip_targets(y, target_clip).
void stack_training(const std::vector<const SequenceData*>& parts, const std::string& feature, int dof,
                    double target_clip, Eigen::MatrixXd& X, Eigen::VectorXd& y);

}  // namespace debias::pipeline
