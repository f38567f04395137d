#!/bin/sh
# The calibration run of Table I's 4(18x18) Gaussian point at T = 0.07, dt = 0.01, 16 000 time
# units of production, in runs/error_vs_length/calib_T0.07_G_N18_M18 (resumed if interrupted);
# then studies/error_vs_length/report.py --runs runs/error_vs_length analyses its prefixes.
# The committed results come from such a run, committed with a45c10c, with that deck's
# defaults (flux and profile sampled every 10 steps, neighbour skin 0.3); this deck's
# defaults sample once per time unit (docs/performance.md, section 5), so a rerun gives
# another trajectory, and errors that agree within their own uncertainty.
set -e
cd "$(dirname "$0")/../.."
exec bin/lucy-kappa run out=runs/error_vs_length/calib_T0.07_G_N18_M18 T=0.07 N=18 M=18 \
  thermostat=G dt=0.01 run=16000 ${PLUGIN:+plugin=$PLUGIN} "$@"
