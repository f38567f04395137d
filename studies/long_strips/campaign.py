#!/usr/bin/env python3
"""Long Gaussian strips, run across working sessions: run, save, restore, ledger.

Usage, from the repository root:
    .venv/bin/python studies/long_strips/campaign.py run [--jobs 2] [--only T0.54_N288]
    .venv/bin/python studies/long_strips/campaign.py save
    .venv/bin/python studies/long_strips/campaign.py status

Every row of studies/long_strips/points.csv is one inputs/kappa.in run folder in
runs/long_strips/ (named as lucy-kappa sweep names them), run to its run_length, planned to
an error of TARGET; lucy_kappa.campaign saves, restores and keeps the ledger.  The saved
state of a folder (results/long_strips/state/<folder>/) is about 0.4 MB for 4(288x9)
plus about 8 kB per block of 1000 time units: blocks and 1-spacing bins keep it that small.
"""

import csv
import sys
from pathlib import Path

from lucy_kappa.campaign import Campaign, Point, main
from lucy_kappa.runner import point_folder

REPO = Path(__file__).resolve().parents[2]
POINTS = Path(__file__).with_name("points.csv")
RUNS = REPO / "runs" / "long_strips"
RESULTS = REPO / "results" / "long_strips"
TARGET = 0.10  # relative error each point is run to
# deck variables a row may set; the others keep inputs/kappa.in's defaults
ROW_VARIABLES = ("N", "M", "T", "thermostat", "dt", "equil", "block", "restart_every",
                 "binwidth", "seed")


def read_points(path=POINTS):
    """The campaign's Points, one per row of the points file ('#' lines are comments)."""
    with open(path) as handle:
        rows = list(csv.DictReader(line for line in handle if not line.startswith("#")))
    points = []
    for row in rows:
        variables = {name: row[name] for name in ROW_VARIABLES if row.get(name)}
        variables["run"] = row["run_length"]
        variables["out"] = str(point_folder(RUNS, variables).relative_to(REPO))
        points.append(Point(f"T{row['T']}_N{row['N']}", variables,
                            {name: row[name] for name in ("N", "M", "T")}))
    return tuple(points)


CAMPAIGN = Campaign(read_points(), RESULTS, kind="kappa", target=TARGET)

if __name__ == "__main__":
    sys.exit(main(CAMPAIGN, description=__doc__.splitlines()[0]))
