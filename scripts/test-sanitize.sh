#!/usr/bin/env bash
# Builds the unit tests with AddressSanitizer and UBSan and runs them (not the integration,
# python or style tests: those run the whole pipeline and would take hours under ASan).
# Not part of CI: on 2 cores the sanitized build alone takes longer than CI's time budget.
# Usage: scripts/test-sanitize.sh [build-dir]     (default: build-sanitize)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build-sanitize}
jobs=$(nproc)
# -Werror stays off: under -fsanitize GCC 12 reports -Wuninitialized inside its own
# avx512fintrin.h (reached through Eigen in src/gp/dense_kernels_avx512.cpp), a false positive.
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DDEBIAS_SANITIZE=ON -DDEBIAS_WERROR=OFF \
  -DDEBIAS_BUILD_BENCH=OFF
cmake --build "$build" -j "$jobs"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
ctest --test-dir "$build" --output-on-failure -j "$jobs" --timeout 1800 -LE 'integration|python|style'
