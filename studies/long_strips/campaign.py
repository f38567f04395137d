#!/usr/bin/env python3
"""Long Gaussian strips, run across working sessions: run, save, restore, ledger.

Usage, from the repository root:
    .venv/bin/python studies/long_strips/campaign.py run [--jobs 2] [--only T0.54_N288_M9]
    .venv/bin/python studies/long_strips/campaign.py save
    .venv/bin/python studies/long_strips/campaign.py status

Every row of studies/long_strips/points.csv is one inputs/kappa.in run folder in
runs/long_strips/ (named as lucy-kappa sweep names them), run to its run_length, planned to
an error of TARGET; lucy_kappa.campaign saves, restores and keeps the ledger.  The saved
state of a folder (results/long_strips/state/<folder>/) is about 0.4 MB for 4(288x9)
plus about 8 kB per block of 1000 time units: blocks and 1-spacing bins keep it that small.
"""

import sys

from lucy_kappa.campaign import main, study_campaign
from lucy_kappa.study import Study

TARGET = 0.10  # relative error each point is run to
CAMPAIGN = study_campaign(Study.of(__file__).points, "kappa", TARGET)

if __name__ == "__main__":
    sys.exit(main(CAMPAIGN, description=__doc__.splitlines()[0]))
