#!/usr/bin/env python3
"""Run the canonical points of studies/equilibrium/points.csv, one LAMMPS process at a time.

Usage, from the repository root:
    .venv/bin/python studies/equilibrium/run.py [--root runs/equilibrium] [--plugin PATH]

Each point runs ``nice -n 19 lmp -in inputs/equilibrium.in`` in ROOT/T<T>_L<L>/ and, when LAMMPS
exits cleanly, writes point.json there (the point's parameters, atoms, area, CPU seconds).
A folder that already has point.json is skipped, so an interrupted scan continues.
"""

import argparse
import csv
import json
import resource
import subprocess
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
POINTS = Path(__file__).with_name("points.csv")


def read_points(path=POINTS):
    """The rows of a points file as dicts of floats (comment lines start with #)."""
    with open(path) as f:
        rows = csv.DictReader(line for line in f if not line.startswith("#"))
        return [{key: float(value) for key, value in row.items()} for row in rows]


def folder_name(point):
    """Run folder of one point, e.g. T0.07_L24."""
    return f"T{point['T']:g}_L{int(point['L'])}"


def run_point(point, folder, plugin):
    """Run one point in folder; write folder/point.json on success. Returns CPU seconds."""
    folder.mkdir(parents=True, exist_ok=True)
    variables = {"T": f"{point['T']:g}", "L": int(point["L"]), "dt": point["dt"],
                 "run": point["run"], "equil": point["equil"], "tdamp": point["tdamp"],
                 "seed": int(point["seed"]), "out": folder, "plugin": plugin}
    command = ["nice", "-n", "19", "lmp", "-in", str(REPO / "inputs/equilibrium.in"),
               "-log", str(folder / "log.lammps"), "-screen", "none"]
    for name, value in variables.items():
        command += ["-var", name, str(value)]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.monotonic()
    subprocess.run(command, check=True, cwd=REPO)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    record = dict(point, n_atoms=int(point["L"]) ** 2, area=float(point["L"]) ** 2,
                  cpu_seconds=round(cpu, 1), wall_seconds=round(time.monotonic() - start, 1))
    (folder / "point.json").write_text(json.dumps(record, indent=1) + "\n")
    return cpu


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--root", type=Path, default=REPO / "runs/equilibrium")
    parser.add_argument("--plugin", type=Path, default=REPO / "build/lucyplugin.lmp")
    args = parser.parse_args()
    for point in read_points():
        folder = args.root / folder_name(point)
        if (folder / "point.json").exists():
            print(f"{folder}: done, skipped", flush=True)
            continue
        cpu = run_point(point, folder, args.plugin.resolve())
        print(f"{folder}: {cpu:.0f} CPU seconds", flush=True)


if __name__ == "__main__":
    main()
