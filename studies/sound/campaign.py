#!/usr/bin/env python3
"""Sound-mode runs of the periodic fluid by box side: run, save, restore, ledger.

Usage, from the repository root:
    .venv/bin/python studies/sound/campaign.py run [--jobs 1] [--only T0.07_L36]
    .venv/bin/python studies/sound/campaign.py save
    .venv/bin/python studies/sound/campaign.py status

Every row of studies/sound/points.csv is one inputs/fluid.in run folder in runs/sound/ (named
as lucy-kappa sweep-fluid names them) with modes > 0, run through the launcher of
lucy-kappa run; lucy_kappa.campaign saves, restores and keeps the ledger
(results/sound/state/, results/sound/ledger.csv).  report.py --runs runs/sound analyses them.
"""

import sys

from lucy_kappa.campaign import main, study_campaign
from lucy_kappa.study import Study

TARGET = 0.05  # relative error of kappa the points are planned to
CAMPAIGN = study_campaign(Study.of(__file__).folder / "points.csv", "fluid", TARGET)

if __name__ == "__main__":
    sys.exit(main(CAMPAIGN, description=__doc__.splitlines()[0]))
