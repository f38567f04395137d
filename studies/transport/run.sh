#!/bin/sh
# Shear viscosity and heat conductivity of the periodic Lucy fluid: every row of
# studies/transport/points.csv is one inputs/fluid.in run in runs/transport/, JOBS (default 2)
# single-rank runs at a time (lucy_kappa.runner.sweep_fluid).  Rerunning resumes interrupted
# runs and skips finished ones.  Then: studies/transport/report.py --runs runs/transport
set -e
cd "$(dirname "$0")/../.."
exec bin/lucy-kappa sweep-fluid studies/transport/points.csv --root runs/transport \
  --jobs "${JOBS:-2}" ${PLUGIN:+--var "plugin=$PLUGIN"}
