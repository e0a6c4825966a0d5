// The per-ISA dense kernels (src/gp/dense_kernels.hpp): every table this CPU runs agrees with the
// baseline to rounding, and gives bitwise the same result wherever its data happen to sit in
// memory. The second property is what keeps fits independent of thread count and allocation
// order: SIMD code that peels unaligned leading elements would sum in a different order when a
// buffer moves by 8 bytes.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cstdlib>
#include <string>
#include <vector>

#include "../../src/gp/dense_kernels.hpp"  // private to the module

namespace debias::gp::detail {
namespace {

// A column-major m x n matrix inside a buffer, starting `shift` doubles into it.
struct Shifted {
  std::vector<double> buf;
  double* p;
  long m, n;
  Shifted(const Eigen::MatrixXd& a, int shift)
      : buf(static_cast<std::size_t>(a.size() + 16)), p(buf.data() + shift), m(a.rows()), n(a.cols()) {
    Eigen::Map<Eigen::MatrixXd>(p, m, n) = a;
  }
  [[nodiscard]] Eigen::MatrixXd get() const { return Eigen::Map<const Eigen::MatrixXd>(p, m, n); }
};

struct Outputs {
  Eigen::MatrixXd gemm, syrk, chol, trsm_left, trsm_right, se;
};

Outputs run(const DenseKernels& k, int shift) {
  const long n = 203, r = 37;  // odd sizes: SIMD tails everywhere
  std::srand(7);               // Eigen::Random draws from std::rand: the same data on every call
  Eigen::MatrixXd A = Eigen::MatrixXd::Random(n, r), B = Eigen::MatrixXd::Random(r, n);
  Eigen::MatrixXd S = Eigen::MatrixXd::Random(n, n);
  S = S * S.transpose() + static_cast<double>(n) * Eigen::MatrixXd::Identity(n, n);
  Outputs o;
  {
    Shifted a(A, shift), b(B, shift), c(Eigen::MatrixXd::Ones(n, n), shift);
    k.gemm(false, false, n, n, r, 0.5, a.p, n, b.p, r, 2.0, c.p, n);
    o.gemm = c.get();
    Shifted d(Eigen::MatrixXd::Ones(n, n), shift);
    k.syrk_lower(n, r, -1.0, a.p, n, d.p, n);
    o.syrk = d.get();
  }
  Shifted l(S, shift);
  EXPECT_TRUE(k.potrf_lower(n, l.p, n));
  o.chol = l.get().triangularView<Eigen::Lower>();
  Shifted x(A, shift), y(B, shift);
  k.trsm_lower(true, false, n, r, l.p, n, x.p, n);
  k.trsm_lower(false, true, r, n, l.p, n, y.p, r);
  o.trsm_left = x.get();
  o.trsm_right = y.get();
  Eigen::VectorXd a2 = A.rowwise().squaredNorm(), b2 = B.colwise().squaredNorm().transpose();
  Shifted kk(-2.0 * A * B, shift);
  k.se_exp(n, n, kk.p, n, a2.data(), b2.data(), 1.7);
  o.se = kk.get();
  return o;
}

std::vector<const DenseKernels*> tables() {
  std::vector<const DenseKernels*> t;
  for (const char* isa : {"generic", "avx2", "avx512"})
    if (const DenseKernels* k = dense_kernels_named(isa)) t.push_back(k);
  return t;
}

TEST(DenseKernels, SameBitsWhereverTheDataSit) {
  for (const DenseKernels* k : tables()) {
    const Outputs ref = run(*k, 0);
    for (int shift = 1; shift < 8; ++shift) {
      const Outputs o = run(*k, shift);
      EXPECT_EQ(o.gemm, ref.gemm) << k->isa << " shift " << shift;
      EXPECT_EQ(o.syrk, ref.syrk) << k->isa << " shift " << shift;
      EXPECT_EQ(o.chol, ref.chol) << k->isa << " shift " << shift;
      EXPECT_EQ(o.trsm_left, ref.trsm_left) << k->isa << " shift " << shift;
      EXPECT_EQ(o.trsm_right, ref.trsm_right) << k->isa << " shift " << shift;
      EXPECT_EQ(o.se, ref.se) << k->isa << " shift " << shift;
    }
  }
}

TEST(DenseKernels, EveryIsaAgreesWithTheBaseline) {
  const Outputs ref = run(*dense_kernels_generic(), 0);
  for (const DenseKernels* k : tables()) {
    const Outputs o = run(*k, 0);
    auto close = [](const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
      return (a - b).cwiseAbs().maxCoeff() <= 1e-12 * std::max(1.0, b.cwiseAbs().maxCoeff());
    };
    EXPECT_TRUE(close(o.gemm, ref.gemm)) << k->isa;
    EXPECT_TRUE(close(o.syrk, ref.syrk)) << k->isa;
    EXPECT_TRUE(close(o.chol, ref.chol)) << k->isa;
    EXPECT_TRUE(close(o.trsm_left, ref.trsm_left)) << k->isa;
    EXPECT_TRUE(close(o.trsm_right, ref.trsm_right)) << k->isa;
    EXPECT_TRUE(close(o.se, ref.se)) << k->isa;
  }
  EXPECT_NE(&dense(), nullptr);
}

}  // namespace
}  // namespace debias::gp::detail
