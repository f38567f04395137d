#!/usr/bin/env python3
"""The stability cases of docs/stability.md, one after another, into results/stability/.

  .venv/bin/python studies/stability/run.py

Timestep scan, hot cases, Nose-Hoover tau scan, small and degenerate geometries with 1, 2
and 4 ranks, SIGKILL and resume, and the long runs at both mean temperatures; each script
writes its results/stability/<name>.json (and .csv) itself, their run folders go to
runs/stability/ (common.py: LUCY_PLUGIN, LUCY_RUNS, LUCY_REUSE).  Then: report.py.
"""

from lucy_kappa.study import Study, run_commands

STUDY = Study.of(__file__)
CASES = ("dt_scan", "hot_cases", "tau_scan", "geometry_cases", "kill_resume")


def arguments(argv=None):
    args = STUDY.run_arguments(__doc__, argv)
    if args.extra:
        raise SystemExit(f"unknown arguments: {' '.join(args.extra)}")
    return args


def commands(args):
    here = STUDY.relative(STUDY.folder)
    return ([["python", str(here / f"{case}.py")] for case in CASES]
            + [["python", str(here / "long_run.py"), "--T", T] for T in ("0.07", "0.54")])


if __name__ == "__main__":
    run_commands(commands(arguments()))
