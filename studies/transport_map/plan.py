#!/usr/bin/env python3
"""The transport map's 2d grid, planned from the pilot: which rows points.csv gets and what
they cost.

Usage, from the repository root:
    .venv/bin/python studies/transport_map/plan.py            # the plan, printed
    .venv/bin/python studies/transport_map/plan.py --write    # and its new rows appended

The grid (issue 38, item 3), at density n = 1 (so the noise T / (s n) is T): the pilot's kernel
ranges h = 1.75, 2.4, 3, 4 and h = 2.05 between the first two (neighbours pi h^2 = 9.62, 13.2,
18.1, 28.3, 50.3) by six noises NOISES (half-decades from 0.003, and 0.5 near the project's hot
state), each at the box sides BOXES.  dt: the pilot's rule, 0.02 h / 3 taken to the
nearest 0.4 / k of a short decimal (a block of 10 time units is then whole records of 25
steps), halved at noise 0.5, where the particles are twice as fast as at 0.1.  The run: RUN time units, which
the pilot projects to reach 5 % on kappa for most of its states at L = 24 (its
results/transport_map/pilot.md: 2.3e4-1.3e5); the campaign's ledger projects each point's
further time from its own error.  The pilot's rows (20 000 time units) are kept as they are;
a state already in points.csv at the same box is not added again.

The cost: the pilot's core time per atom-step at the nearest kernel range (pilot.md) times
the atoms and steps, so an estimate for the planning, not a measurement.
"""

import argparse
import csv
import math
import sys

from lucy_kappa.study import Study, read_rows

STUDY = Study.of(__file__)
RANGES = (1.75, 2.05, 2.4, 3.0, 4.0)
NOISES = (0.003, 0.01, 0.03, 0.1, 0.3, 0.5)
BOXES = (24, 48)
RUN = {24: 60000, 48: 40000}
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


def grid_rows():
    rows = []
    for L in BOXES:
        for h in RANGES:
            for noise in NOISES:
                dt = timestep(h, noise)
                rows.append({"T": f"{noise:g}", "dimension": "2", "n": "1", "h": f"{h:g}",
                             "L": str(L), "shear_rate": "0", "run": str(RUN[L]),
                             "dt": f"{dt:.6g}", "shear_dynamics": "newton", "equil": "200",
                             "sample": "5", "average": "5", "block": "10"})
    return rows


def key(row):
    return (int(row["dimension"]), float(row["n"]), float(row["h"]), int(row["L"]),
            float(row["T"]))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true", help="append the new rows")
    args = parser.parse_args(argv)
    present = {key(row) for row in read_rows(STUDY.points)}
    new = [row for row in grid_rows() if key(row) not in present]
    total = 0.0
    for row in new:
        hours = cost_hours(float(row["h"]), int(row["L"]), float(row["run"]), float(row["dt"]))
        total += hours
        print(f"h {row['h']:>4} noise {row['T']:>5} L {row['L']} run {row['run']} "
              f"dt {row['dt']}: {hours:.2f} core-hours")
    print(f"{len(new)} new rows, {total:.1f} core-hours estimated")
    if args.write and new:
        with open(STUDY.points, "a", newline="") as handle:
            handle.write("# The 2d grid (issue 38, item 3), written by studies/transport_map/"
                         "plan.py --write: h x noise x L, see its docstring.\n")
            csv.DictWriter(handle, COLUMNS).writerows(new)
    return 0


if __name__ == "__main__":
    sys.exit(main())
