#!/usr/bin/env python3
"""Run the canonical points of studies/equilibrium/points.csv, one LAMMPS process at a time.

Usage, from the repository root:
    .venv/bin/python studies/equilibrium/run.py [--root runs/equilibrium] [--plugin PATH]

Each point runs ``nice -n NICE lmp -in inputs/equilibrium.in`` (NICE 19 unless --nice says
otherwise) in ROOT/T<T>_L<L>/ (T<T>_L<L>_n<n>/ at a density n other than 1) and, when LAMMPS
exits cleanly, writes point.json there (the point's parameters, atoms, area, CPU seconds).
A point is skipped when its folder already has point.json, so an interrupted scan continues,
or when the committed results/equilibrium/equilibrium.json already holds its run (the scan's
run folders are not committed: report.py takes those points from the committed results).
"""

import json
import resource
import subprocess
import time
from pathlib import Path

from lucy_kappa.study import REPO, Study, read_rows

STUDY = Study.of(__file__)
POINTS = STUDY.points
RESULTS = STUDY.results / "equilibrium.json"
PARAMETERS = ("T", "L", "n", "dt", "run", "equil", "tdamp", "seed")  # the columns of points.csv


def read_points(path=POINTS):
    """The rows of a points file as dicts of floats (comment lines start with #)."""
    return [{key: float(value) for key, value in row.items()} for row in read_rows(path)]


def folder_name(point):
    """Run folder of one point, e.g. T0.07_L24 at density 1, T0.07_L24_n0.9 at another."""
    density = "" if point["n"] == 1.0 else f"_n{point['n']:g}"
    return f"T{point['T']:g}_L{int(point['L'])}{density}"


def committed_runs(path=RESULTS):
    """The run records (point.json of each run) that the committed results were made from.

    Results written before the density column existed have no "n": their runs are at n = 1.
    """
    if not path.exists():
        return []
    return [{"n": 1.0, **run} for run in json.loads(path.read_text())["runs"]]


def committed_run(point, runs):
    """The record in runs (committed_runs) of the same point, or None."""
    return next((run for run in runs if all(run[key] == point[key] for key in PARAMETERS)), None)


def run_point(point, folder, plugin, niceness):
    """Run one point in folder at nice level niceness; write folder/point.json on success.

    Returns CPU seconds.
    """
    folder.mkdir(parents=True, exist_ok=True)
    variables = {"T": f"{point['T']:g}", "L": int(point["L"]), "n": f"{point['n']:g}",
                 "dt": point["dt"], "run": point["run"], "equil": point["equil"],
                 "tdamp": point["tdamp"], "seed": int(point["seed"]), "out": folder,
                 "plugin": plugin}
    command = ["nice", "-n", str(niceness), "lmp", "-in", str(REPO / "inputs/equilibrium.in"),
               "-log", str(folder / "log.lammps"), "-screen", "none"]
    for name, value in variables.items():
        command += ["-var", name, str(value)]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.monotonic()
    subprocess.run(command, check=True, cwd=REPO)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    record = dict(point, n_atoms=int(point["L"]) ** 2, area=float(point["L"]) ** 2 / point["n"],
                  cpu_seconds=round(cpu, 1), wall_seconds=round(time.monotonic() - start, 1))
    (folder / "point.json").write_text(json.dumps(record, indent=1) + "\n")
    return cpu


def main():
    parser = STUDY.parser(__doc__, runs=False)
    parser.add_argument("--root", type=Path, default=STUDY.runs)
    parser.add_argument("--plugin", type=Path, default=REPO / "build/lucyplugin.lmp")
    parser.add_argument("--nice", type=int, default=19, help="nice level of lmp (default 19)")
    args = parser.parse_args()
    committed = committed_runs()
    for point in read_points():
        folder = args.root / folder_name(point)
        if (folder / "point.json").exists():
            print(f"{folder}: done, skipped", flush=True)
            continue
        if committed_run(point, committed) is not None:
            print(f"{folder}: in {RESULTS.relative_to(REPO)}, skipped", flush=True)
            continue
        cpu = run_point(point, folder, args.plugin.resolve(), args.nice)
        print(f"{folder}: {cpu:.0f} CPU seconds", flush=True)


if __name__ == "__main__":
    main()
