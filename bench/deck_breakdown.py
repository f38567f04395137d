#!/usr/bin/python3
"""Timing breakdown (Pair, Neigh, Comm, Modify, ...) of the full kappa deck for several plugin builds.

  /usr/bin/python3 bench/deck_breakdown.py NAME=path/lucyplugin.lmp [NAME=...] [--repeat 3]
      [--ranks 1] [--var N=18 --var M=18 ...] [--out results/performance/deck_breakdown.json]

Each round runs every build once, one after another (side by side under the same machine
load); the medians over rounds are reported, with the steps/s ratio to the first build.
To time a baseline, build an older commit: git worktree add /tmp/old COMMIT &&
cmake -S /tmp/old -B /tmp/old/build && cmake --build /tmp/old/build.
"""

import argparse
import json
import re
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "analysis"))
from lucy_kappa.runner import deck_command, deck_environment  # noqa: E402
SECTIONS = ("Pair", "Neigh", "Comm", "Output", "Modify", "Other")


def run_deck(plugin, ranks, variables, workdir):
    command = deck_command(dict(variables, plugin=plugin, out=workdir / "out"), ranks,
                           deck=REPO / "inputs" / "kappa_T007.in")
    out = subprocess.run(command, cwd=REPO, capture_output=True, text=True,
                         env=deck_environment(), check=True).stdout
    subprocess.run(["rm", "-rf", str(workdir / "out")], check=True)
    loop = re.findall(r"Loop time of ([\d.e+-]+) on \d+ procs for (\d+) steps", out)[-1]
    timing = {"steps_per_second": int(loop[1]) / float(loop[0])}
    table = out[out.rindex("MPI task timing breakdown"):]
    for section in SECTIONS:
        match = re.search(rf"^{section}\s*\|.*?\|\s*([\d.e+-]+)\s*\|.*\|\s*([\d.]+)\s*$", table, re.M)
        timing[section + "_percent"] = float(match.group(2)) if match else 0.0
    return timing


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("builds", nargs="+", metavar="NAME=PLUGIN_LMP")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--ranks", type=int, default=1)
    parser.add_argument("--var", action="append", default=["equil=0", "run=200"],
                        metavar="NAME=VALUE", help="deck variables (default equil=0 run=200)")
    parser.add_argument("--out", default=str(REPO / "results" / "performance" / "deck_breakdown.json"))
    args = parser.parse_args()
    builds = dict(b.split("=", 1) for b in args.builds)
    variables = dict(v.split("=", 1) for v in args.var)
    with tempfile.TemporaryDirectory() as tmp:
        rounds = [{name: run_deck(path, args.ranks, variables, Path(tmp)) for name, path in builds.items()}
                  for _ in range(args.repeat)]
    first = next(iter(builds))
    results = {"variables": variables, "ranks": args.ranks, "repeat": args.repeat, "builds": {}}
    for name in builds:
        entry = {key: statistics.median(r[name][key] for r in rounds) for key in rounds[0][name]}
        entry["speedup_vs_" + first] = statistics.median(
            r[name]["steps_per_second"] / r[first]["steps_per_second"] for r in rounds)
        results["builds"][name] = entry
        print(name, json.dumps(entry))
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(results, indent=1) + "\n")


if __name__ == "__main__":
    main()
