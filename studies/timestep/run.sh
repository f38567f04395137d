#!/bin/sh
# Timestep study: kappa, its error and the drift of the conserved quantity at dt = 0.0025 ... 0.04
# for the same simulated time (studies/timestep/points.csv), into runs/timestep/; then
# studies/timestep/report.py --runs runs/timestep sums them up in results/timestep/.
# Each dt is one sweep; folders are named by dt, so an interrupted study resumes.
set -e
cd "$(dirname "$0")/../.."
for dt in ${DTS:-0.0025 0.005 0.01 0.02 0.04}; do
  bin/lucy-kappa sweep studies/timestep/points.csv --root runs/timestep \
    --table runs/timestep/table_dt$dt.csv --var dt=$dt --jobs "${JOBS:-1}" "$@"
done
