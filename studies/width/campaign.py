#!/usr/bin/env python3
"""Strip width at fixed length, and wide strips of the paper's aspect: a campaign across
working sessions (run, save, restore, ledger).

Usage, from the repository root:
    .venv/bin/python studies/width/campaign.py run [--jobs 2] [--only T0.07_N108_M18]
    .venv/bin/python studies/width/campaign.py save
    .venv/bin/python studies/width/campaign.py status

Every row of studies/width/points.csv is one inputs/kappa.in run folder in runs/width/,
run to its run_length, planned to an error of TARGET; lucy_kappa.campaign saves, restores
and keeps the ledger (results/width/state/, results/width/ledger.csv).  Blocks shorter
for wider strips (block x M about 9000) keep the number of blocks, and so the block error,
the same at every width.
"""

import sys

from lucy_kappa.campaign import main, study_campaign
from lucy_kappa.study import Study

TARGET = 0.05  # relative error each point is run to
CAMPAIGN = study_campaign(Study.of(__file__).points, "kappa", TARGET)

if __name__ == "__main__":
    sys.exit(main(CAMPAIGN, description=__doc__.splitlines()[0]))
