#!/bin/sh
# Table I of Hoover & Posch (1996): all 14 state points of studies/table1/points.csv at the
# paper's run lengths, dt = 0.01, one single-rank run at a time (the sweep skips finished points
# and resumes interrupted ones).  Run folders go to runs/table1/; the sweep's table goes to
# results/table1/table1.csv, which studies/table1/report.py --runs runs/table1 rewrites.
# PLUGIN=/path/lucyplugin.lmp uses a separate build, so rebuilding build/ cannot disturb the runs.
set -e
cd "$(dirname "$0")/../.."
bin/lucy-kappa sweep studies/table1/points.csv --root runs/table1 \
  --table results/table1/table1.csv --jobs "${JOBS:-1}" --np "${NP:-1}" --var dt=0.01 \
  --var plugin="${PLUGIN:-$PWD/build/lucyplugin.lmp}" "$@"
