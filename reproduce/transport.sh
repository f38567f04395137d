#!/bin/sh
# Shear viscosity and heat conductivity of the periodic Lucy fluid: every row of
# reproduce/transport_points.csv is one inputs/fluid.in run in runs/transport/, JOBS (default 2)
# single-rank runs at a time.  Rerunning resumes interrupted runs and skips finished ones
# (the deck does both).  Then: /usr/bin/python3 reproduce/transport_report.py
set -e
cd "$(dirname "$0")/.."
mkdir -p runs/transport
grep -v '^#' reproduce/transport_points.csv | tail -n +2 | tr ',' ' ' |
xargs -P "${JOBS:-2}" -L 1 sh -c '
  if [ "$2" = 0 ]; then name=T$0_L$1_rate0_dt$4; else name=T$0_L$1_rate$2_$5_dt$4; fi
  out=runs/transport/$name
  lmp -in inputs/fluid.in -var T $0 -var L $1 -var shear_rate $2 -var run $3 -var dt $4 \
    -var shear_dynamics $5 -var out $out -var plugin "${PLUGIN:-$PWD/build/lucyplugin.lmp}" \
    -log none > $out.screen 2>&1 \
    && grep -h "^eta\|^Green-Kubo" $out/log.lammps | tail -1 | sed "s|^|$out: |" \
    || echo "$out: FAILED (see $out.screen and $out/log.lammps)"'
