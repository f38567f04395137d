#!/usr/bin/env python3
"""Strips of other widths at fixed length, and wide strips of the paper's aspect: the campaign of points.csv.

  .venv/bin/python studies/width/run.py [--jobs 2]

Runs (or resumes) every point of studies/width/points.csv in runs/width/ (campaign.py run;
README.md), then saves each folder's continuation and the ledger in results/width/
(campaign.py save).  Then: report.py --runs runs/width.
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
