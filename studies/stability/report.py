#!/usr/bin/env python3
"""The tables of the stability cases, rebuilt from their results in results/stability/.

  .venv/bin/python studies/stability/report.py

Each case script (run.py runs them) writes its records as results/stability/<name>.json and
its table as <name>.csv; this rewrites the tables of dt_scan, hot_cases, tau_scan and
geometry_cases from the JSON records (common.flat, each script's COLUMNS), without running
anything.  kill_resume.json and long_run_T<T>.json have no table.
"""

import json

import dt_scan
import geometry_cases
import hot_cases
import tau_scan
from common import RESULTS, flat, write_csv

from lucy_kappa.study import Study

STUDY = Study.of(__file__)
TABLES = (dt_scan, hot_cases, tau_scan, geometry_cases)


def main():
    STUDY.arguments(__doc__, runs=False)
    for case in TABLES:
        name = case.__name__
        records = json.loads((RESULTS / f"{name}.json").read_text())
        write_csv(RESULTS / f"{name}.csv", [flat(r) for r in records], case.COLUMNS)


if __name__ == "__main__":
    main()
