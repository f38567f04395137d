#!/usr/bin/env python3
"""Is the shock steady, and what makes its width depend on the box? The campaign's runs cut
into time windows of one length, each analysed twice: with the report's profile half-width and
with one common to every box of a strength.

Usage, from the repository root (after the campaign, studies/shock/campaign.py run):
    .venv/bin/python studies/shock/steadiness.py [--runs runs/shock]

(the runs' folders are needed: they are not committed; --runs defaults to runs/shock).

Every finished run folder of studies/shock/points.csv is cut into consecutive windows of
WINDOW_TIME time units of its production (the last window may be shorter and is kept when it
holds more than half of that); each window is analysed on its own (lucy_kappa.shock.
analyse_in_windows: its own trajectory line, plateaus and jackknife over four parts) at two
half-widths of the shock-frame profiles: the report's (report.py: max(3 WINDOW_H, 5 expected
width)) and COMMON_HALF_WIDTH, the report's window for the shortest boxes, the same for every
box.  Each window's widths are given twice: between the plateaus next to the front (the
report's ShockWidths) and against the end states of the jump (shock.jump_widths: rho0 = 1,
rho1 from the mass balance with the whole run's U_s, a window's own being too noisy).  Seeds of one (T0, u_p, Lx, Ly) are
combined window by window (mean; error the seeds' standard error, or one seed's jackknife
error).

The criterion of steadiness: at the report's half-width, the 10-90 % widths (between the
plateaus and against the jump) of the later half of a box's windows (those whose middle lies
past half of its production) fitted as a line in time (weighted; the slope's error widened by
sqrt(chi2 / dof) where that exceeds 1; a single seed's jump widths, which carry no error,
unweighted, the error from their scatter).  A front is steady where the slope lies within
STEADY_SIGMA errors of zero, else widening or narrowing; the growth is the slope times the
span of those windows over their mean width.

Writes results/shock/steadiness.{json,md,png}.
"""

import json
import math
import sys
import warnings
from dataclasses import dataclass
from typing import Optional

import numpy as np

from lucy_kappa import records, shock
from lucy_kappa.campaign import finished_points
from lucy_kappa.stats import Estimate, seed_mean, weighted_line_fit
from lucy_kappa.study import Study, to_json

STUDY = Study.of(__file__)
OUT = STUDY.results
SCHEMA_VERSION = 1
WINDOW_TIME = 60.0        # time units of production a window holds
COMMON_HALF_WIDTH = 75.0  # the shock-frame profiles' half-width common to every box
WIDTHS = ("ten_ninety", "max_gradient", "tanh")
STEADY_SIGMA = 2.0        # a slope this many errors from zero is a drift


@dataclass(frozen=True, kw_only=True)
class WindowRow:
    """One time window of one run at one profile half-width (length): t_from, t_to (time after
    the stream started); U_s; plateaus: ShockWidths' three widths between the plateaus next
    to the front, with rho0, rho1 those plateaus' densities; jump: shock.JumpWidths; travel:
    the front's distance from the wall at the window's middle (the fitted line); error: why
    the window gave no shock (the other fields None)."""

    folder: str
    T0: float
    u_p: float
    Lx: int
    Ly: int
    seed: int
    half_width: float
    t_from: float
    t_to: float
    U_s: Optional[Estimate] = None
    plateaus: Optional[dict] = None
    rho0: Optional[float] = None
    rho1: Optional[float] = None
    jump: Optional[shock.JumpWidths] = None
    travel: Optional[float] = None
    error: Optional[str] = None


def window_edges(run):
    """Edges of the windows of WINDOW_TIME over a production of `run` time units."""
    edges = list(np.arange(0.0, run + 1e-9, WINDOW_TIME))
    if run - edges[-1] > 0.5 * WINDOW_TIME:
        edges.append(run)
    return np.array(edges)


def report_half_width(row):
    """The profile half-width report.py analyses a run with (its analyse_run)."""
    return max(shock.WINDOW_H * 3.0, 5.0 * float(row["expected_width"]))


def window_rows(folder, labels, row):
    """The WindowRows of one run folder at its two half-widths."""
    profiles, _, p, _ = shock.load_folder(folder)
    common = dict(folder=folder.name, T0=p.T0, u_p=p.u_p, Lx=p.Lx, Ly=p.Ly,
                  seed=int(labels["seed"]))
    U_s = shock.analyse(profiles, None, p, window=report_half_width(row)).U_s.value
    found = []
    for half_width in sorted({report_half_width(row), COMMON_HALF_WIDTH}):
        for w in shock.analyse_in_windows(profiles, p, window_edges(p.run), half_width):
            base = dict(common, half_width=half_width, t_from=w.t_from, t_to=w.t_to)
            if w.result is None:
                found.append(WindowRow(**base, error=w.error))
                continue
            r = w.result
            try:
                jump = shock.jump_widths(r, U_s)
            except ValueError as error:
                found.append(WindowRow(**base, error=f"jump widths: {error}"))
                continue
            t = np.array(r.trajectory["t"])
            x = np.array([np.nan if v is None else v for v in r.trajectory["x_front"]])
            usable = np.array(r.trajectory["usable"], dtype=bool) & np.isfinite(x)
            slope, intercept = np.polyfit(t[usable], x[usable], 1)
            found.append(WindowRow(
                **base, U_s=r.U_s, plateaus={k: getattr(r.widths, k) for k in WIDTHS},
                rho0=r.upstream.density.value, rho1=r.downstream.density.value, jump=jump,
                travel=float(intercept + slope * 0.5 * (w.t_from + w.t_to))))
    return found


def combine(values):
    """stats.seed_mean of the seeds' values, each an Estimate, a float or None."""
    return seed_mean([v.value if isinstance(v, Estimate) else v for v in values],
                     [v.error if isinstance(v, Estimate) else None for v in values])


@dataclass(frozen=True, kw_only=True)
class StrengthWindow:
    """The seeds of one (T0, u_p, Lx, Ly) in one window at one half-width: seeds (how many gave
    a shock there), t_from, t_to, U_s, travel, plateau widths and jump widths (name ->
    Estimate over seeds)."""

    T0: float
    u_p: float
    Lx: int
    Ly: int
    half_width: float
    t_from: float
    t_to: float
    seeds: int
    U_s: Estimate
    travel: float
    plateaus: dict
    jump: dict


def strength_windows(rows):
    """The StrengthWindows of the WindowRows (those that gave a shock)."""
    groups = {}
    for r in rows:
        if r.error is None:
            key = (r.T0, r.u_p, r.Lx, r.Ly, r.half_width, r.t_from, r.t_to)
            groups.setdefault(key, []).append(r)
    found = []
    for (T0, u_p, Lx, Ly, half_width, t_from, t_to), members in sorted(groups.items()):
        found.append(StrengthWindow(
            T0=T0, u_p=u_p, Lx=Lx, Ly=Ly, half_width=half_width, t_from=t_from, t_to=t_to,
            seeds=len(members), U_s=combine([m.U_s for m in members]),
            travel=float(np.mean([m.travel for m in members])),
            plateaus={k: combine([m.plateaus[k] for m in members]) for k in WIDTHS},
            jump={k: combine([getattr(m.jump, k) for m in members]) for k in WIDTHS}))
    return found


@dataclass(frozen=True, kw_only=True)
class Drift:
    """How one 10-90 % width (which: "plateaus" or "jump") of one (T0, u_p, Lx, Ly) moves
    over the later half of its windows at the report's half-width: windows (how many),
    t_from, t_to (the first and last window's middles), slope (length per time unit),
    mean width, growth (slope x (t_to - t_from) / mean width), verdict ("steady",
    "widening", "narrowing")."""

    T0: float
    u_p: float
    Lx: int
    Ly: int
    which: str
    windows: int
    t_from: float
    t_to: float
    slope: Estimate
    mean_width: float
    growth: float
    verdict: str


def drift(windows, which):
    """The Drift of one box's StrengthWindows (one half-width, in time order) for `which`
    width, None with fewer than three later windows of finite error."""
    end = max(w.t_to for w in windows)
    later = [(0.5 * (w.t_from + w.t_to), getattr(w, which)["ten_ninety"]) for w in windows
             if 0.5 * (w.t_from + w.t_to) > 0.5 * end]
    later = [(t, e) for t, e in later if e is not None and math.isfinite(e.value)]
    weighted = [(t, e) for t, e in later if math.isfinite(e.error) and e.error > 0]
    # one seed's jump widths carry no error: then an unweighted line, its error from the
    # scatter about it
    unweighted = len(weighted) < 3
    later = later if unweighted else weighted
    if len(later) < 3:
        return None
    t = np.array([t for t, _ in later])
    width = np.array([e.value for _, e in later])
    sigma = np.ones_like(width) if unweighted else np.array([e.error for _, e in later])
    params, cov, chi2 = weighted_line_fit(t, width, sigma)
    scale = chi2 / (len(t) - 2) if unweighted else max(1.0, chi2 / (len(t) - 2))
    slope = Estimate(float(params[1]), float(math.sqrt(cov[1, 1] * scale)))
    verdict = ("steady" if abs(slope.value) <= STEADY_SIGMA * slope.error
               else "widening" if slope.value > 0 else "narrowing")
    w = windows[0]
    return Drift(T0=w.T0, u_p=w.u_p, Lx=w.Lx, Ly=w.Ly, which=which, windows=len(t),
                 t_from=float(t[0]), t_to=float(t[-1]), slope=slope,
                 mean_width=float(width.mean()),
                 growth=float(slope.value * (t[-1] - t[0]) / width.mean()), verdict=verdict)


def drifts(strengths, half_width_of):
    """The Drifts of every box, plateau and jump widths, at the report's half-width
    (half_width_of: (T0, u_p, Lx, Ly) -> that half-width)."""
    found = []
    for key in sorted({(s.T0, s.u_p, s.Lx, s.Ly) for s in strengths}):
        mine = sorted((s for s in strengths if (s.T0, s.u_p, s.Lx, s.Ly) == key
                       and s.half_width == half_width_of[key]), key=lambda s: s.t_from)
        found += [d for which in ("plateaus", "jump") if mine
                  for d in [drift(mine, which)] if d is not None]
    return found


def _pm(e):
    if e is None:
        return "-"
    if not math.isfinite(e.error):
        return f"{e.value:.3g}"
    return f"{e}"


def markdown(strengths, drift_rows):
    lines = ["# Is the shock steady? Widths by time window and by the profiles' half-width", "",
             "Written by studies/shock/steadiness.py from the run folders of "
             "studies/shock/points.csv. Windows of "
             f"{WINDOW_TIME:g} time units of production; t after the stream started; travel: "
             "the front's distance from the wall at the window's middle. Widths between the "
             "plateaus next to the front (10-90, max gradient, tanh) and against the jump's end "
             "states (rho0 = 1, rho1 from the mass balance with the whole run's U_s: J 10-90, J max "
             "gradient, J tanh). "
             "Errors: the seeds' standard error (one seed: its jackknife error).", "",
             "| T0 | u_p | Lx | Ly | half-width | t | seeds | U_s | travel | 10-90 | "
             "max gradient | tanh | J 10-90 | J max gradient | J tanh |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for s in strengths:
        lines.append(
            f"| {s.T0:g} | {s.u_p:g} | {s.Lx} | {s.Ly} | {s.half_width:g} | "
            f"{s.t_from:g}-{s.t_to:g} | {s.seeds} | {_pm(s.U_s)} | {s.travel:.0f} | "
            + " | ".join(_pm(s.plateaus[k]) for k in WIDTHS) + " | "
            + " | ".join(_pm(s.jump[k]) for k in WIDTHS) + " |")
    lines += ["", "## Steady or not: the 10-90 % width over the later half of each box's windows",
              "", f"At the report's half-width; slope of a weighted line in time, steady within "
              f"{STEADY_SIGMA:g} errors of zero; growth = slope x the span of the windows / "
              "their mean width.", "",
              "| T0 | u_p | Lx | Ly | width | windows | t (middles) | slope | mean width | "
              "growth | verdict |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    lines += [f"| {d.T0:g} | {d.u_p:g} | {d.Lx} | {d.Ly} | {d.which} | {d.windows} | "
              f"{d.t_from:.0f}-{d.t_to:.0f} | {d.slope} | {d.mean_width:.3g} | "
              f"{d.growth:+.2f} | {d.verdict} |" for d in drift_rows]
    return "\n".join(lines) + "\n"


def figure(strengths, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    cases = sorted({(s.T0, s.u_p) for s in strengths})
    fig, axes = plt.subplots(len(cases), 2, figsize=(10, 2.6 * len(cases)), squeeze=False)
    for (T0, u_p), pair in zip(cases, axes):
        mine = [s for s in strengths if (s.T0, s.u_p) == (T0, u_p)]
        for ax, (name, label) in zip(pair, (("max_gradient", "max gradient"),
                                            ("ten_ninety", "10-90"))):
            for k, key in enumerate(sorted({(s.Lx, s.Ly, s.half_width) for s in mine})):
                line = [s for s in mine if (s.Lx, s.Ly, s.half_width) == key]
                t = [0.5 * (s.t_from + s.t_to) for s in line]
                for values, style, what in (([s.jump[name] for s in line], "-o", "jump"),
                                            ([s.plateaus[name] for s in line], ":s",
                                             "plateaus")):
                    kept = [(a, v) for a, v in zip(t, values) if v is not None]
                    if kept:
                        ax.errorbar([a for a, _ in kept], [v.value for _, v in kept],
                                    yerr=[v.error if math.isfinite(v.error) else 0
                                          for _, v in kept],
                                    fmt=style, color=f"C{k}", ms=3, lw=1,
                                    label=f"Lx {key[0]}, Ly {key[1]}, half-width {key[2]:g}: "
                                          f"{what}")
            ax.set_title(f"T0 = {T0:g}, u_p = {u_p:g}: {label} width", fontsize=9)
            ax.set_xlabel("t after the stream started")
            ax.legend(fontsize=5)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main(argv=None):
    args = STUDY.arguments(__doc__, argv)
    warnings.simplefilter("ignore")
    rows = []
    half_width_of = {}
    for point, row in finished_points(STUDY.points, "shock",
                                      (args.runs or STUDY.runs).resolve(), STUDY.repo):
        folder = STUDY.repo / point.variables["out"]
        half_width_of[tuple(float(row[k]) for k in ("T0", "u_p")) + tuple(
            int(row[k]) for k in ("Lx", "Ly"))] = report_half_width(row)
        try:
            found = window_rows(folder, point.labels, row)
        except (records.RecordError, ValueError) as error:
            print(f"{point.name}: not analysed: {error}")
            continue
        rows += found
        print(f"{point.name}: {sum(r.error is None for r in found)} of {len(found)} windows")
    strengths = strength_windows(rows)
    drift_rows = drifts(strengths, half_width_of)
    OUT.mkdir(parents=True, exist_ok=True)
    (OUT / "steadiness.json").write_text(json.dumps(
        {"schema_version": SCHEMA_VERSION, "window_time": WINDOW_TIME,
         "common_half_width": COMMON_HALF_WIDTH, "windows": to_json(rows),
         "strengths": to_json(strengths), "drifts": to_json(drift_rows)}, indent=1) + "\n")
    (OUT / "steadiness.md").write_text(markdown(strengths, drift_rows))
    figure(strengths, OUT / "steadiness.png")
    print((OUT / "steadiness.md").read_text())
    return 0


if __name__ == "__main__":
    sys.exit(main())
