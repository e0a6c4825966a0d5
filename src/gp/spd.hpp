#pragma once
// Dense symmetric positive definite factorization and inverse, tiled and parallel with TBB.
// Eigen's dense LLT is single-threaded; on the exact-GP path (n ~ 2000) the Cholesky and the
// explicit inverse needed by the gradient are ~90% of the time, so they are tiled here with the
// same algorithm as LAPACK's potrf/potri, one TBB task per tile. The tiling is fixed, so results
// do not depend on the thread count.
#include <Eigen/Core>

namespace debias::gp::detail {

/// In-place lower Cholesky A = L L^T (upper triangle is left untouched). Returns false if A is
/// not numerically positive definite.
bool cholesky_in_place(Eigen::MatrixXd& A);

/// Given the lower Cholesky factor L (upper triangle ignored), returns (L L^T)^-1, full and
/// symmetric. Uses the triangular structure of L^-1, n^3/3 + n^3/3 flops.
Eigen::MatrixXd spd_inverse_from_cholesky(const Eigen::MatrixXd& L);
/// Same into `Kinv`, with `Z` as scratch for L^-1 (both resized only when their size differs, so a
/// caller that keeps them avoids fresh pages on every call).
void spd_inverse_from_cholesky(const Eigen::MatrixXd& L, Eigen::MatrixXd& Z, Eigen::MatrixXd& Kinv);

/// Sum of log of the diagonal of L (half the log determinant of L L^T).
double half_log_det(const Eigen::MatrixXd& L);

}  // namespace debias::gp::detail
