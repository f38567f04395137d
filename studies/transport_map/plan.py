#!/usr/bin/env python3
"""The transport map's 2d grid, planned from the pilot: which rows points.csv gets and what
they cost.

Usage, from the repository root:
    .venv/bin/python studies/transport_map/plan.py            # the plan, printed
    .venv/bin/python studies/transport_map/plan.py --write    # into points.csv and results/transport_map/plan.md

The grid (issue 38, item 3), at density n = 1 (so the noise T / (s n) is T): the pilot's kernel
ranges h = 1.75, 2.4, 3, 4 and h = 2.05 between the first two (neighbours pi h^2 = 9.62, 13.2,
18.1, 28.3, 50.3) by six noises NOISES (half-decades from 0.003, and 0.5 near the project's hot
state), each at the box sides BOXES.  dt: the pilot's rule, 0.02 h / 3 taken to the
nearest 0.4 / k of a short decimal (a block of 10 time units is then whole records of 25
steps), halved at noise 0.5, where the particles are twice as fast as at 0.1.  The run: long enough for the
Green-Kubo model rule to admit kappa's fit (fluid.SoundRule: the fit's window inside the
slowest sound mode's half-width f_s, which falls as 1 / L^2), taken from the pilot state
nearest in (ln neighbours, ln noise): SAFETY times its production_to_admit, times (L / 24)^2
for the box, and at least MIN_RUN[L] (the pilot's projection of 5 % on kappa: 2.3e4-1.3e5 at
L = 24); a state whose run would exceed MAX_RUN[L] is left out and listed (out of reach).
The pilot's rows (20 000 time units) are kept as they are; --write replaces the rows below
MARKER (this script's earlier plan) with the plan's, except the earlier rows that have run
(a result in pilot.json or a folder in runs/transport_map/): those stay as they ran, so that
a new plan neither drops them from the report nor renames their folders.

The cost: the pilot's core time per atom-step at the nearest kernel range (pilot.md) times
the atoms and steps, so an estimate for the planning, not a measurement.
"""

import argparse
import csv
import math
import sys

from lucy_kappa.fluid import sound_rule
from lucy_kappa.kinds import deck_kind
from lucy_kappa.results import TransportResult
from lucy_kappa.study import Study, read_result_table

STUDY = Study.of(__file__)
RANGES = (1.75, 2.05, 2.4, 3.0, 4.0)
NOISES = (0.003, 0.01, 0.03, 0.1, 0.3, 0.5)
BOXES = (24, 48)
MIN_RUN = {24: 60000, 48: 40000}
MAX_RUN = {24: 800000, 48: 400000}
SAFETY = 1.2
PILOT_BOX = 24
MARKER = "# The 2d grid (issue 38, item 3), written by studies/transport_map/plan.py --write"
PILOT = STUDY.results / "pilot.json"
# microseconds per atom-step of the pilot at each h (results/transport_map/pilot.md, the
# mean over its noises at L = 24): the planning's cost model
PILOT_COST = {1.75: 0.096, 2.4: 0.111, 3.0: 0.134, 4.0: 0.194}
COLUMNS = ("T", "dimension", "n", "h", "L", "shear_rate", "run", "dt", "shear_dynamics",
           "equil", "sample", "average", "block")


# 0.4 / k with a short decimal (so that the deck's record and block lengths are exact)
TIMESTEPS = (0.04, 0.025, 0.02, 0.016, 0.0125, 0.01, 0.008, 0.00625, 0.005, 0.004)


def timestep(h, noise):
    """The one of TIMESTEPS nearest to 0.02 h / 3 in ratio (as the pilot's), halved at noise
    0.5."""
    dt = min(TIMESTEPS, key=lambda t: abs(math.log(t / (0.02 * h / 3.0))))
    return dt / 2 if noise >= 0.5 else dt


def cost_hours(h, L, run, dt):
    """Core-hours from the pilot's cost per atom-step at the nearest h."""
    nearest = min(PILOT_COST, key=lambda k: abs(k - h))
    return PILOT_COST[nearest] * 1e-6 * L * L * run / dt / 3600.0


def admission_times():
    """((ln neighbours, ln noise), production_to_admit) of the pilot's 2d runs at
    PILOT_BOX with a kappa fit."""
    found = []
    for r in read_result_table(PILOT, TransportResult, 1).values():
        rule = sound_rule(r)
        if r.dimension == 2 and r.L == PILOT_BOX and rule is not None:
            state = r.reduced().state
            found.append(((math.log(state.neighbours), math.log(state.noise)),
                          rule.production_to_admit))
    return found


def planned_run(h, noise, L, admissions):
    """The run (time units) of a grid state by the module docstring's rule."""
    here = (math.log(math.pi * h * h), math.log(noise))
    _, needed = min(admissions, key=lambda a: math.dist(a[0], here))
    run = max(MIN_RUN[L], SAFETY * needed * (L / PILOT_BOX) ** 2)
    return int(math.ceil(run / 10000.0) * 10000)


def grid_rows():
    """(rows within reach, (h, noise, L, run) out of reach)."""
    admissions = admission_times()
    rows, out_of_reach = [], []
    for L in BOXES:
        for h in RANGES:
            for noise in NOISES:
                dt, run = timestep(h, noise), planned_run(h, noise, L, admissions)
                if run > MAX_RUN[L]:
                    out_of_reach.append((h, noise, L, run))
                    continue
                rows.append({"T": f"{noise:g}", "dimension": "2", "n": "1", "h": f"{h:g}",
                             "L": str(L), "shear_rate": "0", "run": str(run),
                             "dt": f"{dt:.6g}", "shear_dynamics": "newton", "equil": "200",
                             "sample": "5", "average": "5", "block": "10"})
    return rows, out_of_reach


def has_run(row, analysed):
    """Whether a points row's folder has a result in pilot.json (analysed: its folder names)
    or a folder in runs/transport_map/."""
    folder = deck_kind("fluid").point(row).folder
    return folder in analysed or (STUDY.runs / folder).is_dir()


def key(row):
    return (int(row["dimension"]), float(row["n"]), float(row["h"]), int(row["L"]),
            float(row["T"]))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true", help="append the new rows")
    args = parser.parse_args(argv)
    text = STUDY.points.read_text()
    kept, _, earlier_plan = text.partition(MARKER)
    header = next(line for line in kept.splitlines() if line.strip() and not line.startswith("#"))
    present = {key(row) for row in csv.DictReader(
        line for line in kept.splitlines() if line.strip() and not line.startswith("#"))}
    analysed = set(read_result_table(PILOT, TransportResult, 1))
    ran = [row for row in csv.DictReader([header] + earlier_plan.splitlines()[1:])
           if has_run(row, analysed)]
    present |= {key(row) for row in ran}
    planned, out_of_reach = grid_rows()
    new = [row for row in planned if key(row) not in present]
    total = 0.0
    lines = ["# The transport map's 2d grid: the plan", "",
             "Written by studies/transport_map/plan.py --write (its docstring has the rule), "
             "from results/transport_map/pilot.json. Run lengths in time units; core-hours "
             "from the pilot's cost per atom-step.", "",
             "| h | neighbours | noise | L | run | dt | core-hours |", "|---|---|---|---|---|---|---|"]
    for row in new:
        hours = cost_hours(float(row["h"]), int(row["L"]), float(row["run"]), float(row["dt"]))
        total += hours
        lines.append(f"| {row['h']} | {math.pi * float(row['h']) ** 2:.3g} | {row['T']} | "
                     f"{row['L']} | {row['run']} | {row['dt']} | {hours:.2f} |")
    lines += ["", "Out of reach (the rule's run above MAX_RUN: "
              + ", ".join(f"{run:g} at L = {L}" for L, run in MAX_RUN.items()) + "):", "",
              "| h | noise | L | run the rule asks |", "|---|---|---|---|"]
    lines += [f"| {h:g} | {noise:g} | {L} | {run:.3g} |" for h, noise, L, run in out_of_reach]
    lines += ["", f"{len(new)} rows, {total:.1f} core-hours estimated; {len(out_of_reach)} "
              f"states out of reach; {len(ran)} rows of the earlier plan kept as they ran."]
    print("\n".join(lines))
    if args.write:
        (STUDY.results / "plan.md").write_text("\n".join(lines) + "\n")
        with open(STUDY.points, "w", newline="") as handle:
            handle.write(kept + MARKER + ": h x noise x L, see its docstring.\n")
            csv.DictWriter(handle, COLUMNS).writerows(
                [{k: row[k] for k in COLUMNS} for row in ran] + new)
    return 0


if __name__ == "__main__":
    sys.exit(main())
