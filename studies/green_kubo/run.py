#!/usr/bin/env python3
"""Green-Kubo runs by box side: the runs of points.csv, then the campaign of campaign.csv.

  .venv/bin/python studies/green_kubo/run.py [--jobs 2]

Runs (or resumes) every row of studies/green_kubo/points.csv into runs/green_kubo/ (lucy-kappa
sweep-fluid), then the campaign's runs longer than a session (campaign.py run), saves each
campaign folder's continuation and the ledger (campaign.py save), and measures the coverage of
STACIE's error bars on the measured shapes (coverage.py).  Then: report.py --runs
runs/green_kubo.
"""

from lucy_kappa.study import Study, run_commands

STUDY = Study.of(__file__)


def arguments(argv=None):
    return STUDY.campaign_arguments(__doc__, argv)


def commands(args):
    return ([["bin/lucy-kappa", "sweep-fluid", str(STUDY.relative(STUDY.points)),
              "--root", str(STUDY.relative(STUDY.runs)), "--jobs", args.jobs]]
            + STUDY.campaign_commands(args.jobs)
            + [["python", str(STUDY.relative(STUDY.folder / "coverage.py"))]])


if __name__ == "__main__":
    run_commands(commands(arguments()))
