#!/bin/sh
# Strips longer than the paper's 36 (reproduce/long_strips_T007.csv, long_strips_T054.csv), two
# single-rank runs at a time, at the recommended dt (0.02 at T = 0.07, 0.01 at T = 0.54);
# writes results/long_strips_T0xx.csv.  Usage: reproduce/long_strips.sh [T007|T054] [sweep options]
# A finished point whose run_length was raised in the CSV is extended from its last restart.
set -e
cd "$(dirname "$0")/.."
case "${1:-T007}" in
  T007) temperature=T007; dt=0.02 ;;
  T054) temperature=T054; dt=0.01 ;;
  *) echo "usage: $0 [T007|T054] [sweep options]" >&2; exit 2 ;;
esac
[ $# -gt 0 ] && shift
bin/lucy-kappa sweep "reproduce/long_strips_$temperature.csv" --root runs/long_strips \
  --table "results/long_strips_$temperature.csv" --jobs "${JOBS:-2}" --var dt=$dt \
  --var plugin="${PLUGIN:-$PWD/build/lucyplugin.lmp}" "$@"
