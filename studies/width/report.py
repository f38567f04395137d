#!/usr/bin/env python3
"""kappa of Gaussian 4(N x M) strips against their width M at fixed N, and of wide strips.

Usage, from the repository root:
    .venv/bin/python studies/width/report.py [--runs runs/width]

With --runs the width campaign's folders (studies/width/points.csv) are analysed into
results/width/campaign.csv, replacing the rows of the same folders and keeping the others;
without it the committed campaign.csv stands.  The M = 9 strips of the same N and T come
from results/long_strips/kappa_vs_N.csv (pooled over their runs), as do the wide strips of
Table I.  For each (T, N): kappa against M, fitted as a constant and as a + b / M (a narrow
channel's one-dimensional transport adds to kappa where M is small: b > 0), with chi-square
and p-value.  Wide strips: those with M >= N / 2 (the paper's aspect) at T = 0.07, against N,
fitted as a + c ln N.  Every kappa carries the mean temperature of its fitted interior, and
the fits in M are repeated with each kappa moved to its series' mean interior temperature by
the periodic fluid's kappa ~ T^alpha (the Green-Kubo model rule's, results/green_kubo/
model_rule.json), so that widths
whose interiors sit at different temperatures are compared at one state.
Writes results/width/{campaign.csv, width.csv, width.json, width.md, width.png}.
"""

import csv
import json
from pathlib import Path

import numpy as np

from lucy_kappa.campaign import merge_table
from lucy_kappa.kappa import STRIP_COLUMNS, strip_rows
from lucy_kappa.stats import bracketing_fit, constant_fit, line_fit
from lucy_kappa.study import REPO, Study, read_rows

STUDY = Study.of(__file__)
OUT = STUDY.results
CAMPAIGN = OUT / "campaign.csv"
LONG_STRIPS = Study("long_strips").results / "kappa_vs_N.csv"
MODEL_RULE = Study("green_kubo").results / "model_rule.json"
COLUMNS = ("T", "N", "M", "kappa", "kappa_err", "interior_T", "interior_T_min",
           "interior_T_max", "production_time", "core_hours", "source")
WIDE_ASPECT = 0.5  # M / N of the paper's strips and wider
WIDE_MIN_N = 12    # wide strips shorter than 4h are left out of the fit in N


def _number(text):
    return float(text) if text not in ("", None) else None


def campaign_points(path=CAMPAIGN):
    """The rows of the width campaign's table as points (COLUMNS)."""
    return [{"T": float(r["T"]), "N": int(r["N"]), "M": int(r["M"]),
             "kappa": float(r["kappa"]), "kappa_err": float(r["kappa_err"]),
             **{k: _number(r[k]) for k in ("interior_T", "interior_T_min", "interior_T_max")},
             "production_time": float(r["run_length"]),
             "core_hours": (_number(r.get("core_seconds")) or 0.0) / 3600.0,
             "source": str(path.relative_to(REPO))} for r in read_rows(path)]


def long_strip_points(path=LONG_STRIPS):
    """The strips of the long-strip study (pooled over runs) as points (COLUMNS)."""
    return [{"T": float(r["T"]), "N": int(r["N"]), "M": int(r["M"]),
             "kappa": float(r["kappa"]), "kappa_err": float(r["kappa_err"]),
             **{k: _number(r[k]) for k in ("interior_T", "interior_T_min", "interior_T_max")},
             "production_time": float(r["production_time"]), "core_hours": None,
             "source": r["source"]} for r in read_rows(path)]


def width_series(points):
    """{(T, N): points by M} for every (T, N) measured at more than one width."""
    series = {}
    for p in points:
        series.setdefault((p["T"], p["N"]), []).append(p)
    return {key: sorted(group, key=lambda p: p["M"]) for key, group in sorted(series.items())
            if len({p["M"] for p in group}) > 1}


def width_fits(group):
    """Constant and a + b / M fits of kappa against M, and narrowest minus widest in sigma."""
    M, kappa, error = (np.array([p[k] for p in group], dtype=float)
                       for k in ("M", "kappa", "kappa_err"))
    fits = {"constant": constant_fit(kappa, error)}
    if len(M) >= 3:
        fits["inverse_M"] = line_fit(1.0 / M, kappa, error)
    narrow, wide = group[0], group[-1]
    fits["narrowest_minus_widest"] = {
        "M": [narrow["M"], wide["M"]], "difference": narrow["kappa"] - wide["kappa"],
        "sigma": (narrow["kappa"] - wide["kappa"]) / float(np.hypot(narrow["kappa_err"],
                                                                     wide["kappa_err"]))}
    return fits


def kappa_of_T_fits(path=MODEL_RULE):
    """The periodic fluid's kappa ~ T^alpha fits of model_rule.json ({} without the file)."""
    return json.loads(Path(path).read_text()).get("kappa_of_T", {}) if Path(path).exists() else {}


def at_mean_interior_T(group, kappa_of_T):
    """(T_mean, alpha, the group's points with kappa and its error times (T_mean /
    interior_T)^alpha): every width at the group's mean interior temperature, alpha that of
    the kappa_of_T fit bracketing T_mean; None where a point has no interior temperature or
    no fit brackets T_mean."""
    if any(p["interior_T"] is None for p in group):
        return None
    T_mean = float(np.mean([p["interior_T"] for p in group]))
    found = bracketing_fit(kappa_of_T, T_mean)
    if found is None:
        return None
    alpha = found[1]["alpha"]
    moved = [dict(p, kappa=p["kappa"] * factor, kappa_err=p["kappa_err"] * factor)
             for p in group for factor in [(T_mean / p["interior_T"]) ** alpha]]
    return T_mean, alpha, moved


def series_fits(group, kappa_of_T):
    """width_fits of a (T, N) series, and where at_mean_interior_T can move it, the same fits
    there with its temperature, alpha, widths and moved kappa ("at_mean_interior_T")."""
    fits = width_fits(group)
    moved = at_mean_interior_T(group, kappa_of_T)
    if moved:
        T_mean, alpha, points_there = moved
        fits["at_mean_interior_T"] = dict(
            width_fits(points_there), T=T_mean, alpha=alpha,
            M=[p["M"] for p in points_there], kappa=[p["kappa"] for p in points_there])
    return fits


def wide_strips(points, T=0.07):
    """The strips at T of M >= WIDE_ASPECT N, one per N (the widest), by N."""
    by_N = {}
    for p in points:
        if p["T"] == T and p["M"] >= WIDE_ASPECT * p["N"]:
            if p["N"] not in by_N or p["M"] > by_N[p["N"]]["M"]:
                by_N[p["N"]] = p
    return [by_N[N] for N in sorted(by_N)]


def _pm(value, error):
    return f"{value:.4g} +/- {error:.2g}"


def _interior(p):
    if p["interior_T"] is None:
        return "not recorded"
    return f"{p['interior_T']:.4g} ({p['interior_T_min']:.3g}-{p['interior_T_max']:.3g})"


def _fit_cells(f):
    """The markdown cells of a width_fits result: the constant (chi2 / dof, p), b of a + b / M
    (chi2 / dof), narrowest minus widest."""
    c, d, inverse = f["constant"], f["narrowest_minus_widest"], f.get("inverse_M")
    p_text = "" if c["p_value"] is None else f", {c['p_value']:.2g}"
    inverse_text = (f"{_pm(inverse['slope'], inverse['slope_err'])} ({inverse['chi2']:.1f}"
                    f" / {inverse['dof']})" if inverse else "too few widths")
    return (f"{_pm(c['value'], c['error'])} ({c['chi2']:.1f} / {c['dof']}{p_text}) | "
            f"{inverse_text} | M = {d['M'][0]} - {d['M'][1]}: {d['difference']:.3g} "
            f"({d['sigma']:.1f} sigma)")


def write_markdown(series, fits, wide, wide_fit, path):
    lines = ["kappa of Gaussian 4(N x M) strips by width M at fixed length N "
             "(studies/width/report.py); interior T: the mean temperature of the fitted bins "
             "(their range).", "",
             "| T | N | M | kappa | interior T (range) | production | core-hours | source |",
             "|---|---|---|---|---|---|---|---|"]
    for (T, N), group in series.items():
        for p in group:
            hours = f"{p['core_hours']:.2f}" if p["core_hours"] else ""
            lines.append(f"| {T:g} | {N} | {p['M']} | {_pm(p['kappa'], p['kappa_err'])} "
                         f"({100 * p['kappa_err'] / p['kappa']:.0f} %) | {_interior(p)} | "
                         f"{p['production_time']:g} | {hours} | {p['source']} |")
    lines += ["", "Fits in M at fixed N:", "",
              "| T | N | constant (chi2 / dof, p) | a + b / M: b (chi2 / dof, p) "
              "| narrowest - widest |", "|---|---|---|---|---|"]
    for (T, N), f in fits.items():
        lines.append(f"| {T:g} | {N} | {_fit_cells(f)} |")
    moved = {key: f["at_mean_interior_T"] for key, f in fits.items() if "at_mean_interior_T" in f}
    if moved:
        lines += ["", "The same fits with each kappa moved to its series' mean interior temperature "
                  "by the periodic fluid's kappa ~ T^alpha (results/green_kubo/model_rule.json):", "",
                  "| T | N | mean interior T, alpha | kappa by M there | constant (chi2 / dof, p) "
                  "| a + b / M: b (chi2 / dof) | narrowest - widest |", "|---|---|---|---|---|---|---|"]
        for (T, N), f in moved.items():
            by_M = ", ".join(f"{M}: {k:.4g}" for M, k in zip(f["M"], f["kappa"]))
            lines.append(f"| {T:g} | {N} | {f['T']:.4g}, {f['alpha']:.3g} | {by_M} | "
                         f"{_fit_cells(f)} |")
    lines += ["", "Wide strips (M >= N / 2) at T = 0.07:", "",
              "| N | M | kappa | interior T | source |", "|---|---|---|---|---|"]
    lines += [f"| {p['N']} | {p['M']} | {_pm(p['kappa'], p['kappa_err'])} | {_interior(p)} | "
              f"{p['source']} |" for p in wide]
    if wide_fit:
        lines += ["", f"a + c ln N over the wide strips of N >= {WIDE_MIN_N}: c = "
                  f"{_pm(wide_fit['slope'], wide_fit['slope_err'])} (chi2 "
                  f"{wide_fit['chi2']:.1f} / {wide_fit['dof']})"]
    lines.append("")
    Path(path).write_text("\n".join(lines))


def figure(series, wide, narrow, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (by_M, by_N) = plt.subplots(1, 2, figsize=(10, 4))
    for index, ((T, N), group) in enumerate(series.items()):
        scale = group[0]["kappa"]  # each series relative to its narrowest strip
        by_M.errorbar([p["M"] for p in group], [p["kappa"] / scale for p in group],
                      yerr=[p["kappa_err"] / scale for p in group], fmt="o-", capsize=3,
                      color=f"C{index}", label=f"T = {T:g}, N = {N}")
    by_M.set_xscale("log")
    by_M.set_xlabel("strip width M")
    by_M.set_ylabel("kappa / kappa(M = 9)")
    by_M.legend(fontsize=8)
    for points, style, label in ((narrow, "o", "M = 9"), (wide, "s", "M >= N / 2")):
        by_N.errorbar([p["N"] for p in points], [p["kappa"] for p in points],
                      yerr=[p["kappa_err"] for p in points], fmt=style, capsize=3, label=label)
    by_N.set_xscale("log")
    by_N.set_xlabel("strip length N")
    by_N.set_ylabel("kappa, T = 0.07")
    by_N.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def main(argv=None):
    args = STUDY.arguments(__doc__, argv)
    OUT.mkdir(parents=True, exist_ok=True)
    if args.runs:
        merge_table(CAMPAIGN, strip_rows(args.runs), STRIP_COLUMNS)
    measured = campaign_points() if CAMPAIGN.exists() else []
    earlier = long_strip_points()
    widths = {(p["T"], p["N"]) for p in measured}
    points = measured + [p for p in earlier if (p["T"], p["N"]) in widths or
                         p["M"] >= WIDE_ASPECT * p["N"]]
    series = width_series(points)
    kappa_of_T = kappa_of_T_fits()
    fits = {key: series_fits(group, kappa_of_T) for key, group in series.items()}
    wide = wide_strips(points)
    long_enough = [p for p in wide if p["N"] >= WIDE_MIN_N]
    wide_fit = (dict(line_fit(np.log([p["N"] for p in long_enough]),
                              np.array([p["kappa"] for p in long_enough]),
                              np.array([p["kappa_err"] for p in long_enough])),
                     N=[p["N"] for p in long_enough])
                if len(long_enough) >= 3 else None)
    with open(OUT / "width.csv", "w", newline="") as handle:
        writer = csv.DictWriter(handle, COLUMNS)
        writer.writeheader()
        writer.writerows(sorted(points, key=lambda p: (p["T"], p["N"], p["M"])))
    (OUT / "width.json").write_text(json.dumps(
        {"width_fits": {f"T{T:g}_N{N}": f for (T, N), f in fits.items()},
         "wide_strips": wide, "wide_strips_log_N": wide_fit}, indent=1) + "\n")
    write_markdown(series, fits, wide, wide_fit, OUT / "width.md")
    narrow = [p for p in earlier if p["T"] == 0.07 and p["M"] == 9]
    figure(series, wide, narrow, OUT / "width.png")
    print(f"wrote {OUT / 'width.md'}")


if __name__ == "__main__":
    main()
