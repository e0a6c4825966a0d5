#!/usr/bin/env bash
# Builds debias with warnings as errors and runs the whole test suite (unit, fuzz, integration,
# faults, schema, style). scripts/test-sanitize.sh runs the unit and fuzz tests under ASan+UBSan.
# Usage: scripts/test.sh [build-dir]     (default: build-test)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build-test}
jobs=$(nproc)
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DDEBIAS_WERROR=ON
cmake --build "$build" -j "$jobs"
ctest --test-dir "$build" --output-on-failure -j "$jobs" --timeout 900
