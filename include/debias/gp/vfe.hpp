#pragma once
// Sparse GP: Titsias' variational free energy (VFE / SGPR) with inducing inputs chosen from data.
#include <Eigen/Core>
#include <cstdint>
#include <optional>

#include "debias/gp/hyperparameters.hpp"

namespace debias::gp {

/// Titsias (2009) collapsed lower bound on the log marginal likelihood, m inducing inputs Z:
///   F = log N(y | 0, Q_ff + sn^2 I) - 1/(2 sn^2) tr(K_ff - Q_ff),   Q_ff = K_fu K_uu^-1 K_uf.
/// Evaluated in whitened form (A = L_u^-1 K_uf / sn, B = I + A A^T, c = L_B^-1 A y / sn):
///   F = -n/2 log 2pi - sum log diag L_B - n log sn - y^T y / (2 sn^2) + c^T c / 2
///       - tr K_ff / (2 sn^2) + tr(A A^T) / 2,
/// in O(n m^2) time and O(n m) memory. F <= exact LML, with equality when Z = X (up to jitter).
/// If `grad` is given it receives dF/d[log l, log sf, log sn] with Z held fixed (the inducing
/// inputs are not optimized). K_uu gets jitter 1e-8 sf^2 (1e-6, 1e-4 on failure); std::nullopt
/// when even that fails.
/// Buffers vfe_bound keeps between calls (two m x n matrices; fresh pages cost a third of an
/// evaluation). One workspace per concurrent caller.
struct VfeWorkspace {
  Eigen::MatrixXd Kuf, A;
};
std::optional<double> vfe_bound(const Eigen::MatrixXd& X, const Eigen::VectorXd& y, const Eigen::MatrixXd& Z,
                                const Hyperparameters& h, Eigen::VectorXd* grad = nullptr,
                                VfeWorkspace* workspace = nullptr);

/// Posterior of the VFE model in the form prediction needs: mean = k_u*^T w,
/// latent variance = k** - k_u*^T V k_u*, with w = sn^-2 Sigma^-1 K_uf y and
/// V = K_uu^-1 - Sigma^-1, Sigma = K_uu + sn^-2 K_uf K_fu (Titsias 2009, eq. 6).
struct VfePosterior {
  Eigen::VectorXd weights;
  Eigen::MatrixXd V;
};
std::optional<VfePosterior> vfe_posterior(const Eigen::MatrixXd& X, const Eigen::VectorXd& y, const Eigen::MatrixXd& Z,
                                          const Hyperparameters& h);

/// m inducing inputs picked from the rows of X by k-means++ seeding (D^2 sampling, Arthur &
/// Vassilvitskii 2007) with a seeded RNG; m >= n returns X itself. Deterministic for a seed.
Eigen::MatrixXd select_inducing_kmeanspp(const Eigen::MatrixXd& X, int m, std::uint64_t seed);

}  // namespace debias::gp
