#include "debias/gp/kernel.hpp"

#include <cmath>

#include "parallel_blocks.hpp"

namespace debias::gp {

namespace {
constexpr std::ptrdiff_t kColumnBlock = 256;

// Centre both sets on A's column mean (distances are translation invariant; centring keeps the
// |a|^2 + |b|^2 - 2 a.b expansion from cancelling catastrophically) and divide by the length scales.
void scaled_inputs(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Hyperparameters& h,
                   Eigen::MatrixXd& As, Eigen::MatrixXd& Bs) {
  const Eigen::RowVectorXd inv_l = (-h.log_length.array()).exp().matrix().transpose();
  Eigen::RowVectorXd mean = Eigen::RowVectorXd::Zero(A.cols());
  if (A.rows() > 0) mean = A.colwise().mean();
  As = (A.rowwise() - mean).array().rowwise() * inv_l.array();
  Bs = (B.rowwise() - mean).array().rowwise() * inv_l.array();
}
}  // namespace

Eigen::MatrixXd se_ard(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Hyperparameters& h) {
  Eigen::MatrixXd As, Bs;
  scaled_inputs(A, B, h, As, Bs);
  const Eigen::VectorXd a2 = As.rowwise().squaredNorm();
  const Eigen::VectorXd b2 = Bs.rowwise().squaredNorm();
  const double sf2 = std::exp(2.0 * h.log_sf);
  Eigen::MatrixXd K(A.rows(), B.rows());
  detail::for_blocks(B.rows(), kColumnBlock, [&](std::ptrdiff_t j0, std::ptrdiff_t j1) {
    auto Kb = K.middleCols(j0, j1 - j0);
    Kb.noalias() = -2.0 * As * Bs.middleRows(j0, j1 - j0).transpose();
    for (std::ptrdiff_t j = j0; j < j1; ++j) {
      auto col = K.col(j).array();
      col = sf2 * (-0.5 * (col + a2.array() + b2(j)).max(0.0)).exp();
    }
  });
  return K;
}

Eigen::VectorXd se_ard_length_gradient(const Eigen::MatrixXd& WK, const Eigen::MatrixXd& A,
                                       const Eigen::MatrixXd& B, const Hyperparameters& h) {
  Eigen::MatrixXd As, Bs;
  scaled_inputs(A, B, h, As, Bs);
  const Eigen::VectorXd r = WK.rowwise().sum();
  const Eigen::VectorXd c = WK.colwise().sum().transpose();
  // WK * Bs in row blocks: the only O(n m D) step.
  Eigen::MatrixXd WB(A.rows(), B.cols());
  detail::for_blocks(A.rows(), kColumnBlock, [&](std::ptrdiff_t i0, std::ptrdiff_t i1) {
    WB.middleRows(i0, i1 - i0).noalias() = WK.middleRows(i0, i1 - i0) * Bs;
  });
  Eigen::VectorXd g = (As.array().square().colwise() * r.array()).colwise().sum().transpose() +
                      (Bs.array().square().colwise() * c.array()).colwise().sum().transpose() -
                      2.0 * (As.array() * WB.array()).colwise().sum().transpose();
  return g;
}

}  // namespace debias::gp
