#!/bin/sh
# Table I of Hoover & Posch (1996): all 14 state points at the paper's run lengths, dt = 0.01,
# one single-rank run at a time (the sweep skips finished points and resumes interrupted ones).
# Writes results/table1.csv and results/table1.png; run folders go to runs/table1/.
# PLUGIN=/path/lucyplugin.lmp uses a separate build, so rebuilding build/ cannot disturb the runs.
set -e
cd "$(dirname "$0")/.."
bin/lucy-kappa sweep reproduce/table1_rows.csv --root runs/table1 \
  --table results/table1.csv --jobs "${JOBS:-1}" --np "${NP:-1}" \
  --var plugin="${PLUGIN:-$PWD/build/lucyplugin.lmp}" "$@"
