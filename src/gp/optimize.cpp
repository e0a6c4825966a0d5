#include "optimize.hpp"

#include <ceres/gradient_problem.h>
#include <ceres/gradient_problem_solver.h>
#include <spdlog/spdlog.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <limits>
#include <utility>

namespace debias::gp::detail {

namespace {

Hyperparameters from_theta(const double* theta, int size, double floor) {
  Hyperparameters h;
  const int d = size - 2;
  h.log_length = Eigen::Map<const Eigen::VectorXd>(theta, d);
  h.log_sf = theta[d];
  h.log_sn = std::log(floor + std::exp(theta[d + 1]));
  return h;
}

// Ceres minimizes, so the cost is -J(theta).
class NegativeObjective final : public ceres::FirstOrderFunction {
 public:
  NegativeObjective(const Objective& obj, Objective::Lml lml, int size)
      : obj_(obj), lml_(std::move(lml)), size_(size) {}
  bool Evaluate(const double* theta, double* cost, double* gradient) const override {
    ++evaluations_;
    const Hyperparameters h = from_theta(theta, size_, obj_.noise_floor);
    Eigen::VectorXd g;
    const auto lml = lml_(h, gradient != nullptr ? &g : nullptr);
    if (!lml || !std::isfinite(*lml)) return false;  // Ceres' line search backs off
    const int d = size_ - 2;
    double J = *lml;
    if (obj_.prior_sd > 0.0) {
      const Eigen::VectorXd r = h.log_length - obj_.prior_mean;
      const double v = obj_.prior_sd * obj_.prior_sd;
      J -= 0.5 * r.squaredNorm() / v;
      if (gradient != nullptr) g.head(d) -= r / v;
    }
    *cost = -J;
    if (gradient != nullptr) {
      // d log sn / d theta_n = exp(theta_n) / sn
      g(d + 1) *= std::exp(theta[d + 1] - h.log_sn);
      if (!g.allFinite()) return false;
      Eigen::Map<Eigen::VectorXd>(gradient, size_) = -g;
    }
    return true;
  }
  int NumParameters() const override { return size_; }
  [[nodiscard]] int evaluations() const { return evaluations_; }

 private:
  const Objective& obj_;
  Objective::Lml lml_;
  int size_;
  mutable int evaluations_ = 0;  // one object per start, so no sharing between threads
};

}  // namespace

OptimResult optimize_from(const Objective& obj, const Hyperparameters& start, int max_iterations) {
  const int size = start.size();
  Eigen::VectorXd theta = start.pack();
  const double sn0 = std::exp(start.log_sn);
  // Starts below the floor are moved just above it.
  theta(size - 1) = std::log(std::max(sn0 - obj.noise_floor, 1e-3 * std::max(obj.noise_floor, 1e-12)));

  ceres::GradientProblemSolver::Options options;
  options.line_search_direction_type = ceres::LBFGS;
  options.max_num_iterations = max_iterations;
  // Close to scipy L-BFGS-B's defaults as sklearn uses them (factr 1e7 ~ 2e-9 relative, pgtol 1e-5).
  options.function_tolerance = 1e-9;
  options.gradient_tolerance = 1e-5;
  options.parameter_tolerance = 1e-9;
  options.logging_type = ceres::SILENT;
  options.minimizer_progress_to_stdout = false;
  const Objective::Lml lml_fn = obj.make_lml ? obj.make_lml() : obj.lml;
  auto* function = new NegativeObjective(obj, lml_fn, size);  // owned by the problem
  ceres::GradientProblem problem(function);
  ceres::GradientProblemSolver::Summary summary;
  ceres::Solve(options, problem, theta.data(), &summary);

  OptimResult res;
  res.h = from_theta(theta.data(), size, obj.noise_floor);
  res.iterations = static_cast<int>(summary.iterations.size());
  res.evaluations = function->evaluations();
  res.ok = summary.IsSolutionUsable() && std::isfinite(summary.final_cost);
  res.objective = res.ok ? -summary.final_cost : -std::numeric_limits<double>::infinity();
  const auto lml = lml_fn(res.h, nullptr);
  res.lml = lml ? *lml : -std::numeric_limits<double>::infinity();
  if (!lml) res.ok = false;
  spdlog::debug("gp: start done after {} iterations ({} evaluations), J = {:.6f}, {}", res.iterations, res.evaluations,
                res.objective, summary.message);
  return res;
}

OptimResult optimize_restarts(const Objective& obj, const std::vector<Hyperparameters>& starts, int max_iterations,
                              bool parallel) {
  std::vector<OptimResult> results(starts.size());
  auto run = [&](std::size_t i) { results[i] = optimize_from(obj, starts[i], max_iterations); };
  if (parallel) {
    tbb::parallel_for(std::size_t{0}, starts.size(), run);
  } else {
    for (std::size_t i = 0; i < starts.size(); ++i) run(i);
  }
  std::size_t best = 0;
  for (std::size_t i = 1; i < results.size(); ++i) {
    if (results[i].ok && (!results[best].ok || results[i].objective > results[best].objective)) best = i;
  }
  return results[best];
}

}  // namespace debias::gp::detail
