#!/usr/bin/env python3
"""Wall-free NEMD runs (inputs/nemd.in, fix ehex) by box length: run, save, restore, ledger.

Usage, from the repository root:
    .venv/bin/python studies/nemd/campaign.py run [--jobs 1] [--np 1] [--only T0.07_Lx72]
    .venv/bin/python studies/nemd/campaign.py save
    .venv/bin/python studies/nemd/campaign.py status

Every row of studies/nemd/points.csv is one run folder in runs/nemd/ (named by
lucy_kappa.nemd.nemd_point), run to its run length through the launcher of lucy-kappa run
and planned to an error of TARGET on kappa; lucy_kappa.campaign saves, restores and keeps
the ledger (results/nemd/state/, results/nemd/ledger.csv).  report.py tabulates and fits.
"""

import sys

from lucy_kappa.campaign import main, study_campaign
from lucy_kappa.study import Study

TARGET = 0.05  # relative error of kappa the points are planned to
CAMPAIGN = study_campaign(Study.of(__file__).folder / "points.csv", "nemd", TARGET)

if __name__ == "__main__":
    sys.exit(main(CAMPAIGN, description=__doc__.splitlines()[0]))
