#!/usr/bin/env python3
"""Green-Kubo runs longer than a working session: run, save, restore, ledger.

Usage, from the repository root:
    .venv/bin/python studies/green_kubo/campaign.py run [--jobs 2] [--np 1] [--only T0.54_L72]
    .venv/bin/python studies/green_kubo/campaign.py save
    .venv/bin/python studies/green_kubo/campaign.py status

Every row of studies/green_kubo/campaign.csv is one inputs/fluid.in run folder in
runs/green_kubo/ (named as lucy-kappa sweep-fluid names them), run to its run length and
planned to an error of TARGET on kappa; lucy_kappa.campaign saves, restores and keeps the
ledger (results/green_kubo/state/, results/green_kubo/ledger.csv).  report.py --runs
runs/green_kubo analyses these folders with the others.
"""

import sys

from lucy_kappa.campaign import main, study_campaign
from lucy_kappa.study import Study

TARGET = 0.05  # relative error of kappa the points are planned to
CAMPAIGN = study_campaign(Study.of(__file__).folder / "campaign.csv", "fluid", TARGET)

if __name__ == "__main__":
    sys.exit(main(CAMPAIGN, description=__doc__.splitlines()[0]))
