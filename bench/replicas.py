#!/usr/bin/env python3
"""Wall time to a target error on 2 cores: 2 replicas against 2 MPI ranks against 1 rank.

  /usr/bin/python3 bench/replicas.py [--sizes 6x6,9x9,18x18,36x18] [--target 0.05]
      [--out results/performance/replicas.json]

For each strip size, three runs of `lucy-kappa run ... --target` from an empty folder, one
after another: on one rank, on two MPI ranks (--np 2), and as two single-rank replicas side
by side (--replicas 2); Gaussian reservoirs at T = 0.07, dt = 0.02 (inputs/kappa_T007.in).
Reported per run: the whole command's wall time, the core-seconds of LAMMPS, the production
time simulated and the kappa reached.
"""

import argparse
import json
import subprocess
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
MODES = {"1 rank": [], "2 ranks": ["--np", "2"], "2 replicas": ["--replicas", "2"]}
STATE = ["T=0.07", "dt=0.02", "thermostat=G"]


def time_to_target(size, mode, target, workdir):
    """One run of lucy-kappa run --target from an empty folder; its figures."""
    N, M = size.split("x")
    out = workdir / f"{size}_{mode.replace(' ', '_')}"
    command = [str(REPO / "bin" / "lucy-kappa"), "run", f"out={out}", f"N={N}", f"M={M}",
               *STATE, "--target", str(target), "--max-run", "400000", *MODES[mode]]
    started = time.monotonic()
    subprocess.run(command, cwd=REPO, check=True, capture_output=True, text=True)
    wall = time.monotonic() - started
    result = json.loads((out / "kappa.json").read_text())
    return {"size": size, "mode": mode, "wall_seconds": wall,
            "core_seconds": result["core_seconds"], "kappa": result["kappa"],
            "kappa_err": result["kappa_err"], "production_time": result["production_time"],
            "reached": result["cost"]["reached"]}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="6x6,9x9,18x18,36x18")
    parser.add_argument("--target", type=float, default=0.05)
    parser.add_argument("--out", default=str(REPO / "results" / "performance" / "replicas.json"))
    args = parser.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for size in args.sizes.split(","):
            for mode in MODES:
                rows.append(time_to_target(size, mode, args.target, Path(tmp)))
                print(json.dumps(rows[-1]), flush=True)
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps({"target": args.target, "state": STATE,
                                          "rows": rows}, indent=1) + "\n")


if __name__ == "__main__":
    main()
