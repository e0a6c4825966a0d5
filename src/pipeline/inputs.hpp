#pragma once
// The GP's inputs and targets beyond a single registered feature set: a feature spec may join
// several sets with '+' ("normals3+velocity6"), draw on the odometry's own state, and be averaged
// over the kappa window; training targets may be clipped against heavy tails.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "debias/io/store.hpp"
#include "debias/pipeline/job.hpp"

namespace debias::pipeline {

/// Per-frame inputs taken from the odometry stage rather than the keypoints:
///  velocity6  the estimated body velocity [nu; omega] (m/s, rad/s) of each frame (STEAM's varpi).
const std::vector<std::string>& odometry_feature_names();

/// The parts of a feature spec ("a+b" -> {a, b}); throws InputError on an empty part or an
/// unknown name (naming it and the known ones).
std::vector<std::string> feature_parts(const std::string& spec);

/// True when every part of `spec` is in `store` (a store extracted before a set was registered
/// lacks it).
bool has_frame_inputs(const io::H5Store& store, const std::string& spec);

/// Per-frame inputs of `spec` for every frame of the sequence in `store` (N x sum of dimensions).
Eigen::MatrixXd read_frame_inputs(const io::H5Store& store, const std::string& spec, const std::string& seq);

/// Each row replaced by the mean of rows i-w/2..i+w/2 (w = width, truncated at the ends); width
/// <= 1 returns the input.
Eigen::MatrixXd centred_moving_average(const Eigen::MatrixXd& per_frame, int width);

/// Rows tau = kappa..N-1 of what the GP sees: row tau of `per_frame` (kFrame) or the mean of
/// rows tau-kappa+1..tau (kKappa), after centred_moving_average(per_frame, smoothing). With
/// slow_average > 1, each row is followed by the same features' centred moving average over
/// slow_average frames around frame tau (twice the columns).
Eigen::MatrixXd window_inputs(const Eigen::MatrixXd& per_frame, int kappa, InputWindow window, int smoothing,
                              int slow_average = 0);

/// y clipped to median +- c * 1.4826 MAD (c <= 0 or a zero MAD: unchanged).
Eigen::VectorXd clip_targets(const Eigen::VectorXd& y, double c);

}  // namespace debias::pipeline
