#!/usr/bin/env python3
"""Write studies/shock/points.csv: the shock campaign's boxes, sized from the demonstration run.

Usage, from the repository root:  .venv/bin/python studies/shock/plan.py

Each box's Lx is the shortest multiple of 30 in which the shock, at the mean-field kinematics
the deck refuses by (shock_params: front at (U_s - u_p) t, the rarefaction's head from xhi at
-(u_p + c0)), travels TRAVEL_WIDTHS of its expected 10-90 % width beyond the first usable
block (front MIN_FRONT_H h from the wall) before the head comes within MARGIN_H h; the run is
the usable time, whole time units.

The expected widths, in two rounds.  Round 1 (the first 15 rows and Ly = 120): at T0 = 0.07 the
demonstration's 10-90 % width, 21.0 at u_p = 0.5 (results/shock/demo_T0.07_up0.5_Lx600.json),
scaled as 1 / u_p (weak shocks are wide, Taylor), at least 4 h.  That was wrong: the seed-2024
pilots of round 1 gave 3.58 at u_p = 0.25, 20.8 at 0.5, 35.1 at 0.75 (Lx = 450) and 34.9 at
1.0 (Lx = 420, too short to reach a plateau ahead: a lower bound); the width grows with the
strength (results/shock/runs/).  Round 2 (PILOT_WIDTHS): the measured width where a pilot
reached ten widths of travel, else 50 at u_p = 1 and 80 at 1.5, extrapolated from the growth
between 0.5 and 0.75; the round-1 rows of 0.75, 1.0 and 1.5 stay in the file as the pilots
they became (their folders and core-hours are in the ledger).  At T0 = 0.54 no shock has been
run, and the width is taken as 1.1 times the Taylor width 4 delta_a / (beta u_p) (a tanh's
10-90 % width is 1.1 times its maximum-gradient width) with the Green-Kubo eta and kappa of the
hot fluid (report.py's taylor_width; beta = 3/2, zeta = 0).  The cost: 10.3 us of CPU per atom
and time unit, measured in the demonstration (results/shock/demo_T0.07_up0.5_Lx600_extra.json;
the denser shocked fluid costs more: an estimate from below).  The seed-2024 runs at Ly = 30
dump the atoms near the front every 100 steps (the precursor's f(v_x)).

Round 3 (the strengths whose round-2 box gave fewer than ten widths of travel): the 10-90 %
width measured in the longest box of round 2 (results/shock/shock.json, between the plateaus),
times GROWTH where the steadiness study saw the tails still widen when the box ended (u_p = 1.5
at T0 = 0.07 and both strengths at T0 = 0.54: results/shock/steadiness.md, tanh width 149 to
187 over t = 240-660 at u_p = 1.5).  No dumps: the precursor's f(v_x) comes from round 2.

The rows come in the order they are to run (campaign.py run --only takes them in this order).
"""

import csv
import json
import math
from pathlib import Path

from report import taylor_inputs, taylor_width  # studies/shock/report.py, beside this script

from lucy_kappa.shock import MIN_FRONT_H
from lucy_kappa.shock_params import MARGIN_H, ShockParams

HERE = Path(__file__).parent
REPO = HERE.parent.parent
TRAVEL_WIDTHS = 10.0
DEMO_WIDTH, DEMO_UP = 21.0, 0.5
SEEDS = (2024, 2025, 2026)
CPU_PER_ATOM_TIME = 10.3e-6
EQUIL = 50
H = 3.0


# round 2 at T0 = 0.07: measured (u_p = 0.5: 20.8 over 10.3 widths of travel) or extrapolated
PILOT_WIDTHS = {0.5: 21.0, 0.75: 36.0, 1.0: 50.0, 1.5: 80.0}
SHOCK_TABLE = REPO / "results" / "shock" / "shock.json"
ROUND3 = ((0.07, 0.75), (0.07, 1.0), (0.54, 2.0), (0.54, 1.0), (0.07, 1.5))  # cheapest first
STILL_GROWING = {(0.07, 1.5), (0.54, 1.0), (0.54, 2.0)}
GROWTH = 1.25


def round2_width(T0, u_p):
    """The 10-90 % width shock.json gives for the round-2 box (Ly = 30) of (T0, u_p): that
    box alone, so that the round-3 boxes stay as they were planned when longer boxes join
    shock.json."""
    _, Lx, _ = box(T0, u_p, 30, 2)
    for s in json.loads(SHOCK_TABLE.read_text())["strengths"]:
        if (s["T0"], s["u_p"], s["Ly"], s["Lx"]) == (T0, u_p, 30, Lx):
            return s["widths"]["ten_ninety"]["value"]
    raise KeyError(f"no round-2 box T0 {T0}, u_p {u_p}, Lx {Lx} in {SHOCK_TABLE}")


def expected_width(T0, u_p, round_=2):
    if round_ == 3:
        width = round2_width(T0, u_p)
        return width * GROWTH if (T0, u_p) in STILL_GROWING else width
    if T0 < 0.1:
        if round_ == 2 and u_p in PILOT_WIDTHS:
            return PILOT_WIDTHS[u_p]
        return max(DEMO_WIDTH * DEMO_UP / u_p, 4 * H)
    return 1.1 * taylor_width(taylor_inputs(T0), u_p, zeta=0.0)


def box(T0, u_p, Ly, round_=2):
    width = expected_width(T0, u_p, round_)
    travel = TRAVEL_WIDTHS * width + MIN_FRONT_H * H
    probe = ShockParams(out="x", T0=T0, u_p=u_p, Lx=600, Ly=Ly, run=1, equil=EQUIL)
    hug = probe.hugoniot()
    Lx = travel * (hug.U_s + hug.c0) / (hug.U_s - u_p) + MARGIN_H * H
    Lx = int(math.ceil(Lx / 30.0) * 30)
    p = ShockParams(out="x", T0=T0, u_p=u_p, Lx=Lx, Ly=Ly, run=1, equil=EQUIL)
    run = int(math.floor(p.usable_time()))
    return width, Lx, run


def main():
    rows = []
    # (T0, u_p, Ly, seed, round): round 1 as it ran (seed 2024), then round 2 by priority
    plan = [(0.07, u_p, 30, SEEDS[0], 1) for u_p in (0.25, 0.5, 0.75, 1.0, 1.5)]
    plan += [(0.07, u_p, 30, SEEDS[0], 2) for u_p in (0.75, 1.0)]
    plan += [(0.07, u_p, 30, seed, 2) for seed in SEEDS[1:] for u_p in (0.25, 0.5)]
    plan += [(0.07, 0.5, 120, SEEDS[0], 2)]
    plan += [(0.54, u_p, 30, SEEDS[0], 2) for u_p in (2.0, 1.0)]
    plan += [(0.07, 1.5, 30, SEEDS[0], 2)]
    plan += [(0.07, u_p, 30, seed, 2) for seed in SEEDS[1:] for u_p in (0.75, 1.0, 1.5)]
    plan += [(0.54, u_p, 30, seed, 2) for seed in SEEDS[1:] for u_p in (1.0, 2.0)]
    plan += [(T0, u_p, 30, seed, 3) for seed in SEEDS for T0, u_p in ROUND3]
    total = 0.0
    for T0, u_p, Ly, seed, round_ in plan:
        width, Lx, run = box(T0, u_p, Ly, round_)
        cpu = CPU_PER_ATOM_TIME * Lx * Ly * (EQUIL + run)
        total += cpu
        dump = 100 if (seed == SEEDS[0] and Ly == 30 and round_ < 3) else ""
        rows.append({"T0": T0, "u_p": u_p, "Lx": Lx, "Ly": Ly, "run": run, "seed": seed,
                     "equil": EQUIL, "dump_every": dump, "round": round_,
                     "expected_width": f"{width:.3g}", "cpu_seconds_estimate": f"{cpu:.0f}"})
        print(f"round {round_}: T0 {T0} u_p {u_p} Ly {Ly} seed {seed}: width ~{width:.3g}, Lx {Lx}, run {run}, "
              f"~{cpu:.0f} CPU s (total {total:.0f})")
    with open(HERE / "points.csv", "w", newline="") as handle:
        handle.write("# The shock campaign (issue 35, item 4): written by studies/shock/plan.py, "
                     "which says how the boxes are sized;\n# expected_width and "
                     "cpu_seconds_estimate are the plan's, not deck variables.\n")
        writer = csv.DictWriter(handle, list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)


if __name__ == "__main__":
    main()
