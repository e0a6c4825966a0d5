#!/usr/bin/python3
"""Reference values for the gp module's tests, computed with scikit-learn.

Writes tests/gp/fixtures/sklearn_d{3,16}.txt: a sequence of named matrices, each as a header line
"name rows cols" followed by rows of numbers (repr precision). Kernel: ConstantKernel * RBF(ARD)
+ WhiteKernel, normalize_y=False, alpha=0, i.e. exactly the zero-mean SE-ARD GP with
theta = [log sf^2, log l_1..log l_D, log sn^2] in sklearn's order.

Usage: scripts/gp_fixtures.py [output_dir]
       scripts/gp_fixtures.py --fixed-only output_dir   # skip the optimized fits (used by a test)
       scripts/gp_fixtures.py sklearn-bench data.csv   # times sklearn's exact fit (bench reference)
"""
import json
import os
import sys
import time
from pathlib import Path

import numpy as np
from sklearn.gaussian_process import GaussianProcessRegressor
from sklearn.gaussian_process.kernels import RBF, ConstantKernel, WhiteKernel


def kernel(sf2, lengths, noise, bounds=(1e-8, 1e8)):
    return (ConstantKernel(sf2, constant_value_bounds=bounds) *
            RBF(length_scale=np.asarray(lengths, dtype=float), length_scale_bounds=bounds) +
            WhiteKernel(noise, noise_level_bounds=bounds))


def make_data(d, n, nstar, rng):
    X = rng.normal(size=(n, d))
    X[:, 0] *= 2.0
    y = np.sin(X[:, 0]) + 0.5 * X[:, 1] ** 2 - 0.3 * X[:, 2] + 0.1 * rng.normal(size=n)
    Xs = rng.normal(size=(nstar, d))
    return X, y, Xs


def write(path, blocks):
    with open(path, "w") as f:
        for name, a in blocks:
            a = np.atleast_2d(np.asarray(a, dtype=float))
            if a.shape[0] == 1 and name not in ("theta_fixed", "theta_opt", "grad_fixed", "start"):
                a = a.T  # vectors as columns
            f.write(f"{name} {a.shape[0]} {a.shape[1]}\n")
            for row in a:
                f.write(" ".join(repr(float(v)) for v in row) + "\n")


def fixture(d, seed, outdir, optimize=True):
    rng = np.random.default_rng(seed)
    X, y, Xs = make_data(d, 200, 50, rng)
    lengths = np.linspace(0.8, 4.0, d)
    k = kernel(1.3, lengths, 0.05)
    gp = GaussianProcessRegressor(kernel=k, optimizer=None, alpha=0.0, normalize_y=False).fit(X, y)
    theta = gp.kernel_.theta
    lml, grad = gp.log_marginal_likelihood(theta, eval_gradient=True, clone_kernel=False)
    mean, std = gp.predict(Xs, return_std=True)

    if not optimize:
        write(outdir / f"sklearn_d{d}.txt", [
            ("X", X), ("y", y), ("Xstar", Xs), ("theta_fixed", theta), ("lml_fixed", [lml]),
            ("grad_fixed", grad), ("mean_fixed", mean), ("std_fixed", std)])
        return
    # MATLAB fitrgp's default start: l_d = std(x_d), sf = sn = std(y)/sqrt(2) (sample std).
    sy = np.std(y, ddof=1)
    start = kernel(sy ** 2 / 2, np.std(X, axis=0, ddof=1), sy ** 2 / 2)
    t0 = time.time()
    opt = GaussianProcessRegressor(kernel=start, alpha=0.0, normalize_y=False,
                                   n_restarts_optimizer=0).fit(X, y)
    print(f"D={d}: sklearn fit {time.time() - t0:.2f} s, LML {opt.log_marginal_likelihood_value_:.6f}")
    write(outdir / f"sklearn_d{d}.txt", [
        ("X", X), ("y", y), ("Xstar", Xs),
        ("theta_fixed", theta), ("lml_fixed", [lml]), ("grad_fixed", grad),
        ("mean_fixed", mean), ("std_fixed", std),
        ("start", start.theta), ("theta_opt", opt.kernel_.theta),
        ("lml_opt", [opt.log_marginal_likelihood_value_]),
    ])


def blas_libraries():
    """The BLAS/LAPACK shared objects this process actually loaded (numpy's config can't tell)."""
    with open("/proc/self/maps") as f:
        return sorted({l.split()[-1] for l in f if "blas" in l or "lapack" in l})


def sklearn_bench(csv):
    """One exact fit from MATLAB's default start on the data bench_gp_fit --dump_exact_data wrote."""
    from scipy.optimize import minimize
    data = np.loadtxt(csv, delimiter=",")
    X, y = data[:, :-1], data[:, -1]
    sy = np.std(y, ddof=1)
    k = (ConstantKernel(sy ** 2 / 2, constant_value_bounds=(1e-5, 1e5)) *
         RBF(length_scale=np.std(X, axis=0, ddof=1), length_scale_bounds=(1e-5, 1e5)) +
         WhiteKernel(sy ** 2 / 2, noise_level_bounds=((1e-2 * sy) ** 2, 1e5)))
    stats = {}

    def lbfgsb(obj_func, initial_theta, bounds):
        # What sklearn's default "fmin_l_bfgs_b" does, keeping the iteration counts.
        res = minimize(obj_func, initial_theta, method="L-BFGS-B", jac=True, bounds=bounds)
        stats.update(nit=int(res.nit), nfev=int(res.nfev), message=str(res.message))
        return res.x, res.fun

    t0, c0 = time.time(), time.process_time()
    gp = GaussianProcessRegressor(kernel=k, alpha=0.0, normalize_y=False, n_restarts_optimizer=0,
                                  optimizer=lbfgsb).fit(X, y)
    print(json.dumps({"n": int(X.shape[0]), "D": int(X.shape[1]), "wall_s": time.time() - t0,
                      "cpu_s": time.process_time() - c0,
                      "lml": float(gp.log_marginal_likelihood_value_),
                      "kernel": str(gp.kernel_), **stats,
                      "blas": blas_libraries(),
                      "openblas_threads": os.environ.get("OPENBLAS_NUM_THREADS", ""),
                      "load_avg": os.getloadavg()}))


def main():
    if len(sys.argv) > 2 and sys.argv[1] == "sklearn-bench":
        sklearn_bench(sys.argv[2])
        return
    args = [a for a in sys.argv[1:] if a != "--fixed-only"]
    optimize = "--fixed-only" not in sys.argv
    outdir = Path(args[0]) if args else Path(__file__).resolve().parent.parent / "tests/gp/fixtures"
    outdir.mkdir(parents=True, exist_ok=True)
    fixture(3, 3, outdir, optimize)
    fixture(16, 16, outdir, optimize)


if __name__ == "__main__":
    main()
