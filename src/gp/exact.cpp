#include "debias/gp/exact.hpp"

#include <spdlog/spdlog.h>

#include <cmath>
#include <numbers>

#include "debias/base/for_blocks.hpp"
#include "debias/gp/kernel.hpp"
#include "spd.hpp"

namespace debias::gp {

namespace {
constexpr std::ptrdiff_t kBlock = 256;

// Factorizes Kf + sn^2 I into `L`, retrying with growing jitter; false when all attempts fail.
bool factorize(const Eigen::MatrixXd& Kf, double sn2, double sf2, Eigen::MatrixXd& L) {
  const double jitters[] = {0.0, 1e-10, 1e-8, 1e-6};
  for (double jitter : jitters) {
    L = Kf;
    L.diagonal().array() += sn2 + jitter * sf2;
    if (detail::cholesky_in_place(L)) {
      if (jitter > 0.0) spdlog::debug("gp: Cholesky needed jitter {:g} sf^2", jitter);
      return true;
    }
  }
  return false;
}

Eigen::VectorXd solve(const Eigen::MatrixXd& L, const Eigen::VectorXd& y) {
  Eigen::VectorXd a = L.triangularView<Eigen::Lower>().solve(y);
  L.triangularView<Eigen::Lower>().transpose().solveInPlace(a);
  return a;
}
}  // namespace

std::optional<double> exact_lml(const Eigen::MatrixXd& X, const Eigen::VectorXd& y, const Hyperparameters& h,
                                Eigen::VectorXd* grad, ExactWorkspace* workspace) {
  ExactWorkspace local;
  ExactWorkspace& ws = workspace != nullptr ? *workspace : local;
  const Eigen::Index n = X.rows();
  const double sf2 = std::exp(2.0 * h.log_sf);
  const double sn2 = std::exp(2.0 * h.log_sn);
  se_ard(X, X, h, ws.K);
  const Eigen::MatrixXd& Kf = ws.K;
  Eigen::MatrixXd& L = ws.L;
  if (!factorize(Kf, sn2, sf2, L)) return std::nullopt;
  const Eigen::VectorXd a = solve(L, y);
  const double lml =
      -0.5 * y.dot(a) - detail::half_log_det(L) - 0.5 * static_cast<double>(n) * std::log(2.0 * std::numbers::pi);
  if (!std::isfinite(lml)) return std::nullopt;
  if (grad == nullptr) return lml;

  // W = (a a^T - K_y^-1) o Kf, built in place in the inverse's storage, in fixed column blocks.
  Eigen::MatrixXd& W = ws.W;
  detail::spd_inverse_from_cholesky(L, ws.Z, W);
  const double noise_trace = a.squaredNorm() - W.trace();
  base::for_blocks(n, kBlock, [&](std::ptrdiff_t j0, std::ptrdiff_t j1) {
    for (std::ptrdiff_t j = j0; j < j1; ++j) {
      W.col(j) = ((a * a(j)) - W.col(j)).cwiseProduct(Kf.col(j));
    }
  });
  grad->resize(h.size());
  const Eigen::Index d = h.dim();
  grad->head(d) = 0.5 * se_ard_length_gradient(W, X, X, h);
  (*grad)(d) = W.sum();                // 1/2 tr(W' 2 Kf)
  (*grad)(d + 1) = sn2 * noise_trace;  // 1/2 tr(W' 2 sn^2 I)
  return lml;
}

std::optional<ExactPosterior> exact_posterior(const Eigen::MatrixXd& X, const Eigen::VectorXd& y,
                                              const Hyperparameters& h) {
  const double sf2 = std::exp(2.0 * h.log_sf);
  const double sn2 = std::exp(2.0 * h.log_sn);
  Eigen::MatrixXd L;
  if (!factorize(se_ard(X, X, h), sn2, sf2, L)) return std::nullopt;
  ExactPosterior post;
  post.weights = solve(L, y);
  post.Vinv = detail::spd_inverse_from_cholesky(L);
  return post;
}

}  // namespace debias::gp
