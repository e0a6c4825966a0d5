#!/usr/bin/env bash
# Installs every dependency (Debian packages), builds debias and runs the simulated smoke job:
# four short simulated drives through extraction, odometry, cross-validated GP correction and
# the KITTI metric. The report lands in results/smoke/report.md.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build -j "$(nproc)"
./build/debias run jobs/smoke.yaml
echo "report: results/smoke/report.md"
