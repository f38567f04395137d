#!/usr/bin/env python3
"""Re-analyse the Table I runs and write results/table1.csv, its figures and a Markdown table.

  .venv/bin/python reproduce/table1_report.py [--root runs/table1]

Every state point of reproduce/table1_rows.csv is looked up in its output folder
(lucy_kappa.runner.point_folder), analysed again with the current analysis, and written with
the calibration value beside it: results/table1.csv, results/table1.md (for docs/results.md),
results/table1_kappa_vs_N.png and results/profile_T0.07_G_N18_M18.png.
"""

import argparse
import os
import csv
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

from lucy_kappa.runfolder import read_meta
from lucy_kappa.figures import kappa_vs_length_figure, profile_figure
from lucy_kappa.kappa import analyse_folder, load_folder
from lucy_kappa.runner import point_folder, read_state_points, table_row, write_table

POINTS = REPO / "reproduce" / "table1_rows.csv"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--root", default=str(REPO / "runs" / "table1"))
    parser.add_argument("--points", default=str(POINTS))
    parser.add_argument("--results", default=str(REPO / "results"))
    args = parser.parse_args()
    results = Path(args.results)
    results.mkdir(parents=True, exist_ok=True)
    rows, missing = [], []
    for row in read_state_points(args.points):
        variables = dict(N=int(row["N"]), M=int(row["M"]), thermostat=row["thermostat"],
                         T=float(row["T"]), run=float(row["run_length"]))
        folder = point_folder(args.root, variables)
        meta = read_meta(folder)
        if "finished_step" not in meta or meta["finished_step"] < meta["derived"]["nsteps"]:
            missing.append(str(folder))
            continue
        result = analyse_folder(folder)
        rows.append(table_row(row, result, os.path.relpath(folder, REPO)))
        if (result.N, result.M, result.thermostat, result.T) == (18, 18, "G", 0.07):
            _, _, profile, p, _ = load_folder(folder)
            profile_figure(profile, result, p, results / "profile_T0.07_G_N18_M18.png")
    write_table(rows, results / "table1.csv")
    kappa_vs_length_figure(rows, results / "table1_kappa_vs_N.png")

    lines = ["| N x M | thermostat | T | run | kappa | flux | reservoir | Enskog | paper | potential part |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        paper = r["kappa_paper"] or ""
        lines.append(
            f"| {r['N']} x {r['M']} | {r['thermostat']} | {r['T']:g} | {r['run_length']:g} "
            f"| {r['kappa']:.3f} +/- {r['kappa_err']:.3f} "
            f"| {r['kappa_flux']:.3f} +/- {r['kappa_flux_err']:.3f} "
            f"| {r['kappa_reservoir']:.3f} +/- {r['kappa_reservoir_err']:.3f} "
            f"| {r['kappa_enskog']:.3g} | {paper} "
            f"| {100 * r['potential_fraction']:.0f} +/- {100 * r['potential_fraction_err']:.0f} % |")
    (results / "table1.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    if missing:
        print("not finished yet:\n  " + "\n  ".join(missing))


if __name__ == "__main__":
    main()
