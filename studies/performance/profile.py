#!/usr/bin/env python3
"""Where the default kappa deck's time goes, function by function: a perf profile of one run.

  .venv/bin/python studies/performance/profile.py [--temperatures 0.07,0.54] [--top 25]
      [--out results/performance/profile.json]

Each run is inputs/kappa.in at its defaults but for equil 100 and run 500 time units (T =
0.07; 50 and 250 at T = 0.54: 30 000 steps each), one rank, under `perf record` (999 samples
per second of CPU time, so the shares do not depend on the machine's load).  Reported per
T: the share of the process's samples of each of the TOP functions (perf report --sort
symbol, self time) and of the groups that docs/performance.md discusses: the sampling steps'
cluster kernel (its ev form and tally), the pair kernel, the cluster list (build, prune,
positions, forces back), the sampling steps' general path with its half list (neigh own, or
neigh cluster before its ev form), LAMMPS's fix nve, temp/rescale with its temperature, fix
reflect/internal, and the rest.  Needs perf (Debian's linux-perf).
"""

import argparse
import json
import os
import re
import subprocess
import tempfile
from pathlib import Path

from lucy_kappa.study import REPO, Study
from timing import cpu_model

STUDY = Study.of(__file__)
TEMPERATURES = {"0.07": (100, 500), "0.54": (50, 250)}
# the groups of functions, by a pattern of their symbol
GROUPS = {
    "sampling steps (the cluster kernel's ev form, its tally)":
        r"cluster_forces_avx2<1>|LucyClusterList::tally",
    "cluster kernel": r"cluster_forces",
    "cluster list": r"LucyClusterList::",
    "sampling steps (general path, own half list)": r"PairLucy::eval<|LucyNeighList::|scan_onetype",
    "fix nve": r"FixNVE::",
    "temp/rescale and its temperature": r"FixTempRescale::|ComputeTemp::",
    "fix reflect/internal": r"FixReflectInternal::",
    "neighbour checks and communication": r"Neighbor::|Comm|AtomVec::|Domain::",
    "sampling computes and averages": r"Compute(?!Temp)\w*::|FixAve\w*::",
    "Python (the deck's checks and analysis)": r"^_Py|^Py",
}


def profile_once(T, workdir):
    """perf's self-time share of each symbol of one run: symbol -> percent, and the kernel line."""
    equil, run = TEMPERATURES[T]
    data = workdir / f"perf.{T}.data"
    command = ["perf", "record", "-F", "999", "-o", str(data), "--", "lmp", "-in",
               str(REPO / "inputs" / "kappa.in"), "-var", "repo", str(REPO), "-var", "T", T,
               "-var", "equil", str(equil), "-var", "run", str(run), "-var", "out",
               str(workdir / f"out.{T}"), "-log", str(workdir / f"log.{T}")]
    env = dict(os.environ, PYTHONPATH=str(REPO / "analysis"))
    screen = subprocess.run(command, cwd=REPO, env=env, capture_output=True, text=True,
                            check=True).stdout
    report = subprocess.run(["perf", "report", "-i", str(data), "--no-children", "--sort",
                             "symbol", "--stdio"], capture_output=True, text=True,
                            check=True).stdout
    shares = {}
    for line in report.splitlines():
        found = re.match(r"^\s+([\d.]+)%\s+\[[.k]\]\s+(.*?)\s*$", line)
        if found:
            shares[found.group(2)] = shares.get(found.group(2), 0.0) + float(found.group(1))
    kernel = re.findall(r"^pair lucy: (.*\bkernel \S+)", screen, re.M)
    return shares, kernel[-1] if kernel else None


def grouped(shares):
    """The GROUPS' percentages, and the rest's."""
    out = {name: 0.0 for name in GROUPS}
    rest = 0.0
    for symbol, share in shares.items():
        name = next((n for n, pattern in GROUPS.items() if re.search(pattern, symbol)), None)
        if name:
            out[name] += share
        else:
            rest += share
    out["the rest"] = rest
    return {name: round(value, 1) for name, value in out.items()}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--temperatures", default=",".join(TEMPERATURES))
    parser.add_argument("--top", type=int, default=25)
    parser.add_argument("--out", default=str(STUDY.results / "profile.json"))
    args = parser.parse_args()
    result = {"cpu": cpu_model(), "unit": "percent of the process's perf samples (self time)",
              "cases": {}}
    with tempfile.TemporaryDirectory(prefix="profile.") as scratch:
        for T in args.temperatures.split(","):
            shares, kernel = profile_once(T, Path(scratch))
            top = sorted(shares.items(), key=lambda item: -item[1])[:args.top]
            result["cases"][T] = {"kernel": kernel, "groups": grouped(shares),
                                  "top": {symbol: round(share, 2) for symbol, share in top}}
    Path(args.out).write_text(json.dumps(result, indent=1) + "\n")
    print(json.dumps({T: c["groups"] for T, c in result["cases"].items()}, indent=1))


if __name__ == "__main__":
    main()
