#!/usr/bin/env bash
# Builds the unit and fuzz tests with AddressSanitizer and UBSan and runs them (not the
# integration, faults, python or style tests: they drive the whole `debias` command and would
# take far longer under ASan). scripts/test.sh runs it after the regular tests.
# Kept small for 2 cores: only the test programs are built (ninja's tests/all, no
# `debias` command, no benchmarks), at -O1 without debug information.
# Usage: scripts/test-sanitize.sh [build-dir]     (default: build-sanitize)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build-sanitize}
jobs=$(nproc)
# -Werror stays off: under -fsanitize GCC 12 reports -Wuninitialized inside its own
# avx512fintrin.h (reached through Eigen in src/gp/dense_kernels_avx512.cpp), a false positive.
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 \
  -DCMAKE_C_FLAGS_RELWITHDEBINFO=-O1 -DDEBIAS_SANITIZE=ON -DDEBIAS_WERROR=OFF -DDEBIAS_BUILD_BENCH=OFF
start=$(date +%s)
cmake --build "$build" -j "$jobs" --target tests/all
echo "sanitized test programs built in $(($(date +%s) - start)) s"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
ctest --test-dir "$build" --output-on-failure -j "$jobs" --timeout 1800 -LE 'integration|faults|python|style'
