#!/usr/bin/env python3
"""Does the alignment of the blocks on one straight line widen the averaged front, and what
does the maximum-gradient width measure?

Usage, from the repository root (the run folders are needed; they are not committed):
    .venv/bin/python studies/shock/registration.py [--runs runs/shock]

lucy_kappa.shock.analyse shifts every block by the front's fitted straight line before it
averages them; the front wanders about that line.  For each run of RUNS (seed 2024 of the
strong shocks at T0 = 0.07, their longest boxes, at the report's profile half-width) the
usable blocks are aligned instead on a local line through the fronts of the blocks within
+/- K blocks (K = 0: each block on its own front, which aligns the noise too), and the widths
of the average against the jump's end states (shock.jump_widths' rho0 = 1, rho1 by the mass
balance with the run's U_s) are set beside those of the one line (K = inf).  Then the
whole-run profile's maximum-gradient width after a running mean over k bins (k = 1, 3, 5, 9,
15): a width that changes with k measures the profile's steepest few bins, not the front.

Writes results/shock/registration.{json,md}.
"""

import json
import sys
import warnings
from dataclasses import asdict, dataclass

import numpy as np
from scipy.ndimage import uniform_filter1d

from lucy_kappa import shock
from lucy_kappa.campaign import kind_points
from lucy_kappa.study import Study, read_rows

STUDY = Study.of(__file__)
OUT = STUDY.results
RUNS = ("T0.07_up0.75_Lx1080_seed2024", "T0.07_up1.0_Lx1560_seed2024",
        "T0.07_up1.5_Lx2610_seed2024")
NEIGHBOURS = (0, 2, 5, 10, 20, 40, 80, None)  # K; None: the one fitted line
SMOOTHING = (1, 3, 5, 9, 15)                   # bins of the running mean


@dataclass(frozen=True)
class Alignment:
    """The widths (length) of the average of a run's usable blocks aligned on local lines of
    +/- K blocks (None: the one line); rms_from_line: the aligned positions' rms distance from
    the one line; max_gradient_halves: the maximum-gradient width of the even and the odd
    blocks' averages."""

    K: object
    rms_from_line: float
    max_gradient: float
    max_gradient_halves: tuple
    ten_ninety: float
    tanh: float


def alignments(folder, half_width):
    """(U_s, rho1, [Alignment]) of one run folder."""
    profiles, _, p, _ = shock.load_folder(folder)
    r = shock.analyse(profiles, None, p, window=half_width)
    d = p.derived
    production = profiles.steps > d.equilsteps
    fields = shock.local_fields({k: np.asarray(v)[production]
                                 for k, v in profiles.moments.items()},
                                bin_area=p.Ly * p.binwidth)
    t = np.array(r.trajectory["t"])
    fronts = np.array([np.nan if v is None else v for v in r.trajectory["x_front"]])
    usable = np.flatnonzero(np.array(r.trajectory["usable"], dtype=bool) & np.isfinite(fronts))
    heads = np.array([np.inf if v is None else v for v in r.trajectory["head"]])
    heads = np.fmin(p.Lx - (p.u_p + d.c0) * (t + 0.5 * p.block), heads)
    x = profiles.x
    valid = ((x[None, :] >= shock.MIN_WALL_H * p.h) & (x[None, :] <= heads[:, None])
             & (fields["density"] > 0))
    grid = np.arange(-round(half_width / p.binwidth),
                     round(half_width / p.binwidth) + 1) * p.binwidth
    slope, intercept = np.polyfit(t[usable], fronts[usable], 1)
    line = intercept + slope * t
    U_s = r.U_s.value
    rho1 = shock.RHO0 * U_s / (U_s - p.u_p)
    found = []
    for K in NEIGHBOURS:
        shifts = line.copy()
        if K is not None:
            for b in usable:
                near = usable[np.abs(usable - b) <= K]
                if K == 0 or near.size < 3:
                    shifts[b] = fronts[b]
                else:
                    local = np.polyfit(t[near], fronts[near], 1)
                    shifts[b] = local[1] + local[0] * t[b]
        shifted = shock.shock_frame(x, fields, shifts, valid, grid)

        def widths(blocks):
            density = shock.average_blocks(shifted, blocks)[0]["density"]
            return (shock.width_max_gradient(grid, density, shock.RHO0, rho1, r.upstream.range[0]),
                    density)
        max_gradient, density = widths(usable)
        halves = tuple(round(widths(usable[k::2])[0], 3) for k in (0, 1))
        found.append(Alignment(
            K="inf" if K is None else K,
            rms_from_line=float(np.sqrt(np.mean((shifts[usable] - line[usable]) ** 2))),
            max_gradient=float(max_gradient), max_gradient_halves=halves,
            ten_ninety=float(shock.width_10_90(grid, density, shock.RHO0, rho1)),
            tanh=float(shock.tanh_fit(grid, density, shock.RHO0, rho1, 20.0,
                                      fixed_ends=True)[0])))
    return U_s, rho1, found, r


def smoothed_max_gradients(result, rho1):
    """The whole-run profile's maximum-gradient width after a running mean of k bins, for each
    k of SMOOTHING."""
    grid = np.array(result.profiles["xi"], dtype=float)
    density = np.array([np.nan if v is None else v for v in result.profiles["density"]])
    return {k: float(shock.width_max_gradient(
        grid, density if k == 1 else uniform_filter1d(np.nan_to_num(density), k,
                                                      mode="nearest"),
        shock.RHO0, rho1, result.upstream.range[0])) for k in SMOOTHING}


def main(argv=None):
    args = STUDY.arguments(__doc__, argv)
    warnings.simplefilter("ignore")
    points = {p.name: p for p in kind_points(STUDY.points, "shock",
                                             (args.runs or STUDY.runs).resolve(), STUDY.repo)}
    rows = {row_name: row for row_name, row in zip(points, read_rows(STUDY.points))}
    table = {}
    lines = ["# Aligning the blocks, and what the maximum-gradient width measures", "",
             "Written by studies/shock/registration.py from the run folders (the report's "
             "profile half-width). Widths against the jump's end states. K: the blocks "
             "aligned on a local line through the fronts within +/- K blocks (0: each on its "
             "own front; inf: the one fitted line, the analysis's); rms: the aligned "
             "positions' distance from the one line.", ""]
    for name in RUNS:
        point = points[name]
        half_width = max(shock.WINDOW_H * 3.0, 5.0 * float(rows[name]["expected_width"]))
        U_s, rho1, found, r = alignments(STUDY.repo / point.variables["out"], half_width)
        smooth = smoothed_max_gradients(r, rho1)
        table[name] = {"half_width": half_width, "U_s": U_s, "rho1": rho1,
                       "alignments": [asdict(a) for a in found], "smoothed": smooth}
        lines += [f"## {name} (half-width {half_width:g}, U_s {U_s:.4g}, rho1 {rho1:.4g})", "",
                  "| K | rms | max gradient | (even, odd blocks) | 10-90 | tanh |",
                  "|---|---|---|---|---|---|"]
        lines += [f"| {a.K} | {a.rms_from_line:.2f} | {a.max_gradient:.3g} | "
                  f"{a.max_gradient_halves[0]:.3g}, {a.max_gradient_halves[1]:.3g} | "
                  f"{a.ten_ninety:.3g} | {a.tanh:.3g} |" for a in found]
        lines += ["", "Maximum-gradient width of the whole run's profile after a running mean "
                  "of k bins: " + ", ".join(f"k = {k}: {v:.3g}" for k, v in smooth.items()), ""]
        print(f"{name}: done")
    OUT.mkdir(parents=True, exist_ok=True)
    (OUT / "registration.json").write_text(json.dumps({"schema_version": 1, "runs": table},
                                                      indent=1) + "\n")
    (OUT / "registration.md").write_text("\n".join(lines))
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
