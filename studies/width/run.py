#!/usr/bin/env python3
"""Strips of other widths at fixed length, and wide strips of the paper's aspect: the campaign of points.csv.

  .venv/bin/python studies/width/run.py [--jobs 2]

Runs (or resumes) every point of studies/width/points.csv in runs/width/ (campaign.py run;
README.md), then saves each folder's continuation and the ledger in results/width/
(campaign.py save).  Then: report.py --runs runs/width.
"""

from lucy_kappa.study import Study

if __name__ == "__main__":
    Study.of(__file__).run_campaign(__doc__)
