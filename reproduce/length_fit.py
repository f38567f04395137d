#!/usr/bin/python3
"""kappa against strip length N: fits of kappa_inf + b/N and a + c ln N to the Gaussian strips at T = 0.07.

  /usr/bin/python3 reproduce/length_fit.py results/table1.csv results/long_strips_T007.csv
      [--T 0.07] [--out results/length_fit_T007.json] [--figure results/length_fit_T007.png]

Weighted least squares with the runs' standard errors; chi-square per degree of freedom says
which form describes the data. Rows of every M are used (M = 9 and 18 agree within errors in
Table I); the N = 6 and 9 strips, shorter than 4h, are left out of the fits.
"""

import argparse
import csv
import json
from pathlib import Path

import sys

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "analysis"))
from lucy_kappa.stats import weighted_line_fit  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("tables", nargs="+")
    parser.add_argument("--T", type=float, default=0.07)
    parser.add_argument("--min-N", type=int, default=12)
    parser.add_argument("--out", default=str(REPO / "results" / "length_fit_T007.json"))
    parser.add_argument("--figure", default=str(REPO / "results" / "length_fit_T007.png"))
    args = parser.parse_args()
    rows = []
    for table in args.tables:
        with open(table) as handle:
            rows += [r for r in csv.DictReader(handle)
                     if r["thermostat"] == "G" and float(r["T"]) == args.T]
    N = np.array([float(r["N"]) for r in rows])
    kappa = np.array([float(r["kappa"]) for r in rows])
    error = np.array([float(r["kappa_err"]) for r in rows])
    used = N >= args.min_N
    dof = int(used.sum()) - 2
    fits = {}
    for name, x in (("inverse_N", 1.0 / N), ("log_N", np.log(N))):
        params, cov, chi2 = weighted_line_fit(x[used], kappa[used], error[used])
        fits[name] = {"intercept": float(params[0]), "intercept_err": float(np.sqrt(cov[0, 0])),
                      "slope": float(params[1]), "slope_err": float(np.sqrt(cov[1, 1])),
                      "chi2": chi2, "dof": dof, "chi2_per_dof": chi2 / dof if dof > 0 else None}
    result = {"T": args.T, "points": [{"N": int(n), "M": int(r["M"]), "dt": float(r["dt"]),
                                        "kappa": k, "kappa_err": e}
                                       for n, r, k, e in zip(N, rows, kappa, error)],
              "fits": fits, "kappa_infinite_from_inverse_N": fits["inverse_N"]["intercept"],
              "kappa_infinite_from_inverse_N_err": fits["inverse_N"]["intercept_err"]}
    Path(args.out).write_text(json.dumps(result, indent=1) + "\n")
    print(json.dumps(fits, indent=1))

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 4))
    for M in sorted({int(r["M"]) for r in rows}):
        pick = np.array([int(r["M"]) == M for r in rows])
        ax.errorbar(N[pick], kappa[pick], yerr=error[pick], fmt="o", capsize=3, label=f"M = {M}")
    grid = np.linspace(args.min_N, max(N.max(), 200), 200)
    f = fits["inverse_N"]
    ax.plot(grid, f["intercept"] + f["slope"] / grid, "C3-",
            label=f"{f['intercept']:.2f} {f['slope']:+.1f}/N (chi2/dof {f['chi2_per_dof']:.2g})")
    f = fits["log_N"]
    ax.plot(grid, f["intercept"] + f["slope"] * np.log(grid), "C2--",
            label=f"{f['intercept']:.2f} {f['slope']:+.2f} ln N (chi2/dof {f['chi2_per_dof']:.2g})")
    ax.set_xscale("log")
    ax.set_xlabel("strip length N")
    ax.set_ylabel("kappa")
    ax.set_title(f"Gaussian strips, T = {args.T:g}")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(args.figure, dpi=130)


if __name__ == "__main__":
    main()
