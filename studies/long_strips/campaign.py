#!/usr/bin/env python3
"""Long Gaussian strips, run across working sessions: run, save, restore, ledger.

Usage, from the repository root:
    .venv/bin/python studies/long_strips/campaign.py run [--jobs 2] [--only T0.54_N288]
    .venv/bin/python studies/long_strips/campaign.py save
    .venv/bin/python studies/long_strips/campaign.py status

Every row of studies/long_strips/points.csv is one inputs/kappa.in run folder in
runs/long_strips/ (named as lucy-kappa sweep names them).  A run outlives a session
through results/long_strips/state/<folder>.tar.xz, which `save` writes: meta.json, every
record file and the newest restart file that find_restart would resume from (about
0.4 MB for 4(288x9) plus about 8 kB per block of 1000 time units; blocks and 1-spacing bins
are chosen to keep it that small).  `run` first restores a folder that runs/ lacks from that
file, then resumes it (the deck's own resume: records after the restart's step are
superseded), so what a killed session computed up to its last `save` is kept.  `save` also
appends to results/long_strips/ledger.csv the production time and core-hours of each
folder (from meta.json's segments; one row per point and day), kappa so far and the
production and core-hours at which its error would reach TARGET: the campaign's ledger
and plan.
"""

import argparse
import csv
import datetime
import subprocess
import sys
import tarfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from lucy_kappa import runfolder
from lucy_kappa.kappa import analyse_folder
from lucy_kappa.runfolder import RecordError
from lucy_kappa.runner import point_folder

REPO = Path(__file__).resolve().parents[2]
POINTS = Path(__file__).with_name("points.csv")
RUNS = REPO / "runs" / "long_strips"
RESULTS = REPO / "results" / "long_strips"
STATE = RESULTS / "state"
LEDGER = RESULTS / "ledger.csv"
LEDGER_COLUMNS = ("date", "folder", "N", "M", "T", "production_time", "core_hours", "kappa",
                  "kappa_err", "projected_time_to_target", "projected_core_hours_to_target")
TARGET = 0.10  # relative error each point is run to
# deck variables a row may set; the others keep inputs/kappa.in's defaults
ROW_VARIABLES = ("N", "M", "T", "thermostat", "dt", "equil", "block", "restart_every",
                 "binwidth", "seed")


def read_points(path=POINTS):
    """(name, deck variables) of every row of the points file ('#' lines are comments);
    the variables include run (the production to reach) and out (the run folder)."""
    with open(path) as handle:
        rows = list(csv.DictReader(line for line in handle if not line.startswith("#")))
    points = []
    for row in rows:
        variables = {name: row[name] for name in ROW_VARIABLES if row.get(name)}
        variables["run"] = row["run_length"]
        variables["out"] = str(point_folder(RUNS, variables).relative_to(REPO))
        points.append((f"T{row['T']}_N{row['N']}", variables))
    return points


def state_file(folder):
    return STATE / f"{Path(folder).name}.tar.xz"


def restore(folder):
    """Unpack the saved state of folder if runs/ lacks it; True if it did."""
    folder, saved = REPO / folder, state_file(folder)
    if (folder / runfolder.META).exists() or not saved.exists():
        return False
    with tarfile.open(saved) as archive:
        members = archive.getmembers()
        # save() writes plain files by their bare names; anything else is not its archive
        if any(not m.isfile() or Path(m.name).name != m.name for m in members):
            raise SystemExit(f"{saved}: not a state file of this campaign (paths or links)")
        folder.mkdir(parents=True)
        archive.extractall(folder, members)
    return True


def save(folder):
    """Write folder's continuation (meta.json, records, newest usable restart) to STATE."""
    folder = REPO / folder
    restart = runfolder.find_restart(folder)
    if restart is None:
        return None
    members = [folder / runfolder.META, restart[1]]
    members += [path for kind in runfolder.RECORD_KINDS
                for _, path in runfolder.segment_files(folder, kind)]
    STATE.mkdir(parents=True, exist_ok=True)
    partial = state_file(folder).with_suffix(".partial")
    with tarfile.open(partial, "w:xz") as archive:
        for path in members:
            archive.add(path, arcname=path.name)
    partial.replace(state_file(folder))  # a save cut short leaves the last good one
    return restart[0]


def cost(folder):
    """(production time units reached, core-hours) of a run folder, from meta.json."""
    meta = runfolder.read_meta(REPO / folder)
    p = meta["params"]
    core_seconds = sum(s.get("wall_seconds", 0.0) * s.get("mpi_ranks", 1)
                       for s in meta.get("segments", []))
    restart = runfolder.find_restart(REPO / folder)
    reached = (restart[0] * float(p["dt"]) - float(p["equil"])) if restart else 0.0
    return max(reached, 0.0), core_seconds / 3600.0


def projection(folder, reached, core_hours):
    """kappa's Estimate so far and, with the error falling as 1/sqrt(production), the
    production time and core-hours at which it reaches TARGET; Nones if it cannot yet be
    analysed (fewer than 8 production blocks).  reached, core_hours: cost(folder)."""
    try:
        kappa = analyse_folder(REPO / folder).kappa
    except RecordError:
        return None, None, None
    needed = reached * (kappa.error / abs(kappa.value) / TARGET) ** 2
    return kappa, needed, core_hours / reached * needed if reached else None


def run_point(name, variables):
    """Restore, then run or resume one point to its run length with lucy-kappa run."""
    restored = restore(variables["out"])
    origin = f", restored from {state_file(variables['out'])}" if restored else ""
    print(f"{name}: running {variables['out']}{origin}", flush=True)
    command = [str(REPO / "bin" / "lucy-kappa"), "run"]
    command += [f"{key}={value}" for key, value in variables.items()]
    return name, subprocess.run(command, cwd=REPO).returncode


def cmd_run(args):
    points = [(n, v) for n, v in read_points() if not args.only or n in args.only]
    with ThreadPoolExecutor(args.jobs) as pool:
        for name, code in pool.map(lambda point: run_point(*point), points):
            print(f"{name}: lucy-kappa run exited with {code}", flush=True)


def cmd_save(args):
    today = datetime.date.today().isoformat()
    saved = []
    for name, variables in read_points():
        folder = variables["out"]
        if not (REPO / folder / runfolder.META).exists():
            continue
        step = save(folder)
        reached, core_hours = cost(folder)
        kappa, needed, needed_core_hours = projection(folder, reached, core_hours)
        saved.append({"date": today, "folder": Path(folder).name, "N": variables["N"],
                      "M": variables["M"], "T": variables["T"],
                      "production_time": f"{reached:g}", "core_hours": f"{core_hours:.3f}",
                      "kappa": f"{kappa.value:.5g}" if kappa else "",
                      "kappa_err": f"{kappa.error:.3g}" if kappa else "",
                      "projected_time_to_target": f"{needed:.3g}" if kappa else "",
                      "projected_core_hours_to_target":
                          f"{needed_core_hours:.3g}" if needed_core_hours else ""})
        print(f"{name}: saved at step {step}: {reached:g} time units of production, "
              f"{core_hours:.2f} core-hours so far")
    # one row per point and day: a later save of the same day replaces the earlier one
    kept = []
    if LEDGER.exists():
        with open(LEDGER, newline="") as handle:
            kept = [row for row in csv.DictReader(handle)
                    if (row["date"], row["folder"]) not in
                    {(s["date"], s["folder"]) for s in saved}]
    RESULTS.mkdir(parents=True, exist_ok=True)
    with open(LEDGER, "w", newline="") as handle:
        writer = csv.DictWriter(handle, LEDGER_COLUMNS)
        writer.writeheader()
        writer.writerows(kept + saved)


def cmd_status(args):
    for name, variables in read_points():
        folder = variables["out"]
        if not (REPO / folder / runfolder.META).exists():
            where = "saved state" if state_file(folder).exists() else "not started"
            print(f"{name}: {where}")
            continue
        reached, core_hours = cost(folder)
        line = (f"{name}: {reached:g} of {variables['run']} time units, {core_hours:.2f} "
                "core-hours")
        kappa, needed, needed_core_hours = projection(folder, reached, core_hours)
        if kappa:
            line += (f"; kappa {kappa.value:.4g} +/- {kappa.error:.2g}: {TARGET:.0%} at about "
                     f"{needed:.3g} time units, {needed_core_hours:.3g} core-hours")
        print(line)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    commands = parser.add_subparsers(dest="command", required=True)
    run = commands.add_parser("run", help="restore and run or resume the points")
    run.add_argument("--jobs", type=int, default=2, help="points at a time (one core each)")
    run.add_argument("--only", nargs="*", help="point names, e.g. T0.54_N288")
    run.set_defaults(handler=cmd_run)
    commands.add_parser("save", help="write each folder's continuation and the ledger"
                        ).set_defaults(handler=cmd_save)
    commands.add_parser("status", help="production reached per point"
                        ).set_defaults(handler=cmd_status)
    args = parser.parse_args(argv)
    args.handler(args)


if __name__ == "__main__":
    sys.exit(main())
