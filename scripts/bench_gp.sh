#!/usr/bin/env bash
# Runs the gp benchmarks (bench/gp_fit.cpp) and writes results/gp/:
#   bench_gp_fit.json   Google Benchmark output (real time, process CPU time, counters)
#   summary.md          the same as a markdown table
#   sklearn_exact_fit.json  (only with SKLEARN=1) sklearn's exact fit on BM_ExactFit's data
# Usage: scripts/bench_gp.sh [build_dir]   (FILTER=<regex> to run a subset; default all, ~15 min
# on an idle 2-core machine)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build-gp}
out=$root/results/gp
mkdir -p "$out"
ninja -C "$build" bench_gp_fit >/dev/null
bench=$build/bench/bench_gp_fit

"$bench" --benchmark_filter="${FILTER:-.}" --benchmark_out="$out/bench_gp_fit.json" \
  --benchmark_out_format=json

if [[ "${SKLEARN:-0}" == 1 ]]; then
  tmp=$(mktemp -d)
  "$bench" --dump_exact_data="$tmp/exact2000.csv"
  OPENBLAS_NUM_THREADS=2 /usr/bin/python3 "$root/scripts/gp_fixtures.py" sklearn-bench "$tmp/exact2000.csv" \
    > "$out/sklearn_exact_fit.json"
  rm -rf "$tmp"
fi

/usr/bin/python3 - "$out" <<'PY'
import json, sys, pathlib
out = pathlib.Path(sys.argv[1])
runs = json.loads((out / "bench_gp_fit.json").read_text())
ctx = runs["context"]
lines = ["# gp benchmarks", "",
         f"Host: {ctx.get('host_name','?')}, {ctx.get('num_cpus','?')} CPUs, load average "
         f"{ctx.get('load_avg','?')} at start, {ctx.get('date','')}.", "",
         "Times in seconds: wall (real) and process CPU (all threads). Each row is one run "
         "(Iterations(1)), so the median is the value itself.", "",
         "| benchmark | wall s | CPU s | fits | fit_s (wall, mean) | evals | rmse | nlpd | lml |",
         "|---|---|---|---|---|---|---|---|---|"]
for b in runs["benchmarks"]:
    name = b["name"].replace("/iterations:1", "").replace("/process_time", "").replace("/real_time", "")
    f = lambda k, fmt="{:.4g}": fmt.format(b[k]) if k in b else ""
    lines.append(f"| {name} | {b['real_time']:.1f} | {b['cpu_time']:.1f} | {f('fits','{:.0f}')} | "
                 f"{f('fit_s','{:.2f}')} | {f('evals','{:.0f}')} | {f('rmse')} | {f('nlpd')} | {f('lml','{:.3f}')} |")
sk = out / "sklearn_exact_fit.json"
if sk.exists():
    s = json.loads(sk.read_text())
    lines += ["", f"sklearn exact fit (n={s['n']}, D={s['D']}, same data and start as BM_ExactFit/0): "
              f"wall {s['wall_s']:.1f} s, CPU {s['cpu_s']:.1f} s, LML {s['lml']:.3f}."]
(out / "summary.md").write_text("\n".join(lines) + "\n")
print("\n".join(lines))
PY
