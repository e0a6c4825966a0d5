#!/usr/bin/env bash
# Results do not depend on the thread count: extraction and odometry on 1 and 2 threads give
# bit-identical stores.
# Usage: threads.sh DEBIAS SOURCE_DIR DATA_DIR
set -euo pipefail
debias=$1 src=$2
job="$src/tests/integration/jobs/resume.yaml"
out=$(mktemp -d /tmp/debias-threads.XXXXXX)
trap 'rm -rf "$out"' EXIT
"$debias" run "$job" --set output="$out/t1" --threads 1 --stages extract,odometry,errors 2> "$out/t1.log"
"$debias" run "$job" --set output="$out/t2" --threads 2 --stages extract,odometry,errors 2> "$out/t2.log"
/usr/bin/python3 - "$out/t1/store/r0.h5" "$out/t2/store/r0.h5" <<'PY'
import sys, h5py, numpy as np
a, b = h5py.File(sys.argv[1], "r"), h5py.File(sys.argv[2], "r")
def walk(g, prefix=""):
    for k, v in g.items():
        p = prefix + "/" + k
        if isinstance(v, h5py.Dataset):
            yield p
        else:
            yield from walk(v, p)
n = 0
for p in walk(a):
    if p.endswith("seconds") or "/stats" in p:
        continue  # timings differ by nature
    assert np.array_equal(a[p][:], b[p][:]), f"{p} differs between 1 and 2 threads"
    n += 1
print(f"{n} datasets identical on 1 and 2 threads")
PY
