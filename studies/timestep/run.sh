#!/bin/sh
# Timestep study: kappa, its error and the drift of the conserved quantity at dt = 0.0025 ... 0.04
# for the same simulated time (bench/timestep_points.csv), then the summary
# results/performance/timestep.json and docs/figures/timestep.png (bench/timestep_report.py).
# Each dt is one sweep; folders are named by dt, so an interrupted study resumes.
set -e
cd "$(dirname "$0")/.."
for dt in ${DTS:-0.0025 0.005 0.01 0.02 0.04}; do
  bin/lucy-kappa sweep bench/timestep_points.csv --root runs/timestep \
    --table runs/timestep/table_dt$dt.csv --var dt=$dt --jobs "${JOBS:-1}" "$@"
done
.venv/bin/python bench/timestep_report.py runs/timestep
