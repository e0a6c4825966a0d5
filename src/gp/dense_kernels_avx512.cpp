// DenseKernels for AVX-512 F/DQ (Skylake-SP, Ice Lake, Zen 4 and later).
// The root CMakeLists.txt gives this file its target flags; without them (another CPU family or
// compiler) it builds an empty unit returning nullptr.
#include "dense_kernels.hpp"

#if defined(__AVX512F__) && defined(__AVX512DQ__) && defined(__FMA__)
// GCC 12 flags _mm512_undefined_pd() inside its own avx512fintrin.h once Eigen's code is inlined.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#define Eigen debias_gp_avx512_Eigen  // private copy of Eigen's templates, see dense_kernels.hpp
#define DEBIAS_GP_ISA_NAME "avx512"
#define DEBIAS_GP_ISA_FN dense_kernels_avx512
#include "dense_kernels.inc"
#else
const debias::gp::detail::DenseKernels* debias::gp::detail::dense_kernels_avx512() { return nullptr; }
#endif
