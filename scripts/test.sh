#!/usr/bin/env bash
# Builds debias with warnings as errors and runs the whole test suite (unit, fuzz, integration,
# faults, schema, style), then the unit and fuzz tests again under ASan+UBSan (scripts/test-sanitize.sh,
# in <build-dir>-sanitize; about 18 minutes of the CI's 2 cores). DEBIAS_SKIP_SANITIZE=1 skips that part.
# Usage: scripts/test.sh [build-dir]     (default: build-test)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build-test}
jobs=$(nproc)
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DDEBIAS_WERROR=ON
cmake --build "$build" -j "$jobs"
ctest --test-dir "$build" --output-on-failure -j "$jobs" --timeout 900
if [ "${DEBIAS_SKIP_SANITIZE:-0}" != 1 ]; then scripts/test-sanitize.sh "$build-sanitize"; fi
