// DenseKernels for AVX2 + FMA (x86-64-v3: Haswell, Zen and later).
// The root CMakeLists.txt gives this file its target flags; without them (another CPU family or
// compiler) it builds an empty unit returning nullptr.
#include "dense_kernels.hpp"

#if defined(__AVX2__) && defined(__FMA__)
#define Eigen debias_gp_avx2_Eigen  // private copy of Eigen's templates, see dense_kernels.hpp
#define DEBIAS_GP_ISA_NAME "avx2"
#define DEBIAS_GP_ISA_FN dense_kernels_avx2
#include "dense_kernels.inc"
#else
const debias::gp::detail::DenseKernels* debias::gp::detail::dense_kernels_avx2() { return nullptr; }
#endif
