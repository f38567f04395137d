#!/usr/bin/env python3
"""Wall time of `lucy-kappa run ... --target` from an empty folder, for several checkouts.

  /usr/bin/python3 studies/performance/time_to_target.py NAME=CHECKOUT [NAME=CHECKOUT ...] [--repeat 2]
      [--var T=0.07 ...] [--target 0.05] [--out results/performance/time_to_target.json]

Each checkout runs its own bin/lucy-kappa with its own defaults (whatever `run` chooses on
this machine: ranks, replicas), one checkout after the other in every round; reported are
each run's wall time, kappa and production time, and the per-round ratio of every checkout's
wall time to the first one's (median, minimum, maximum).
"""

import argparse
import json
import re
import statistics
import subprocess
import tempfile
import time
from pathlib import Path
from lucy_kappa.study import Study

STUDY = Study.of(__file__)


def time_to_target(checkout, variables, target, out):
    """Wall seconds, kappa and production time of one run to the target from an empty folder."""
    command = [str(Path(checkout) / "bin" / "lucy-kappa"), "run", f"out={out}", *variables,
               "--target", str(target)]
    started = time.monotonic()
    output = subprocess.run(command, cwd=checkout, check=True, capture_output=True,
                            text=True).stdout
    wall = time.monotonic() - started
    # run_to_target's log: "run 4000: kappa = ... (relative 0.083, target 0.05)" per extension
    path = [{"run": float(m[1]), "relative_error": float(m[2])}
            for m in re.finditer(r"^run ([\d.e+]+): kappa = .*\(relative ([\d.]+)", output, re.M)]
    # a checkout of another version writes its own kappa.json schema: read as plain JSON
    result = json.loads((Path(out) / "kappa.json").read_text())
    subprocess.run(["rm", "-rf", str(out)], check=True)
    return {"wall_seconds": wall, "kappa": result["kappa"], "kappa_err": result["kappa_err"],
            "production_time": result["production_time"],
            "replicas": result.get("replicas", {}).get("count", 1),
            "mpi_ranks": result["mpi_ranks"], "extensions": path}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("checkouts", nargs="+", metavar="NAME=CHECKOUT")
    parser.add_argument("--repeat", type=int, default=2)
    parser.add_argument("--var", action="append", default=None, metavar="NAME=VALUE",
                        help="deck variables (default T=0.07: 4(18x18), Gaussian)")
    parser.add_argument("--target", type=float, default=0.05)
    parser.add_argument("--out", default=str(STUDY.results /
                                             "time_to_target.json"))
    args = parser.parse_args()
    checkouts = dict(c.split("=", 1) for c in args.checkouts)
    variables = args.var or ["T=0.07"]
    rounds = []
    with tempfile.TemporaryDirectory() as tmp:
        for number in range(args.repeat):
            rounds.append({name: time_to_target(path, variables, args.target,
                                                Path(tmp) / name)
                           for name, path in checkouts.items()})
            print(json.dumps(rounds[-1]), flush=True)
    first = next(iter(checkouts))
    ratios = {name: [r[name]["wall_seconds"] / r[first]["wall_seconds"] for r in rounds]
              for name in checkouts if name != first}
    summary = {name: {"median": statistics.median(v), "min": min(v), "max": max(v)}
               for name, v in ratios.items()}
    print(json.dumps(summary))
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps({"checkouts": checkouts, "variables": variables,
                                          "target": args.target, "rounds": rounds,
                                          f"wall_seconds_ratio_to_{first}": summary},
                                         indent=1) + "\n")


if __name__ == "__main__":
    main()
