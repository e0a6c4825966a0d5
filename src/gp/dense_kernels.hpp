#pragma once
// BLAS-like dense kernels of the GP's hot loops, compiled once per x86 ISA level and picked at run
// time. Eigen chooses its SIMD kernels at compile time from the compiler's target flags, and at
// n = 2000 an exact LML evaluation is ~90% GEMM/TRSM/Cholesky, which AVX2+FMA or AVX-512 run 3-4x
// faster than the x86-64 baseline. Each ISA's translation unit includes only Eigen (renamed to a
// private namespace so its template instances cannot collide with the baseline ones) and is called
// through this table of plain pointers; threading stays in the callers (TBB, fixed blocks).
// Matrices are column-major with a leading dimension, as in BLAS/LAPACK.
#include <string_view>

namespace debias::gp::detail {

struct DenseKernels {
  const char* isa;  ///< "generic", "avx2" or "avx512"
  /// C = alpha op(A) op(B) + beta C, op(A) m x k, op(B) k x n; beta = 0 never reads C.
  void (*gemm)(bool trans_a, bool trans_b, long m, long n, long k, double alpha, const double* a, long lda,
               const double* b, long ldb, double beta, double* c, long ldc);
  /// Lower triangle of C += alpha A A^T, A n x k (upper triangle untouched).
  void (*syrk_lower)(long n, long k, double alpha, const double* a, long lda, double* c, long ldc);
  /// In-place lower Cholesky of the n x n block A (upper triangle untouched); false if not PD.
  bool (*potrf_lower)(long n, double* a, long lda);
  /// B <- op(L)^-1 B (left) or B op(L)^-1 (right) for lower-triangular non-unit L; B m x n.
  void (*trsm_lower)(bool left, bool trans, long m, long n, const double* l, long ldl, double* b, long ldb);
  /// K_ij <- sf2 exp(-1/2 max(0, K_ij + a2_i + b2_j)) on an m x n block: the SE kernel from
  /// -2 a.b (already in K) and the squared norms.
  void (*se_exp)(long m, long n, double* k, long ldk, const double* a2, const double* b2, double sf2);
};

/// The fastest table this CPU runs (or the one named by the environment variable DEBIAS_GP_ISA,
/// if built and supported: a diagnostic for benchmarks). Chosen once, then constant.
const DenseKernels& dense();

/// The table for `isa` if it was built and this CPU runs it, else nullptr (tests compare them).
const DenseKernels* dense_kernels_named(std::string_view isa);

// One per ISA translation unit; nullptr when that unit was compiled without its target flags.
const DenseKernels* dense_kernels_generic();
const DenseKernels* dense_kernels_avx2();
const DenseKernels* dense_kernels_avx512();

}  // namespace debias::gp::detail
