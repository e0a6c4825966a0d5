#pragma once
// Exact Gaussian-process regression: log marginal likelihood, its gradient, and the posterior.
#include <Eigen/Core>
#include <optional>

#include "debias/gp/hyperparameters.hpp"

namespace debias::gp {

/// Log marginal likelihood of y under the zero-mean GP with SE-ARD kernel and noise
/// (Rasmussen & Williams eq. 2.30; the paper maximizes it to fit each DOF's model):
///   L = -1/2 y^T a - sum_i log L_ii - n/2 log(2 pi),   K_y = K + sn^2 I = L L^T,  a = K_y^-1 y.
/// If `grad` is given it receives dL/d[log l_1..log l_D, log sf, log sn] (R&W eq. 5.9):
///   dL/dtheta = 1/2 tr((a a^T - K_y^-1) dK_y/dtheta),
/// accumulated elementwise through se_ard_length_gradient, so memory is O(n^2) (a few n x n
/// matrices), never an n x n x D tensor.
/// If the Cholesky fails, jitter (1e-10, 1e-8, 1e-6) * sf^2 is added to the diagonal; if it
/// still fails the result is std::nullopt (the optimizer treats it as a failed step).
/// Buffers exact_lml keeps between calls: four n x n matrices. Allocating them afresh costs page
/// faults that were a third of an evaluation at n = 2000. One workspace per concurrent caller.
struct ExactWorkspace {
  Eigen::MatrixXd K, L, Z, W;
};
std::optional<double> exact_lml(const Eigen::MatrixXd& X, const Eigen::VectorXd& y, const Hyperparameters& h,
                                Eigen::VectorXd* grad = nullptr, ExactWorkspace* workspace = nullptr);

/// The exact posterior in the form prediction needs: mean = k*^T w, latent variance
/// = k** - k*^T V k*, with w = K_y^-1 y and V = K_y^-1. Empty optional if K_y is not PD.
struct ExactPosterior {
  Eigen::VectorXd weights;  ///< K_y^-1 y
  Eigen::MatrixXd Vinv;     ///< K_y^-1
};
std::optional<ExactPosterior> exact_posterior(const Eigen::MatrixXd& X, const Eigen::VectorXd& y,
                                              const Hyperparameters& h);

}  // namespace debias::gp
