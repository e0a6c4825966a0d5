#pragma once
// (features, kappa-window error) pairs of one sequence, as the GP sees them.
#include <Eigen/Core>
#include <string>

#include "debias/pipeline/job.hpp"

namespace debias::pipeline {

struct SequenceData {
  std::string name;
  std::size_t frames = 0;
  /// Inputs for the frames tau = kappa..N-1, per feature set name.
  std::map<std::string, Eigen::MatrixXd> inputs;
  /// xi_err rows for tau = kappa..N-1 (empty without ground truth).
  Eigen::MatrixXd xi;
};

/// Reads what the GP needs for `seq` from its store (errors only when with_errors).
SequenceData load_sequence_data(const Job& job, const std::string& seq, bool with_errors);

/// Stacks the inputs of feature set `feature` and column `dof` of xi over several sequences.
void stack(const std::vector<const SequenceData*>& parts, const std::string& feature, int dof, Eigen::MatrixXd& X,
           Eigen::VectorXd& y);

}  // namespace debias::pipeline
