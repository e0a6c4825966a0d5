#include "debias/gp/vfe.hpp"

#include <spdlog/spdlog.h>
#include <Eigen/Cholesky>

#include <cmath>
#include <numbers>
#include <vector>

#include "debias/base/for_blocks.hpp"
#include "debias/gp/kernel.hpp"
#include "dense_kernels.hpp"
#include "spd.hpp"

namespace debias::gp {

namespace {
constexpr std::ptrdiff_t kBlock = 1024;

// Everything the bound, its gradient and the posterior share.
struct VfeTerms {
  Eigen::MatrixXd Kuu, Lu, Kuf, A, AAt, LB;
  Eigen::VectorXd Ay, v;  // A y and B^-1 A y
  double sn = 0, sf2 = 0;
};

bool compute_terms(const Eigen::MatrixXd& X, const Eigen::VectorXd& y, const Eigen::MatrixXd& Z,
                   const Hyperparameters& h, VfeTerms& t) {
  const Eigen::Index m = Z.rows(), n = X.rows();
  t.sn = std::exp(h.log_sn);
  t.sf2 = std::exp(2.0 * h.log_sf);
  const Eigen::MatrixXd Kuu0 = se_ard(Z, Z, h);
  bool ok = false;
  for (double jitter : {1e-8, 1e-6, 1e-4}) {
    t.Kuu = Kuu0;
    t.Kuu.diagonal().array() += jitter * t.sf2;
    t.Lu = t.Kuu;
    if (detail::cholesky_in_place(t.Lu)) {
      ok = true;
      break;
    }
  }
  if (!ok) return false;
  t.Lu.triangularView<Eigen::StrictlyUpper>().setZero();
  se_ard(Z, X, h, t.Kuf);
  t.A.resize(m, n);
  const std::ptrdiff_t nblocks = (n + kBlock - 1) / kBlock;
  std::vector<Eigen::MatrixXd> partial(static_cast<std::size_t>(nblocks));
  const detail::DenseKernels& k = detail::dense();
  base::for_blocks(n, kBlock, [&](std::ptrdiff_t j0, std::ptrdiff_t j1) {
    t.A.middleCols(j0, j1 - j0) = t.Kuf.middleCols(j0, j1 - j0) / t.sn;
    double* Ab = t.A.data() + j0 * m;
    k.trsm_lower(true, false, m, j1 - j0, t.Lu.data(), m, Ab, m);
    auto& P = partial[static_cast<std::size_t>(j0 / kBlock)];
    P = Eigen::MatrixXd::Zero(m, m);
    k.syrk_lower(m, j1 - j0, 1.0, Ab, m, P.data(), m);
  });
  // Fixed-order reduction keeps the result independent of the thread count.
  t.AAt = Eigen::MatrixXd::Zero(m, m);
  for (const auto& P : partial) t.AAt += P;
  t.AAt.triangularView<Eigen::StrictlyUpper>() = t.AAt.transpose();
  t.LB = t.AAt;
  t.LB.diagonal().array() += 1.0;
  if (!detail::cholesky_in_place(t.LB)) return false;
  t.LB.triangularView<Eigen::StrictlyUpper>().setZero();
  t.Ay = t.A * y;
  t.v = t.LB.triangularView<Eigen::Lower>().solve(t.Ay);
  t.LB.triangularView<Eigen::Lower>().transpose().solveInPlace(t.v);
  return true;
}

// Lends a workspace's buffers to the terms for one call (O(1) swaps there and back).
class BorrowBuffers {
 public:
  BorrowBuffers(VfeTerms& t, VfeWorkspace* ws) : t_(t), ws_(ws) { swap(); }
  ~BorrowBuffers() { swap(); }
  BorrowBuffers(const BorrowBuffers&) = delete;
  BorrowBuffers& operator=(const BorrowBuffers&) = delete;

 private:
  void swap() {
    if (ws_ == nullptr) return;
    t_.Kuf.swap(ws_->Kuf);
    t_.A.swap(ws_->A);
  }
  VfeTerms& t_;
  VfeWorkspace* ws_;
};

// B^-1 from its Cholesky factor.
Eigen::MatrixXd inverse_B(const VfeTerms& t) { return detail::spd_inverse_from_cholesky(t.LB); }
}  // namespace

std::optional<double> vfe_bound(const Eigen::MatrixXd& X, const Eigen::VectorXd& y, const Eigen::MatrixXd& Z,
                                const Hyperparameters& h, Eigen::VectorXd* grad, VfeWorkspace* workspace) {
  VfeTerms t;
  BorrowBuffers borrow(t, workspace);
  if (!compute_terms(X, y, Z, h, t)) return std::nullopt;
  const double n = static_cast<double>(X.rows());
  const double s = t.sn * t.sn;
  const double yy = y.squaredNorm();
  const double cc = t.Ay.dot(t.v) / s;  // c^T c = (A y)^T B^-1 (A y) / sn^2
  const double trAAt = t.AAt.trace();
  // Q_ii = sn^2 |A e_i|^2 <= K_ii = sf^2 holds in exact arithmetic (jitter only lowers Q), and
  // the bound is below the exact LML only while it does. A column beyond it means K_uu, K_uf or
  // the factor lost the digits the bound rests on: a failed evaluation, never a value.
  const double q_max = t.A.colwise().squaredNorm().maxCoeff() * s;
  if (!(q_max <= t.sf2 * (1.0 + 1e-6))) {
    spdlog::debug("vfe: Q_ii = {:.6g} > K_ii = {:.6g}, evaluation rejected", q_max, t.sf2);
    return std::nullopt;
  }
  const double F = -0.5 * n * std::log(2.0 * std::numbers::pi) - detail::half_log_det(t.LB) - n * h.log_sn -
                   0.5 * yy / s + 0.5 * cc - 0.5 * n * t.sf2 / s + 0.5 * trAAt;
  if (!std::isfinite(F)) return std::nullopt;
  if (grad == nullptr) return F;

  // Derivatives with respect to K_uu and K_uf (derivation in docs of vfe_bound):
  //   G_uf = sn^-1 [M A + sn^-2 p e^T],  M = L_u^-T (I - B^-1),  p = L_u^-T v,  e = y - A^T v
  //   G_uu = 1/2 L_u^-T (I - B^-1 - A A^T) L_u^-1 - 1/2 sn^-2 p p^T
  const Eigen::Index m = Z.rows();
  const Eigen::MatrixXd Binv = inverse_B(t);
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(m, m);
  Eigen::MatrixXd M = I - Binv;
  t.Lu.triangularView<Eigen::Lower>().transpose().solveInPlace(M);
  Eigen::VectorXd p = t.v;
  t.Lu.triangularView<Eigen::Lower>().transpose().solveInPlace(p);
  // G_uu: Lu^-T (I - B^-1 - AAt) Lu^-1, the right solve done as a transpose solve.
  Eigen::MatrixXd Guu = I - Binv - t.AAt;
  t.Lu.triangularView<Eigen::Lower>().transpose().solveInPlace(Guu);
  Eigen::MatrixXd GuuT = Guu.transpose();
  t.Lu.triangularView<Eigen::Lower>().transpose().solveInPlace(GuuT);
  Guu = 0.5 * GuuT.transpose() - (0.5 / s) * p * p.transpose();
  Guu = 0.5 * (Guu + Guu.transpose()).eval();

  const Eigen::VectorXd e = y - t.A.transpose() * t.v;
  const detail::DenseKernels& k = detail::dense();
  // W_uf = G_uf o K_uf, overwriting A block by block (A is not needed afterwards).
  Eigen::MatrixXd& Wuf = t.A;
  base::for_blocks(X.rows(), kBlock, [&](std::ptrdiff_t j0, std::ptrdiff_t j1) {
    const std::ptrdiff_t w = j1 - j0;
    Eigen::MatrixXd G(m, w);
    k.gemm(false, false, m, w, m, 1.0, M.data(), m, Wuf.data() + j0 * m, m, 0.0, G.data(), m);
    G.noalias() += (1.0 / s) * p * e.segment(j0, w).transpose();
    Wuf.middleCols(j0, w) = (G / t.sn).cwiseProduct(t.Kuf.middleCols(j0, w));
  });
  const Eigen::MatrixXd Wuu = Guu.cwiseProduct(t.Kuu);

  grad->resize(h.size());
  const Eigen::Index d = h.dim();
  grad->head(d) = se_ard_length_gradient(Wuu, Z, Z, h) + se_ard_length_gradient(Wuf, Z, X, h);
  (*grad)(d) = 2.0 * Wuu.sum() + 2.0 * Wuf.sum() - n * t.sf2 / s;
  const double vAAtv = t.v.dot(t.AAt * t.v);
  (*grad)(d + 1) = Binv.cwiseProduct(t.AAt).sum() - n + yy / s - 2.0 * cc + vAAtv / s + n * t.sf2 / s - trAAt;
  return F;
}

std::optional<VfePosterior> vfe_posterior(const Eigen::MatrixXd& X, const Eigen::VectorXd& y, const Eigen::MatrixXd& Z,
                                          const Hyperparameters& h) {
  VfeTerms t;
  if (!compute_terms(X, y, Z, h, t)) return std::nullopt;
  const Eigen::Index m = Z.rows();
  VfePosterior post;
  post.weights = t.v / t.sn;
  t.Lu.triangularView<Eigen::Lower>().transpose().solveInPlace(post.weights);
  // V = L_u^-T (I - B^-1) L_u^-1
  Eigen::MatrixXd V = Eigen::MatrixXd::Identity(m, m) - inverse_B(t);
  t.Lu.triangularView<Eigen::Lower>().transpose().solveInPlace(V);
  Eigen::MatrixXd VT = V.transpose();
  t.Lu.triangularView<Eigen::Lower>().transpose().solveInPlace(VT);
  post.V = 0.5 * (VT + VT.transpose());
  return post;
}

}  // namespace debias::gp
