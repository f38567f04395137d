#!/usr/bin/env python3
"""Table I of Hoover & Posch (1996): all 14 state points of studies/table1/points.csv.

  .venv/bin/python studies/table1/run.py [--jobs 1] [--np 1] [--plugin PATH] [SWEEP OPTIONS]

At the paper's run lengths, dt = 0.01, JOBS single-rank runs at a time (the sweep skips
finished points and resumes interrupted ones).  Run folders go to runs/table1/; the sweep's
table goes to results/table1/table1.csv, which studies/table1/report.py --runs runs/table1
rewrites.  --plugin /path/lucyplugin.lmp uses a separate build, so rebuilding build/ cannot
disturb the runs.  JOBS, NP and PLUGIN in the environment set the defaults of --jobs, --np and
--plugin; options this script does not know go to lucy-kappa sweep.
"""

from lucy_kappa.study import REPO, Study, environ_default, run_commands

STUDY = Study.of(__file__)


def arguments(argv=None):
    def options(parser):
        parser.add_argument("--jobs", default=environ_default("JOBS", "1"))
        parser.add_argument("--np", default=environ_default("NP", "1"))
        parser.add_argument("--plugin", default=environ_default(
            "PLUGIN", str(REPO / "build" / "lucyplugin.lmp")))
    return STUDY.run_arguments(__doc__, argv, options)


def commands(args):
    return [["bin/lucy-kappa", "sweep", str(STUDY.relative(STUDY.points)),
             "--root", str(STUDY.relative(STUDY.runs)),
             "--table", str(STUDY.relative(STUDY.results / "table1.csv")),
             "--jobs", args.jobs, "--np", args.np, "--var", "dt=0.01",
             "--var", f"plugin={args.plugin}", *args.extra]]


if __name__ == "__main__":
    run_commands(commands(arguments()))
