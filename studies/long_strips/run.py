#!/usr/bin/env python3
"""Long Gaussian strips 4(N x 9) at both mean temperatures: the campaign of points.csv.

  .venv/bin/python studies/long_strips/run.py [--jobs 2]

Runs (or resumes) every point of studies/long_strips/points.csv in runs/long_strips/ (campaign.py run;
README.md), then saves each folder's continuation and the ledger in results/long_strips/
(campaign.py save).  Then: report.py --runs runs/long_strips.
"""

from lucy_kappa.study import Study

if __name__ == "__main__":
    Study.of(__file__).run_campaign(__doc__)
