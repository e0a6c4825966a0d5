// Body of one ISA's DenseKernels table (see dense_kernels.hpp). The including file defines
// DEBIAS_GP_ISA_NAME (a string) and DEBIAS_GP_ISA_FN (the getter's name) and has renamed Eigen's
// namespace with a macro before including Eigen, so nothing here is shared with other units.
#include <Eigen/Cholesky>
#include <Eigen/Core>

namespace {

using Mat = Eigen::Map<Eigen::MatrixXd, 0, Eigen::OuterStride<>>;
using CMat = Eigen::Map<const Eigen::MatrixXd, 0, Eigen::OuterStride<>>;

Mat view(double* p, long rows, long cols, long ld) { return {p, rows, cols, Eigen::OuterStride<>(ld)}; }
CMat view(const double* p, long rows, long cols, long ld) { return {p, rows, cols, Eigen::OuterStride<>(ld)}; }

void gemm(bool ta, bool tb, long m, long n, long k, double alpha, const double* a, long lda, const double* b, long ldb,
          double beta, double* c, long ldc) {
  Mat C = view(c, m, n, ldc);
  const CMat A = ta ? view(a, k, m, lda) : view(a, m, k, lda);
  const CMat B = tb ? view(b, n, k, ldb) : view(b, k, n, ldb);
  if (beta == 0.0) {
    C.setZero();
  } else if (beta != 1.0) {
    C *= beta;
  }
  if (!ta && !tb) C.noalias() += alpha * A * B;
  if (!ta && tb) C.noalias() += alpha * A * B.transpose();
  if (ta && !tb) C.noalias() += alpha * A.transpose() * B;
  if (ta && tb) C.noalias() += alpha * A.transpose() * B.transpose();
}

void syrk_lower(long n, long k, double alpha, const double* a, long lda, double* c, long ldc) {
  view(c, n, n, ldc).selfadjointView<Eigen::Lower>().rankUpdate(view(a, n, k, lda), alpha);
}

bool potrf_lower(long n, double* a, long lda) {
  Mat A = view(a, n, n, lda);
  Eigen::LLT<Eigen::Ref<Eigen::MatrixXd, 0, Eigen::OuterStride<>>> llt(A);
  return llt.info() == Eigen::Success;
}

void trsm_lower(bool left, bool trans, long m, long n, const double* l, long ldl, double* b, long ldb) {
  Mat B = view(b, m, n, ldb);
  const long k = left ? m : n;
  const auto L = view(l, k, k, ldl).triangularView<Eigen::Lower>();
  if (left && !trans) L.solveInPlace(B);
  if (left && trans) L.transpose().solveInPlace(B);
  if (!left && !trans) L.solveInPlace<Eigen::OnTheRight>(B);
  if (!left && trans) L.transpose().solveInPlace<Eigen::OnTheRight>(B);
}

// Vectorized expressions peel leading elements up to the first aligned address, and the peeled
// ones take the scalar exp, so results would depend on where the buffer sits. Every element goes
// through the same fixed-size, aligned chunk instead (the tail padded), which makes the result a
// function of the value alone.
void se_exp(long m, long n, double* k, long ldk, const double* a2, const double* b2, double sf2) {
  constexpr long kChunk = 16;
  Eigen::Array<double, kChunk, 1> v;
  for (long j = 0; j < n; ++j) {
    double* col = k + j * ldk;
    for (long i0 = 0; i0 < m; i0 += kChunk) {
      const long len = m - i0 < kChunk ? m - i0 : kChunk;
      v.setZero();
      for (long i = 0; i < len; ++i) v(i) = col[i0 + i] + a2[i0 + i] + b2[j];
      v = sf2 * (-0.5 * v.max(0.0)).exp();
      for (long i = 0; i < len; ++i) col[i0 + i] = v(i);
    }
  }
}

const debias::gp::detail::DenseKernels kTable{DEBIAS_GP_ISA_NAME, gemm, syrk_lower, potrf_lower, trsm_lower, se_exp};

}  // namespace

const debias::gp::detail::DenseKernels* debias::gp::detail::DEBIAS_GP_ISA_FN() { return &kTable; }
