#include <spdlog/spdlog.h>

#include <cstdlib>
#include <string>

#include "dense_kernels.hpp"

namespace debias::gp::detail {

namespace {
bool cpu_runs(std::string_view isa) {
#if (defined(__GNUC__) || defined(__clang__)) && (defined(__x86_64__) || defined(__i386__))
  // libgcc's checks include the OS's XSAVE support for the wider registers.
  if (isa == "avx2") return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  if (isa == "avx512") {
    // Every extension the AVX-512 file is compiled with (CMakeLists.txt), or it may fault.
    return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
           __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("fma");
  }
#endif
  return isa == "generic";
}

const DenseKernels& choose() {
  const DenseKernels* best = dense_kernels_generic();
  for (const char* isa : {"avx2", "avx512"}) {
    if (const DenseKernels* k = dense_kernels_named(isa)) best = k;
  }
  if (const char* forced = std::getenv("DEBIAS_GP_ISA"); forced != nullptr && *forced != '\0') {
    if (const DenseKernels* k = dense_kernels_named(forced)) {
      best = k;
    } else {
      spdlog::warn("gp: DEBIAS_GP_ISA={} is not built or not supported here; using {}", forced, best->isa);
    }
  }
  spdlog::debug("gp: dense kernels for {}", best->isa);
  return *best;
}
}  // namespace

const DenseKernels* dense_kernels_named(std::string_view isa) {
  const DenseKernels* k = nullptr;
  if (isa == "generic") k = dense_kernels_generic();
  if (isa == "avx2") k = dense_kernels_avx2();
  if (isa == "avx512") k = dense_kernels_avx512();
  return k != nullptr && cpu_runs(isa) ? k : nullptr;
}

const DenseKernels& dense() {
  static const DenseKernels& chosen = choose();
  return chosen;
}

}  // namespace debias::gp::detail
