#!/usr/bin/env python3
"""Long Gaussian strips 4(N x 9) at both mean temperatures: the campaign of points.csv.

  .venv/bin/python studies/long_strips/run.py [--jobs 2]

Runs (or resumes) every point of studies/long_strips/points.csv in runs/long_strips/ (campaign.py run;
README.md), then saves each folder's continuation and the ledger in results/long_strips/
(campaign.py save).  Then: report.py --runs runs/long_strips.
"""

from lucy_kappa.study import Study, run_commands

STUDY = Study.of(__file__)


def arguments(argv=None):
    return STUDY.run_arguments(__doc__, argv, lambda parser: parser.add_argument(
        "--jobs", default="2", help="runs at a time (default 2)"))


def commands(args):
    campaign = str(STUDY.relative(STUDY.folder / "campaign.py"))
    return [["python", campaign, "run", "--jobs", args.jobs], ["python", campaign, "save"]]


if __name__ == "__main__":
    run_commands(commands(arguments()))
