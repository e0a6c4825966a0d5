#pragma once
// Hyperparameter search: Ceres LBFGS on log parameters, restarts as TBB tasks.
#include <Eigen/Core>
#include <functional>
#include <optional>
#include <vector>

#include "debias/gp/hyperparameters.hpp"

namespace debias::gp::detail {

/// The objective in optimizer coordinates theta = [log l, log sf, log(sn - floor)]:
///   J(theta) = lml(h(theta)) - 1/2 sum_d (log l_d - prior_mean_d)^2 / prior_sd^2.
struct Objective {
  using Lml = std::function<std::optional<double>(const Hyperparameters&, Eigen::VectorXd*)>;
  /// Must be thread safe (called from several restarts at once).
  Lml lml;
  /// If set, each start calls it once for an lml of its own (that may keep buffers between its
  /// calls, which are sequential); `lml` is then unused.
  std::function<Lml()> make_lml;
  double noise_floor = 0.0;    ///< sn >= noise_floor (same units as the data given to lml)
  double prior_sd = 0.0;       ///< 0 = no prior
  Eigen::VectorXd prior_mean;  ///< log l_d prior centre
};

struct OptimResult {
  Hyperparameters h;
  double lml = 0.0;        ///< lml at h (without the prior)
  double objective = 0.0;  ///< lml + log prior
  int iterations = 0;
  int evaluations = 0;
  bool ok = false;
};

OptimResult optimize_from(const Objective& obj, const Hyperparameters& start, int max_iterations);

/// One optimization per start; the best objective wins (ties: lowest index). Same result
/// whether run in parallel or serially.
OptimResult optimize_restarts(const Objective& obj, const std::vector<Hyperparameters>& starts, int max_iterations,
                              bool parallel);

}  // namespace debias::gp::detail
