#!/usr/bin/env python3
"""kappa against strip length N: fits of kappa_inf + b/N, a + c ln N and 1/kappa = 1/kappa_inf + r/N.

  .venv/bin/python reproduce/length_fit.py results/table1.csv results/long_strips_T007.csv
      [--T 0.07] [--out results/length_fit_T007.json] [--figure results/length_fit_T007.png]
      [--green-kubo results/transport.json]

Weighted least squares with the runs' standard errors; chi-square per degree of freedom says
which form describes the data. The third form ("series") adds a resistance r/N in series with
the bulk one, as a strip not much longer than the mean free path has (a Knudsen layer at each
wall): it is fitted as 1/kappa against 1/N with errors kappa_err/kappa^2. Rows of every M are
used (M = 9 and 18 agree within errors in Table I); the N = 6 and 9 strips, shorter than 4h,
are left out of the fits. With --green-kubo the periodic fluid's Green-Kubo kappa (L = 36) is
drawn for comparison.
"""

import argparse
import csv
import json
from pathlib import Path


import numpy as np

REPO = Path(__file__).resolve().parents[1]
from lucy_kappa.stats import weighted_line_fit


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("tables", nargs="+")
    parser.add_argument("--T", type=float, default=0.07)
    parser.add_argument("--min-N", type=int, default=12)
    parser.add_argument("--out", default=str(REPO / "results" / "length_fit_T007.json"))
    parser.add_argument("--figure", default=str(REPO / "results" / "length_fit_T007.png"))
    parser.add_argument("--green-kubo", help="results/transport.json, for the Green-Kubo kappa")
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
    forms = (("inverse_N", 1.0 / N, kappa, error), ("log_N", np.log(N), kappa, error),
             ("series", 1.0 / N, 1.0 / kappa, error / kappa**2))
    for name, x, y, sigma in forms:
        params, cov, chi2 = weighted_line_fit(x[used], y[used], sigma[used])
        fits[name] = {"intercept": float(params[0]), "intercept_err": float(np.sqrt(cov[0, 0])),
                      "slope": float(params[1]), "slope_err": float(np.sqrt(cov[1, 1])),
                      "chi2": chi2, "dof": dof, "chi2_per_dof": chi2 / dof if dof > 0 else None}
    series = fits["series"]
    series["kappa_infinite"] = 1.0 / series["intercept"]
    series["kappa_infinite_err"] = series["intercept_err"] / series["intercept"] ** 2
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
    f = fits["series"]
    ax.plot(grid, 1.0 / (f["intercept"] + f["slope"] / grid), "C4-.",
            label=f"1/({f['intercept']:.3g} {f['slope']:+.3g}/N): kappa_inf = "
                  f"{f['kappa_infinite']:.3g} +/- {f['kappa_infinite_err']:.2g} "
                  f"(chi2/dof {f['chi2_per_dof']:.2g})")
    if args.green_kubo:
        gk = json.loads(Path(args.green_kubo).read_text())[f"{args.T:g}"]["green_kubo"]["36"]
        ax.axhspan(gk["kappa"] - gk["kappa_err"], gk["kappa"] + gk["kappa_err"], color="0.85",
                   label=f"Green-Kubo, periodic L = 36: {gk['kappa']:.3g} +/- "
                         f"{gk['kappa_err']:.2g}")
    ax.set_xscale("log")
    ax.set_xlabel("strip length N")
    ax.set_ylabel("kappa")
    ax.set_title(f"Gaussian strips, T = {args.T:g}")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(args.figure, dpi=130)


if __name__ == "__main__":
    main()
