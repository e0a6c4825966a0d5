#pragma once
// SE-ARD kernel matrices (rows of the input matrices are points).
#include <Eigen/Core>

#include "debias/gp/hyperparameters.hpp"

namespace debias::gp {

/// K_ij = sf^2 exp(-1/2 |(a_i - b_j) / l|^2) for rows a_i of A and b_j of B (no noise term).
/// Squared distances are formed by a matrix product on centred, length-scaled inputs, so the
/// cost is one GEMM plus n*m exponentials; row blocks run in parallel (TBB), deterministically.
Eigen::MatrixXd se_ard(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Hyperparameters& h);
/// Same into K (resized only if its size differs, so a kept buffer is reused).
void se_ard(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Hyperparameters& h, Eigen::MatrixXd& K);

/// Gradient of sum_ij W_ij K_ij with respect to log l_d, given the elementwise product
/// WK = W o K (so that dK_ij/dlog l_d = K_ij (a_id - b_jd)^2 / l_d^2 needs no n x m x D tensor):
///   g_d = sum_ij WK_ij (a_id - b_jd)^2 / l_d^2
///       = [sum_i r_i a~_id^2 + sum_j c_j b~_jd^2 - 2 sum_i a~_id (WK b~)_id],
/// with a~ = a / l, r = WK 1, c = WK^T 1. Costs one n x m x D product.
Eigen::VectorXd se_ard_length_gradient(const Eigen::MatrixXd& WK, const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                       const Hyperparameters& h);

}  // namespace debias::gp
