"""Compares two HDF5 files object by object: every dataset bit for bit, every attribute equal.

Usage: compare_stores.py A B [--ignore-attr NAME ...] [--ignore-object PATH ...]
The attributes a write stamps (identity, and timings) differ between two runs of the same
computation; name them with --ignore-attr, and datasets of timings with --ignore-object.
"""
import sys

import h5py
import numpy as np


def walk(f):
    out = {"/": f}

    def add(name, obj):
        out[name] = obj  # returns None: visititems stops at the first callback returning a value

    f.visititems(add)
    return out


def main():
    args = sys.argv[1:]
    ignore, skip = set(), set()
    for flag, into in (("--ignore-attr", ignore), ("--ignore-object", skip)):
        while flag in args:
            i = args.index(flag)
            into.add(args[i + 1])
            del args[i : i + 2]
    a_path, b_path = args
    a, b = h5py.File(a_path, "r"), h5py.File(b_path, "r")
    oa, ob = walk(a), walk(b)
    for name in skip:
        oa.pop(name, None)
        ob.pop(name, None)
    problems = []
    if set(oa) != set(ob):
        problems.append(f"objects only in {a_path}: {sorted(set(oa) - set(ob))[:5]}, "
                        f"only in {b_path}: {sorted(set(ob) - set(oa))[:5]}")
    for name in sorted(set(oa) & set(ob)):
        x, y = oa[name], ob[name]
        if isinstance(x, h5py.Dataset):
            if not isinstance(y, h5py.Dataset) or x.shape != y.shape or x.dtype != y.dtype:
                problems.append(f"{name}: shape or type differs")
            elif x.dtype.kind in "fiu" and np.asarray(x[()]).tobytes() != np.asarray(y[()]).tobytes():
                problems.append(f"{name}: values differ")
            elif x.dtype.kind not in "fiu" and not np.array_equal(x[()], y[()]):
                problems.append(f"{name}: values differ")
        ka, kb = set(x.attrs) - ignore, set(y.attrs) - ignore
        if ka != kb:
            problems.append(f"{name}: attributes {sorted(ka ^ kb)} in only one file")
        for k in sorted(ka & kb):
            va, vb = x.attrs[k], y.attrs[k]
            if isinstance(va, (np.ndarray, np.floating, float)) or isinstance(vb, (np.ndarray, np.floating, float)):
                # Bits, like the datasets: a NaN attribute (a quantity not measured) equals itself.
                same = np.asarray(va).tobytes() == np.asarray(vb).tobytes() if np.asarray(va).dtype.kind == "f" \
                    else np.array_equal(np.asarray(va), np.asarray(vb))
            else:
                same = va == vb
            if not same:
                problems.append(f"{name}@{k}: {va!r} != {vb!r}")
    if problems:
        print(f"{a_path} and {b_path} differ:")
        for p in problems[:30]:
            print("  " + p)
        sys.exit(1)
    print(f"identical: {b_path} ({len(oa)} objects)")


main()
