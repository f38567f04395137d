#!/bin/sh
# Strips longer than the paper's 36 at T = 0.07 (reproduce/long_strips_T007.csv), two single-rank
# runs at a time at the recommended dt = 0.02; writes results/long_strips_T007.{csv,png}.
set -e
cd "$(dirname "$0")/.."
bin/lucy-kappa sweep reproduce/long_strips_T007.csv --root runs/long_strips \
  --table results/long_strips_T007.csv --jobs "${JOBS:-2}" --var dt=0.02 \
  --var plugin="${PLUGIN:-$PWD/build/lucyplugin.lmp}" "$@"
