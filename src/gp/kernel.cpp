#include "debias/gp/kernel.hpp"

#include <cmath>
#include <vector>

#include "debias/base/for_blocks.hpp"
#include "dense_kernels.hpp"

namespace debias::gp {

namespace {
constexpr std::ptrdiff_t kColumnBlock = 256;

// Centre both sets on A's column mean (distances are translation invariant; centring keeps the
// |a|^2 + |b|^2 - 2 a.b expansion from cancelling catastrophically) and divide by the length scales.
void scaled_inputs(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Hyperparameters& h, Eigen::MatrixXd& As,
                   Eigen::MatrixXd& Bs) {
  const Eigen::RowVectorXd inv_l = (-h.log_length.array()).exp().matrix().transpose();
  Eigen::RowVectorXd mean = Eigen::RowVectorXd::Zero(A.cols());
  if (A.rows() > 0) mean = A.colwise().mean();
  As = (A.rowwise() - mean).array().rowwise() * inv_l.array();
  Bs = (B.rowwise() - mean).array().rowwise() * inv_l.array();
}

// The expansion's absolute error in a squared distance is about D eps (|a|^2 + |b|^2). Above this
// |a|^2 + |b|^2 it could reach ~1e-12 and more, and at length scales far below the data's spread
// (|a|^2 ~ 1e20 seen in a 16-D fit) it turned k(z, z) into 0 and k(x, z) into sf^2, so that
// Q_ff > K_ff and the VFE bound rose to +1e6. Such pairs are computed by direct differences;
// with the length scales a fit normally has, no pair comes near it.
constexpr double kExpansionLimit = 1e4;

double direct_d2(const Eigen::MatrixXd& As, Eigen::Index i, const Eigen::MatrixXd& Bs, Eigen::Index j) {
  double d2 = 0;
  for (Eigen::Index d = 0; d < As.cols(); ++d) {
    const double r = As(i, d) - Bs(j, d);
    d2 += r * r;
  }
  return d2;
}
}  // namespace

Eigen::MatrixXd se_ard(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Hyperparameters& h) {
  Eigen::MatrixXd K;
  se_ard(A, B, h, K);
  return K;
}

void se_ard(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Hyperparameters& h, Eigen::MatrixXd& K) {
  Eigen::MatrixXd As, Bs;
  scaled_inputs(A, B, h, As, Bs);
  const Eigen::VectorXd a2 = As.rowwise().squaredNorm();
  const Eigen::VectorXd b2 = Bs.rowwise().squaredNorm();
  const double sf2 = std::exp(2.0 * h.log_sf);
  K.resize(A.rows(), B.rows());
  const detail::DenseKernels& k = detail::dense();
  const Eigen::Index na = A.rows(), nb = B.rows();
  const double a2max = na > 0 ? a2.maxCoeff() : 0.0;
  base::for_blocks(nb, kColumnBlock, [&](std::ptrdiff_t j0, std::ptrdiff_t j1) {
    double* Kb = K.data() + j0 * na;
    k.gemm(false, true, na, j1 - j0, As.cols(), -2.0, As.data(), na, Bs.data() + j0, nb, 0.0, Kb, na);
    k.se_exp(na, j1 - j0, Kb, na, a2.data(), b2.data() + j0, sf2);
    for (std::ptrdiff_t j = j0; j < j1; ++j) {
      if (a2max + b2(j) <= kExpansionLimit) continue;
      for (Eigen::Index i = 0; i < na; ++i) {
        if (a2(i) + b2(j) > kExpansionLimit) K(i, j) = sf2 * std::exp(-0.5 * direct_d2(As, i, Bs, j));
      }
    }
  });
}

Eigen::VectorXd se_ard_length_gradient(const Eigen::MatrixXd& WK, const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                       const Hyperparameters& h) {
  Eigen::MatrixXd As, Bs;
  scaled_inputs(A, B, h, As, Bs);
  const Eigen::VectorXd r = WK.rowwise().sum();
  const Eigen::VectorXd c = WK.colwise().sum().transpose();
  // WK * Bs in row blocks: the only O(n m D) step.
  Eigen::MatrixXd WB(A.rows(), B.cols());
  const detail::DenseKernels& k = detail::dense();
  base::for_blocks(A.rows(), kColumnBlock, [&](std::ptrdiff_t i0, std::ptrdiff_t i1) {
    k.gemm(false, false, i1 - i0, Bs.cols(), Bs.rows(), 1.0, WK.data() + i0, WK.rows(), Bs.data(), Bs.rows(), 0.0,
           WB.data() + i0, WB.rows());
  });
  Eigen::VectorXd g = (As.array().square().colwise() * r.array()).colwise().sum().transpose() +
                      (Bs.array().square().colwise() * c.array()).colwise().sum().transpose() -
                      2.0 * (As.array() * WB.array()).colwise().sum().transpose();
  // The same cancellation per dimension: where a~_d^2 or b~_d^2 is large, sum the differences.
  for (Eigen::Index d = 0; d < As.cols(); ++d) {
    const double big = (A.rows() > 0 ? As.col(d).cwiseAbs2().maxCoeff() : 0.0) +
                       (B.rows() > 0 ? Bs.col(d).cwiseAbs2().maxCoeff() : 0.0);
    if (big <= kExpansionLimit) continue;
    std::vector<double> col(static_cast<std::size_t>(B.rows()));
    base::for_blocks(B.rows(), kColumnBlock, [&](std::ptrdiff_t j0, std::ptrdiff_t j1) {
      for (std::ptrdiff_t j = j0; j < j1; ++j) {
        const Eigen::ArrayXd diff = As.col(d).array() - Bs(j, d);
        col[static_cast<std::size_t>(j)] = (WK.col(j).array() * diff.square()).sum();
      }
    });
    g(d) = 0.0;
    for (const double v : col) g(d) += v;  // fixed order: independent of the thread count
  }
  return g;
}

}  // namespace debias::gp
