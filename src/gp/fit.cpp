#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <numeric>
#include <random>
#include <vector>

#include "debias/base/error.hpp"
#include "debias/gp/exact.hpp"
#include "debias/gp/model.hpp"
#include "debias/gp/vfe.hpp"
#include "optimize.hpp"

namespace debias::gp {

namespace {

double stddev(const Eigen::VectorXd& v) {
  if (v.size() < 2) return 1.0;
  return std::sqrt((v.array() - v.mean()).square().sum() / static_cast<double>(v.size() - 1));
}

std::vector<Eigen::Index> random_subset(Eigen::Index n, Eigen::Index k, std::uint64_t seed) {
  std::vector<Eigen::Index> idx(static_cast<std::size_t>(n));
  std::iota(idx.begin(), idx.end(), Eigen::Index{0});
  std::mt19937_64 rng(seed);
  // Partial Fisher-Yates with our own index draw: std::shuffle's output is library specific.
  for (Eigen::Index i = 0; i < k; ++i) {
    const auto j = i + static_cast<Eigen::Index>(rng() % static_cast<std::uint64_t>(n - i));
    std::swap(idx[static_cast<std::size_t>(i)], idx[static_cast<std::size_t>(j)]);
  }
  idx.resize(static_cast<std::size_t>(k));
  std::sort(idx.begin(), idx.end());
  return idx;
}

// Starts: MATLAB fitrgp's default (l_d = std(x_d), sf = sn = std(y)/sqrt(2)) and random draws
// around it (log l +- 1.5, log sf +- 1, log sn in [-2, +0.5] of the default).
std::vector<Hyperparameters> make_starts(const Eigen::VectorXd& log_std_x, double std_y, int count,
                                         std::uint64_t seed) {
  Hyperparameters base;
  base.log_length = log_std_x;
  base.log_sf = std::log(std_y / std::sqrt(2.0));
  base.log_sn = base.log_sf;
  std::vector<Hyperparameters> starts{base};
  std::mt19937_64 rng(seed ^ 0x9e3779b97f4a7c15ULL);
  auto unif = [&](double a, double b) { return a + (b - a) * static_cast<double>(rng() >> 11) * 0x1.0p-53; };
  for (int r = 1; r < count; ++r) {
    Hyperparameters h = base;
    for (Eigen::Index d = 0; d < h.log_length.size(); ++d) h.log_length(d) += unif(-1.5, 1.5);
    h.log_sf += unif(-1.0, 1.0);
    h.log_sn += unif(-2.0, 0.5);
    starts.push_back(h);
  }
  return starts;
}

Eigen::MatrixXd rows(const Eigen::MatrixXd& X, const std::vector<Eigen::Index>& idx) {
  Eigen::MatrixXd out(static_cast<Eigen::Index>(idx.size()), X.cols());
  for (std::size_t i = 0; i < idx.size(); ++i) out.row(static_cast<Eigen::Index>(i)) = X.row(idx[i]);
  return out;
}
Eigen::VectorXd rows(const Eigen::VectorXd& y, const std::vector<Eigen::Index>& idx) {
  Eigen::VectorXd out(static_cast<Eigen::Index>(idx.size()));
  for (std::size_t i = 0; i < idx.size(); ++i) out(static_cast<Eigen::Index>(i)) = y(idx[i]);
  return out;
}

// The VFE bound with fixed inducing inputs has a trivial optimum at sf -> 0 (everything noise)
// that a search from fitrgp's start (l = std(x)) falls into when the m inducing inputs are sparse
// in the input space (16-D: the kernel between a point and its nearest inducing input is ~0 at
// l = 1, so the bound's gradient pulls sf down before the length scales can grow). The exact GP
// on a small random subset has no such optimum and is cheap, so the restarts search it, and the
// bound is maximized once, from its best answer: better held-out fits for fewer bound evaluations
// than searching the bound from every start (results/defaults.md).
Hyperparameters exact_subset_start(const Eigen::MatrixXd& Xs, const Eigen::VectorXd& ys, const GpConfig& config,
                                   const detail::Objective& base, const std::vector<Hyperparameters>& starts) {
  const Eigen::Index n = Xs.rows();
  const Eigen::Index k = std::min<Eigen::Index>(n, config.vfe_init_subset);
  const auto idx = random_subset(n, k, config.seed + 2);
  const Eigen::MatrixXd Xi = rows(Xs, idx);
  const Eigen::VectorXd yi = rows(ys, idx);
  detail::Objective obj = base;
  obj.make_lml = [&]() -> detail::Objective::Lml {
    auto ws = std::make_shared<ExactWorkspace>();
    return [&Xi, &yi, ws](const Hyperparameters& h, Eigen::VectorXd* g) { return exact_lml(Xi, yi, h, g, ws.get()); };
  };
  const detail::OptimResult r = detail::optimize_restarts(obj, starts, config.max_iterations, config.parallel_restarts);
  spdlog::debug("gp: exact start on {} points: lml {:.4f}, {} evaluations", k, r.lml, r.evaluations);
  return r.ok ? r.h : starts.front();
}

void check_training_data(const Eigen::MatrixXd& X, const Eigen::VectorXd& y) {
  if (X.rows() != y.size())
    throw InputError("gp fit: X has " + std::to_string(X.rows()) + " rows but y has " + std::to_string(y.size()));
  if (X.rows() < 2 || X.cols() < 1) throw InputError("gp fit: need at least 2 points and 1 input");
  if (!X.allFinite() || !y.allFinite()) throw InputError("gp fit: non-finite training data");
}

// Sets the model's input and output scaling and returns the centre of the log length-scale
// prior: the log std of each input in the units the GP sees (a constant input counts as 1).
Eigen::VectorXd set_scaling(GpModel& model, const Eigen::MatrixXd& X, const Eigen::VectorXd& y, bool standardize) {
  const Eigen::Index D = X.cols();
  model.x_mean = Eigen::RowVectorXd::Zero(D);
  model.x_scale = Eigen::RowVectorXd::Ones(D);
  Eigen::VectorXd log_std_x(D);
  for (Eigen::Index d = 0; d < D; ++d) {
    const double s = stddev(X.col(d));
    log_std_x(d) = std::log(s > 0.0 ? s : 1.0);
  }
  if (standardize) {
    model.x_mean = X.colwise().mean();
    model.x_scale = log_std_x.array().exp().matrix().transpose();
    model.y_mean = y.mean();
    const double sy = stddev(y);
    model.y_scale = sy > 0.0 ? sy : 1.0;
    log_std_x.setZero();
  }
  return log_std_x;
}

// Whether the model predicts from inducing inputs (VFE, or a subset fit predicting with the full data).
bool predicts_with_vfe(const GpConfig& config) {
  return config.method == Method::Vfe ||
         (config.method == Method::SubsetOfData && config.subset_predict == SubsetPredict::FullVfe);
}

// The rows the hyperparameters are fitted on; empty = all n.
std::vector<Eigen::Index> hyper_rows(const GpConfig& config, Eigen::Index n) {
  if (config.method == Method::SubsetOfData && n > config.subset_size)
    return random_subset(n, config.subset_size, config.seed);
  if (config.method == Method::Vfe && config.hyper_subset > 0 && n > config.hyper_subset)
    return random_subset(n, config.hyper_subset, config.seed);
  return {};
}

// The objective the restarts maximize; it keeps references to Xh, yh and Z.
detail::Objective make_objective(const GpConfig& config, const Eigen::MatrixXd& Xh, const Eigen::VectorXd& yh,
                                 const Eigen::MatrixXd& Z, double std_y, const Eigen::VectorXd& log_std_x) {
  detail::Objective obj;
  obj.noise_floor = config.noise_floor * std_y;
  obj.prior_sd = config.length_prior_sd;
  obj.prior_mean = log_std_x;
  if (config.method == Method::Vfe) {
    obj.make_lml = [&Xh, &yh, &Z]() -> detail::Objective::Lml {
      auto ws = std::make_shared<VfeWorkspace>();
      return [&Xh, &yh, &Z, ws](const Hyperparameters& h, Eigen::VectorXd* g) {
        return vfe_bound(Xh, yh, Z, h, g, ws.get());
      };
    };
  } else {
    obj.make_lml = [&Xh, &yh]() -> detail::Objective::Lml {
      auto ws = std::make_shared<ExactWorkspace>();
      return [&Xh, &yh, ws](const Hyperparameters& h, Eigen::VectorXd* g) { return exact_lml(Xh, yh, h, g, ws.get()); };
    };
  }
  return obj;
}

// The posterior at h: on the inducing inputs Z from all data (Xs, ys), or exact on the fitted rows (Xh, yh).
void set_posterior(GpModel& model, bool full_vfe, const Eigen::MatrixXd& Xs, const Eigen::VectorXd& ys,
                   const Eigen::MatrixXd& Xh, const Eigen::VectorXd& yh, const Eigen::MatrixXd& Z,
                   const Hyperparameters& h) {
  if (full_vfe) {
    auto post = vfe_posterior(Xs, ys, Z, h);
    if (!post) throw std::runtime_error("gp fit: VFE posterior failed at the optimum");
    model.basis = Z;
    model.weights = std::move(post->weights);
    model.V = std::move(post->V);
  } else {
    auto post = exact_posterior(Xh, yh, h);
    if (!post) throw std::runtime_error("gp fit: exact posterior failed at the optimum");
    model.basis = Xh;
    model.weights = std::move(post->weights);
    model.V = std::move(post->Vinv);
  }
}

}  // namespace

void GpConfig::validate() const {
  if (inducing_points < 1) throw InputError("gp config: inducing_points must be >= 1");
  if (subset_size < 2) throw InputError("gp config: subset_size must be >= 2");
  if (hyper_subset < 0) throw InputError("gp config: hyper_subset must be >= 0");
  if (vfe_init_subset < 0) throw InputError("gp config: vfe_init_subset must be >= 0");
  if (restarts < 1) throw InputError("gp config: restarts must be >= 1");
  if (max_iterations < 1) throw InputError("gp config: max_iterations must be >= 1");
  if (!(noise_floor >= 0.0 && noise_floor < 1.0)) throw InputError("gp config: noise_floor must be in [0, 1)");
  if (!(length_prior_sd >= 0.0)) throw InputError("gp config: length_prior_sd must be >= 0");
}

GpModel fit_gp(const Eigen::MatrixXd& X, const Eigen::VectorXd& y, const GpConfig& config) {
  config.validate();
  check_training_data(X, y);
  const auto t0 = std::chrono::steady_clock::now();
  const Eigen::Index n = X.rows(), D = X.cols();

  GpModel model;
  model.method = config.method;
  model.n_train = static_cast<long>(n);
  const Eigen::VectorXd log_std_x = set_scaling(model, X, y, config.standardize);
  const Eigen::MatrixXd Xs = (X.rowwise() - model.x_mean).array().rowwise() / model.x_scale.array();
  const Eigen::VectorXd ys = (y.array() - model.y_mean) / model.y_scale;
  double std_y = stddev(ys);
  if (!(std_y > 0.0)) std_y = 1.0;

  const std::vector<Eigen::Index> hyper_idx = hyper_rows(config, n);
  const Eigen::MatrixXd Xh = hyper_idx.empty() ? Xs : rows(Xs, hyper_idx);
  const Eigen::VectorXd yh = hyper_idx.empty() ? ys : rows(ys, hyper_idx);
  const bool full_vfe = predicts_with_vfe(config);
  Eigen::MatrixXd Z;
  if (full_vfe) Z = select_inducing_kmeanspp(Xs, config.inducing_points, config.seed + 1);

  const detail::Objective obj = make_objective(config, Xh, yh, Z, std_y, log_std_x);
  auto starts = make_starts(log_std_x, std_y, config.restarts, config.seed);
  if (config.method == Method::Vfe && config.vfe_init_subset > 0) {
    starts = {exact_subset_start(Xs, ys, config, obj, starts)};
  }
  const detail::OptimResult best =
      detail::optimize_restarts(obj, starts, config.max_iterations, config.parallel_restarts);
  if (!best.ok) throw std::runtime_error("gp fit: every start failed (kernel matrix never positive definite)");
  model.hyper_std = best.h;
  model.objective = best.lml;
  model.iterations = best.iterations;
  model.evaluations = best.evaluations;
  set_posterior(model, full_vfe, Xs, ys, Xh, yh, Z, best.h);

  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  spdlog::info("gp: {} fit, n = {}, D = {}, basis {} points, objective {:.4f}, {} iterations, {} evaluations, {:.2f} s",
               to_string(config.method), n, D, model.basis.rows(), best.lml, best.iterations, best.evaluations, secs);
  return model;
}

}  // namespace debias::gp
