// DenseKernels for whatever the compiler targets by default (the x86-64 baseline, SSE2, unless the
// whole build is given -march flags). Always built: the fallback of dense().
#include "dense_kernels.hpp"

#define Eigen debias_gp_generic_Eigen  // private copy of Eigen's templates, see dense_kernels.hpp
#define DEBIAS_GP_ISA_NAME "generic"
#define DEBIAS_GP_ISA_FN dense_kernels_generic
#include "dense_kernels.inc"
