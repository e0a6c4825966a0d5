#!/usr/bin/env bash
# The correction's benchmark suite: every job in jobs/suite/ (simulated configurations that the
# correction's settings were not chosen on: other sensor units, bias sizes, worlds, sequence counts
# and lengths), each run with the default settings and with the paper's, then one table of what
# each got against the uncorrected odometry and the oracle, written to results/suite/README.md.
#
#   scripts/suite.sh                    # every configuration in jobs/suite/ (about 35 min on 2 cores)
#   scripts/suite.sh --full             # and the full-length jobs/suite/full/ (about an hour more)
#   scripts/suite.sh --only worlds-default,worlds-ideal
#   scripts/suite.sh --variant NAME 'stages.cv.selection=always_gp stages.cv.slow_inputs=0'
#                                       # an extra setting, on the stores the default run made
#   scripts/suite.sh --no-variants      # the default settings only (the paper's are not rerun)
#   scripts/suite.sh --force-cv         # recompute cv and what follows (after a code change;
#                                       # the GP fits are reused from store/cv_fits.h5 when valid)
#   scripts/suite.sh --table-only       # rewrite the table from what is on disk
#   scripts/suite.sh --calibration-from calibrated --variant calibrated-scale-1 '...'
#                                       # the variants link the calibrate stage's files of that
#                                       # variant (its n(n-1) odometry runs are not repeated)
#
# A variant runs cv, calibrate, correct, report and diagnose only, in <output>/variants/NAME/ with the
# sequence stores hard-linked from the default run (calibrate's files too: they stay current
# unless the variant changes its settings) (a writing stage replaces a store by rename, so
# the default run's files are never touched).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${DEBIAS_BUILD:-build}
debias="$build/debias"
full=0
only=""
table_only=0
force_cv=()
calibration_from=""
declare -a variant_names=("paper")
declare -A variant_sets=(
  ["paper"]="stages.cv.inputs=frame stages.cv.target_clip=0 stages.cv.selection=always_gp stages.cv.slow_inputs=0 stages.cv.variance_gate=0 stages.calibrate.enabled=false"
)
while [ $# -gt 0 ]; do
  case "$1" in
    --full) full=1 ;;
    --only) only="$2"; shift ;;
    --calibration-from) calibration_from="$2"; shift ;;
    --table-only) table_only=1 ;;
    --no-variants) variant_names=() ;;
    --force-cv) force_cv=(--force) ;;
    --variant) variant_names+=("$2"); variant_sets["$2"]="$3"; shift 2 ;;
    *) echo "suite.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
  shift
done

jobs=(jobs/suite/*.yaml)
if [ "$full" = 1 ]; then jobs+=(jobs/suite/full/*.yaml); fi
if [ -n "$only" ]; then
  selected=()
  IFS=, read -ra wanted <<< "$only"
  for j in "${jobs[@]}"; do
    for w in "${wanted[@]}"; do [ "$(basename "$j" .yaml)" = "$w" ] && selected+=("$j"); done
  done
  jobs=("${selected[@]}")
fi

output_of() { sed -n 's/^output: *//p' "$1" | head -1; }

if [ "$table_only" = 0 ]; then
  [ -x "$debias" ] || { echo "suite.sh: no $debias (build first, or set DEBIAS_BUILD)" >&2; exit 2; }
  for job in "${jobs[@]}"; do
    out=$(output_of "$job")
    echo "== $job -> $out" >&2
    start=$(date +%s)
    stamp=$(mktemp)
    if [ ${#force_cv[@]} -gt 0 ]; then
      "$debias" run "$job" --stages extract,odometry,errors
      "$debias" run "$job" --stages cv,calibrate,correct,report,diagnose --force
    else
      "$debias" run "$job"
    fi
    # The table quotes one whole run: a rerun that only redid cv and what follows keeps the time
    # of the last run that extracted every sequence.
    if [ -z "$(find "$out/store" -name extract.h5 ! -newer "$stamp" 2>/dev/null)" ]; then
      echo "$(( $(date +%s) - start ))" > "$out/wall_seconds.txt"
    fi
    rm -f "$stamp"
    for v in "${variant_names[@]+"${variant_names[@]}"}"; do
      vout="$out/variants/$v"
      mkdir -p "$vout/store"
      # The per-sequence stages before cv, hard-linked (every writer replaces a file by rename,
      # so a link is never written through); the entry points store/<seq>.h5 are rewritten.
      for d in "$out"/store/*/; do
        seq=$(basename "$d")
        [ "$seq" = "*" ] && continue
        mkdir -p "$vout/store/$seq"
        for g in extract odometry errors lasers calibrated; do
          from="$d"
          if [ -n "$calibration_from" ] && [ "$v" != "$calibration_from" ] && { [ "$g" = lasers ] || [ "$g" = calibrated ]; }; then
            from="$out/variants/$calibration_from/store/$seq"
          fi
          [ -e "$from/$g.h5" ] && ln -f "$from/$g.h5" "$vout/store/$seq/$g.h5"
        done
      done
      # A variant keeps the GP fits it made itself (keyed by their settings, so never stale).
      [ -e "$out/store/cv_fits.h5" ] && [ ! -e "$vout/store/cv_fits.h5" ] && ln -f "$out/store/cv_fits.h5" "$vout/store/cv_fits.h5"
      sets=(--set "output=$vout")
      for s in ${variant_sets[$v]}; do sets+=(--set "$s"); done
      echo "== $job variant $v: ${variant_sets[$v]}" >&2
      "$debias" run "$job" "${sets[@]}" --stages cv,calibrate,correct,report,diagnose "${force_cv[@]+"${force_cv[@]}"}"
      echo "${variant_sets[$v]}" > "$vout/settings.txt"
    done
  done
fi

# The table covers every configuration that has results on disk, not only those run now.
"${DEBIAS_PYTHON:-/usr/bin/python3}" scripts/suite_table.py --out results/suite/README.md jobs/suite/*.yaml jobs/suite/full/*.yaml
echo "table: results/suite/README.md" >&2
