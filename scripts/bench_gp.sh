#!/usr/bin/env bash
# Runs the gp benchmarks (bench/gp_fit.cpp) group by group and writes results/gp/:
#   bench_<group>.json      Google Benchmark output (real time, process CPU time, counters)
#   summary.md              all groups as one markdown table
#   sklearn_exact_fit.json  (only with SKLEARN=1) sklearn's exact fit on BM_ExactFit's data
# Usage: scripts/bench_gp.sh [build_dir]
#   GP_GROUPS="exact store cv3 cv16 tradeoff3 tradeoff16 tradeoff_all" (default: all but tradeoff_all,
#   VFE with all 21k points for the hyperparameters, which takes minutes per fit)
#   STORE=<dir>   pipeline store for the "store" group (default results/sim-kitti-short/store, read only)
#   SKLEARN=1     also time sklearn's exact fit on BM_ExactFit's data; OPENBLAS_DIR=<dir with
#                 libblas.so.3> runs it on that OpenBLAS (2 threads) instead of the system BLAS, e.g.
#                 `apt-get download libopenblas0-pthread && dpkg -x libopenblas0-pthread_*.deb ob`
#                 -> OPENBLAS_DIR=$PWD/ob/usr/lib/x86_64-linux-gnu/openblas-pthread
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build-gp}
out=$root/results/gp
mkdir -p "$out"
ninja -C "$build" bench_gp_fit bench_gp_cv_store >/dev/null
bench=$build/bench/bench_gp_fit
store=${STORE:-$root/results/sim-kitti-short/store}

declare -A filter=(
  [cv3]='BM_CvWorkload/3/'
  [cv16]='BM_CvWorkload/16/'
  [tradeoff3]='BM_Tradeoff<.*>/3/((64|128|256)/4000/500|128/4000/0|1000|2000)/'
  [tradeoff16]='BM_Tradeoff<.*>/16/((64|128|256)/4000/500|128/4000/0|1000|2000)/'
  [tradeoff_all]='BM_Tradeoff<.*>/(3|16)/128/0/500/'
  [exact]='BM_ExactFit'
  [store]='BM_StoreCv<.*Vfe>/|BM_StoreCv<.*SubsetOfData>/[0-9]+/5/'
)
for g in ${GP_GROUPS:-exact store cv3 cv16 tradeoff3 tradeoff16}; do
  prog=$bench
  extra=()
  if [[ $g == store ]]; then prog=$build/bench/bench_gp_cv_store; extra=(--store="$store"); fi
  "$prog" "${extra[@]}" --benchmark_filter="${filter[$g]}" --benchmark_out="$out/bench_$g.json" \
    --benchmark_out_format=json
done

if [[ "${SKLEARN:-0}" == 1 ]]; then
  tmp=$(mktemp -d)
  "$bench" --dump_exact_data="$tmp/exact2000.csv"
  LD_LIBRARY_PATH=${OPENBLAS_DIR:-} OPENBLAS_NUM_THREADS=2 /usr/bin/python3 "$root/scripts/gp_fixtures.py" \
    sklearn-bench "$tmp/exact2000.csv" > "$out/sklearn_exact_fit.json"
  rm -rf "$tmp"
fi

/usr/bin/python3 - "$out" <<'PY'
import json, sys, pathlib
out = pathlib.Path(sys.argv[1])
lines = ["# gp benchmarks", "",
         "Times in seconds: wall (real) and process CPU (all threads). Every row is a single run",
         "(Iterations(1)), so its value is the median. fit_s is the mean wall time of one fit.", "",
         "| group | benchmark | wall s | CPU s | fits | fit_s | evals | rmse | nlpd | lml | load avg |",
         "|---|---|---|---|---|---|---|---|---|---|---|"]
for path in sorted(out.glob("bench_*.json")):
    runs = json.loads(path.read_text())
    load = "/".join(f"{x:.1f}" for x in runs["context"].get("load_avg", []))
    for b in runs["benchmarks"]:
        name = b["name"].replace("/iterations:1", "").replace("/process_time", "").replace("/real_time", "")
        f = lambda k, fmt="{:.4g}": fmt.format(b[k]) if k in b else ""
        lines.append(f"| {path.stem[6:]} | {name} | {b['real_time']:.1f} | {b['cpu_time']:.1f} | {f('fits','{:.0f}')} | "
                     f"{f('fit_s','{:.2f}')} | {f('evals','{:.0f}')} | {f('rmse')} | {f('nlpd')} | "
                     f"{f('lml','{:.3f}')} | {load} |")
sk = out / "sklearn_exact_fit.json"
if sk.exists():
    s = json.loads(sk.read_text())
    lines += ["", f"sklearn exact fit (n={s['n']}, D={s['D']}, same data and start as BM_ExactFit/0): "
              f"wall {s['wall_s']:.1f} s, CPU {s['cpu_s']:.1f} s, LML {s['lml']:.3f}."]
(out / "summary.md").write_text("\n".join(lines) + "\n")
print("\n".join(lines))
PY
