#!/usr/bin/env python3
"""The calibration run of Table I's 4(18x18) Gaussian point at T = 0.07 for 16 000 time units.

  .venv/bin/python studies/error_vs_length/run.py [--plugin PATH] [RUN OPTIONS]

dt = 0.01, 16 000 time units of production, in runs/error_vs_length/calib_T0.07_G_N18_M18
(report.RUN; resumed if interrupted); then studies/error_vs_length/report.py --runs
runs/error_vs_length analyses its prefixes.  The committed results come from such a run made
with an earlier deck's defaults (flux and profile sampled every 10 steps, neighbour skin 0.3;
CHANGELOG.md); this deck's defaults sample once per time unit (docs/performance.md, section
5), so a rerun gives another trajectory, and errors that agree within their own uncertainty.
PLUGIN in the environment sets the default of --plugin (without one, the deck's own);
options this script does not know go to lucy-kappa run.
"""

from lucy_kappa.study import Study, environ_default, run_commands

STUDY = Study.of(__file__)
FOLDER = "calib_T0.07_G_N18_M18"   # report.RUN


def arguments(argv=None):
    def options(parser):
        parser.add_argument("--plugin", default=environ_default("PLUGIN", None))
    return STUDY.run_arguments(__doc__, argv, options)


def commands(args):
    plugin = [f"plugin={args.plugin}"] if args.plugin else []
    return [["bin/lucy-kappa", "run", f"out={STUDY.relative(STUDY.runs / FOLDER)}", "T=0.07",
             "N=18", "M=18", "thermostat=G", "dt=0.01", "run=16000", *plugin, *args.extra]]


if __name__ == "__main__":
    run_commands(commands(arguments()))
