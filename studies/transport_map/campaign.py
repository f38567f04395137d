#!/usr/bin/env python3
"""The transport map's runs (inputs/fluid.in at any dimension, density and h): run, save,
restore, ledger.

Usage, from the repository root:
    .venv/bin/python studies/transport_map/campaign.py run [--jobs 1] [--np 1] [--only NAME]
    .venv/bin/python studies/transport_map/campaign.py save
    .venv/bin/python studies/transport_map/campaign.py status

Every row of studies/transport_map/points.csv is one run folder in runs/transport_map/
(named by lucy_kappa.sweeps.fluid_point), run to its run length through the launcher of
lucy-kappa run and planned to an error of TARGET on kappa; lucy_kappa.campaign saves,
restores and keeps the ledger (results/transport_map/state/, results/transport_map/ledger.csv).
report.py tabulates the runs in the kernel's units.
"""

import sys

from lucy_kappa.campaign import main, study_campaign
from lucy_kappa.study import Study

TARGET = 0.05  # relative error of kappa the points are planned to (issue 38: eta, kappa, zeta)
CAMPAIGN = study_campaign(Study.of(__file__).folder / "points.csv", "fluid", TARGET)

if __name__ == "__main__":
    sys.exit(main(CAMPAIGN, description=__doc__.splitlines()[0]))
