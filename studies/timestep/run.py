#!/usr/bin/env python3
"""Timestep study: kappa, its error and the drift of the conserved quantity against dt.

  .venv/bin/python studies/timestep/run.py [--dt 0.0025 0.005 ...] [--jobs 1] [SWEEP OPTIONS]

At dt = 0.0025 ... 0.04, for the same simulated time (studies/timestep/points.csv), into
runs/timestep/; then studies/timestep/report.py --runs runs/timestep sums them up in
results/timestep/.  Each dt is one sweep; folders are named by dt, so an interrupted study
resumes.  DTS (words) and JOBS in the environment set the defaults of --dt and --jobs;
options this script does not know go to every lucy-kappa sweep.
"""

from lucy_kappa.study import Study, environ_default, run_commands

STUDY = Study.of(__file__)
DTS = "0.0025 0.005 0.01 0.02 0.04"


def arguments(argv=None):
    def options(parser):
        parser.add_argument("--dt", nargs="+", default=environ_default("DTS", DTS).split())
        parser.add_argument("--jobs", default=environ_default("JOBS", "1"))
    return STUDY.run_arguments(__doc__, argv, options)


def commands(args):
    runs = STUDY.relative(STUDY.runs)
    return [["bin/lucy-kappa", "sweep", str(STUDY.relative(STUDY.points)), "--root", str(runs),
             "--table", str(runs / f"table_dt{dt}.csv"), "--var", f"dt={dt}",
             "--jobs", args.jobs, *args.extra] for dt in args.dt]


if __name__ == "__main__":
    run_commands(commands(arguments()))
