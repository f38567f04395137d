#!/usr/bin/env python3
"""kappa of Gaussian strips against their length N, in units of the heat mean free path.

Usage, from the repository root:
    .venv/bin/python studies/long_strips/report.py [--runs runs/long_strips]

Points: the Gaussian rows of Table I (results/table1/table1.csv), the earlier long strips
(results/long_strips/earlier_T0xx.csv, blocks of 10 time units) and the campaign's folders
(studies/long_strips/points.csv; with --runs their folders are analysed into
results/long_strips/campaign.csv, replacing the rows of the same folders and keeping the
others; without it the committed campaign.csv stands).  A point measured by several independent runs is
their inverse-variance mean.  For each temperature, with the strips of N >= MIN_N:

    inverse_N   kappa = kappa_inf + b / N
    log_N       kappa = a + c ln N                (2d: the long-time tail of the heat current)
    series      1 / kappa = 1 / kappa_inf + r / N (a wall resistance in series with the bulk)
    power_N     kappa = a N^alpha                 (quasi-1d: alpha = 1/3 for a long narrow strip)
    series_log  1 / kappa = 1 / (a + c ln N) + r / N  (the wall resistance in series with a
                bulk that grows like ln N: Knudsen layers plus the 2d tail; three parameters)

weighted least squares with the runs' errors, chi-square and its p-value.  The heat mean free
path lambda = tau sqrt(pi T / 2), with tau the heat flux's integrated correlation time, and the
periodic fluid's Green-Kubo kappa by box side L come from results/green_kubo/green_kubo.json.
Writes results/long_strips/{kappa_vs_N.csv, fits.json, kappa_vs_N.md, kappa_vs_N.png}.
"""

import csv
import json
import math
from pathlib import Path

import numpy as np
from scipy import stats as scipy_stats
from scipy.optimize import curve_fit

from lucy_kappa.campaign import merge_table
from lucy_kappa.kappa import STRIP_COLUMNS, strip_rows
from lucy_kappa.stats import line_fit
from lucy_kappa.study import REPO, Study, read_rows

STUDY = Study.of(__file__)
OUT = STUDY.results
TABLE1 = Study("table1").results / "table1.csv"
EARLIER = [OUT / "earlier_T007.csv", OUT / "earlier_T054.csv"]
CAMPAIGN = OUT / "campaign.csv"
GREEN_KUBO = Study("green_kubo").results / "green_kubo.json"
MIN_N = 12  # strips shorter than 4h are left out of the fits
COLUMNS = ("T", "N", "M", "kappa", "kappa_err", "interior_T", "interior_T_min",
           "interior_T_max", "runs", "production_time", "source")


def strip_points(path, **fixed):
    """Gaussian rows of a results CSV as (T, N, M, kappa, kappa_err, run_length, source), with
    the fitted interior's mean temperature and range where the CSV records them (None else)."""
    rows = [r for r in read_rows(path) if r.get("thermostat", "G") == "G"]
    return [{"T": float(r["T"]), "N": int(r["N"]), "M": int(r["M"]),
             "kappa": float(r["kappa"]), "kappa_err": float(r["kappa_err"]),
             **{k: float(r[k]) if r.get(k) else None
                for k in ("interior_T", "interior_T_min", "interior_T_max")},
             "production_time": float(r["run_length"]),
             "source": str(Path(path).relative_to(REPO)), **fixed} for r in rows]


def combined(rows):
    """One row per (T, N, M): the inverse-variance mean of independent runs."""
    groups = {}
    for row in rows:
        groups.setdefault((row["T"], row["N"], row["M"]), []).append(row)
    out = []
    for (T, N, M), group in sorted(groups.items()):
        weights = np.array([1.0 / r["kappa_err"] ** 2 for r in group])
        values = np.array([r["kappa"] for r in group])
        interiors = [r for r in group if r["interior_T"] is not None]
        interior = ({"interior_T": float(np.mean([r["interior_T"] for r in interiors])),
                     "interior_T_min": min(r["interior_T_min"] for r in interiors),
                     "interior_T_max": max(r["interior_T_max"] for r in interiors)}
                    if interiors else dict.fromkeys(("interior_T", "interior_T_min",
                                                     "interior_T_max")))
        out.append({"T": T, "N": N, "M": M,
                    "kappa": float(np.sum(weights * values) / weights.sum()),
                    "kappa_err": float(1.0 / math.sqrt(weights.sum())), **interior,
                    "runs": len(group),
                    "production_time": sum(r["production_time"] for r in group),
                    "source": " + ".join(sorted({r["source"] for r in group}))})
    return out


def fit_forms(N, kappa, error):
    """The four fits of kappa(N) (module docstring) with chi-square, dof and p-value."""
    forms = {"inverse_N": (1.0 / N, kappa, error), "log_N": (np.log(N), kappa, error),
             "series": (1.0 / N, 1.0 / kappa, error / kappa**2),
             "power_N": (np.log(N), np.log(kappa), error / kappa)}
    fits = {name: line_fit(x, y, sigma) for name, (x, y, sigma) in forms.items()}
    series = fits["series"]
    series["kappa_infinite"] = 1.0 / series["intercept"] if series["intercept"] > 0 else None
    series["kappa_infinite_err"] = series["intercept_err"] / series["intercept"] ** 2
    if len(N) > 3:
        fits["series_log"] = series_log_fit(N, kappa, error, fits["log_N"])
    return fits


def series_log(n, a, c, r):
    return 1.0 / (1.0 / (a + c * np.log(n)) + r / n)


def series_log_fit(N, kappa, error, log_fit):
    """The three-parameter series_log form, started from the ln N fit and no wall term."""
    start = (log_fit["intercept"], log_fit["slope"], 0.0)
    try:
        params, cov = curve_fit(series_log, N, kappa, p0=start, sigma=error,
                                absolute_sigma=True, maxfev=20000)
    except RuntimeError as failure:  # no convergence: say so rather than invent a fit
        return {"failed": str(failure)}
    chi2 = float(np.sum(((kappa - series_log(N, *params)) / error) ** 2))
    dof = len(N) - 3
    errors = np.sqrt(np.diag(cov))
    return {"a": float(params[0]), "a_err": float(errors[0]), "c": float(params[1]),
            "c_err": float(errors[1]), "r": float(params[2]), "r_err": float(errors[2]),
            "chi2": chi2, "dof": dof,
            "p_value": float(scipy_stats.chi2.sf(chi2, dof)) if dof > 0 else None}


def curve(name, fit, grid):
    a, b = fit["intercept"], fit["slope"]
    return {"inverse_N": lambda n: a + b / n, "log_N": lambda n: a + b * np.log(n),
            "series": lambda n: 1.0 / (a + b / n),
            "power_N": lambda n: np.exp(a) * n ** b}[name](grid)


def write_markdown(points, fits, green_kubo, path):
    lines = []
    for T in sorted(fits):
        mfp = green_kubo.get(T, {}).get("heat_mean_free_path")
        lines += [f"**T = {T:g}**" + (f" (heat mean free path {mfp:.3g})" if mfp else ""), "",
                  "| N | M | N / mean free path | kappa | interior T (range) | runs | production "
                  "| source |",
                  "|---|---|---|---|---|---|---|---|"]
        for p in (p for p in points if p["T"] == T):
            ratio = f"{p['N'] / mfp:.3g}" if mfp else ""
            interior = (f"{p['interior_T']:.4g} ({p['interior_T_min']:.3g}-"
                        f"{p['interior_T_max']:.3g})" if p["interior_T"] is not None
                        else "not recorded")
            lines.append(f"| {p['N']} | {p['M']} | {ratio} | {p['kappa']:.4g} +/- "
                         f"{p['kappa_err']:.2g} ({100 * p['kappa_err'] / p['kappa']:.0f} %) | "
                         f"{interior} | {p['runs']} | {p['production_time']:g} | "
                         f"{p['source']} |")
        gk = green_kubo.get(T, {}).get("kappa_by_L", {})
        if gk:
            lines += ["", "Green-Kubo kappa of the periodic fluid (STACIE's Lorentz model, "
                      "results/green_kubo/runs.csv; the model rule's values, which the slow "
                      "part of the heat current makes larger, are in "
                      "results/green_kubo/model_rule.md), box side L: " + "; ".join(
                f"L = {L}: {v['kappa']:.4g} +/- {v['kappa_err']:.2g}" for L, v in gk.items())]
        lines += ["", f"Fits to N >= {MIN_N}:", "", "| form | intercept | slope | chi2 / dof "
                  "| p |", "|---|---|---|---|---|"]
        for name, f in fits[T].items():
            if name == "series_log":
                continue
            p_value = "" if f["p_value"] is None else f"{f['p_value']:.2g}"
            lines.append(f"| {name} | {f['intercept']:.4g} +/- {f['intercept_err']:.2g} | "
                         f"{f['slope']:.4g} +/- {f['slope_err']:.2g} | "
                         f"{f['chi2']:.1f} / {f['dof']} | {p_value} |")
        f = fits[T].get("series_log")
        if f and "failed" not in f:
            p_value = "" if f["p_value"] is None else f", p = {f['p_value']:.2g}"
            lines += ["", f"series_log: a = {f['a']:.4g} +/- {f['a_err']:.2g}, c = "
                      f"{f['c']:.4g} +/- {f['c_err']:.2g}, r = {f['r']:.4g} +/- {f['r_err']:.2g}"
                      f" (chi2 {f['chi2']:.1f} / {f['dof']}{p_value})"]
        elif f:
            lines += ["", f"series_log: the fit did not converge ({f['failed']})"]
        lines.append("")
    Path(path).write_text("\n".join(lines))


def figure(points, fits, green_kubo, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(9.5, 4.5))
    for color, T in zip(("C0", "C3"), sorted(fits)):
        gk = green_kubo.get(T, {})
        mfp = gk.get("heat_mean_free_path") or 1.0
        at_T = [p for p in points if p["T"] == T]
        N = np.array([p["N"] for p in at_T], dtype=float)
        ax.errorbar(N / mfp, [p["kappa"] for p in at_T], yerr=[p["kappa_err"] for p in at_T],
                    fmt="o", color=color, capsize=3, label=f"strips, T = {T:g}")
        grid = np.geomspace(MIN_N, max(N.max(), 300), 100)
        for name, style in (("log_N", "-"), ("series", "--"), ("power_N", ":")):
            values = curve(name, fits[T][name], grid)
            shown = values > 0  # the ln N line crosses zero at short N
            ax.plot(grid[shown] / mfp, values[shown], style, color=color, lw=1,
                    label=f"{name} (p = {fits[T][name]['p_value']:.2g}), T = {T:g}")
        for L, v in gk.get("kappa_by_L", {}).items():
            ax.errorbar([int(L) / mfp], [v["kappa"]], yerr=[v["kappa_err"]], fmt="s",
                        mfc="none", color=color, capsize=3)
    ax.plot([], [], "ks", mfc="none", label="Green-Kubo, periodic L x L (x = L / mean free path)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_ylim(bottom=0.5 * min(p["kappa"] for p in points))
    ax.set_xlabel("N / heat mean free path")
    ax.set_ylabel("kappa")
    # outside the axes: inside, it hid the shortest T = 0.07 strip
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def green_kubo_summary():
    """{T: {"heat_mean_free_path", "kappa_by_L"}} from the Green-Kubo study, if it ran."""
    if not GREEN_KUBO.exists():
        return {}
    data = json.loads(GREEN_KUBO.read_text())
    return {float(T): entry for T, entry in data["temperatures"].items()}


def main(argv=None):
    args = STUDY.arguments(__doc__, argv)
    if args.runs:
        merge_table(CAMPAIGN, strip_rows(args.runs), STRIP_COLUMNS)
    sources = [strip_points(TABLE1)] + [strip_points(path) for path in EARLIER if path.exists()]
    if CAMPAIGN.exists():
        sources.append(strip_points(CAMPAIGN))
    points = combined([row for rows in sources for row in rows])
    with open(OUT / "kappa_vs_N.csv", "w", newline="") as handle:
        writer = csv.DictWriter(handle, COLUMNS)
        writer.writeheader()
        writer.writerows(points)
    fits = {}
    for T in sorted({p["T"] for p in points}):
        used = [p for p in points if p["T"] == T and p["N"] >= MIN_N]
        N, kappa, error = (np.array([p[k] for p in used], dtype=float)
                           for k in ("N", "kappa", "kappa_err"))
        fits[T] = fit_forms(N, kappa, error)
    green_kubo = green_kubo_summary()
    (OUT / "fits.json").write_text(json.dumps(
        {f"{T:g}": {"min_N": MIN_N, "fits": f,
                    "heat_mean_free_path": green_kubo.get(T, {}).get("heat_mean_free_path")}
         for T, f in fits.items()}, indent=1) + "\n")
    write_markdown(points, fits, green_kubo, OUT / "kappa_vs_N.md")
    figure(points, fits, green_kubo, OUT / "kappa_vs_N.png")
    print(f"wrote {OUT / 'kappa_vs_N.md'}")


if __name__ == "__main__":
    main()
