#!/usr/bin/env python3
"""A deck with pair lucy's cluster kernel against its reference path, CPU time.

  .venv/bin/python studies/performance/cluster_kernel.py [--deck kappa|fluid] [--rounds 5]
      [--out results/performance/cluster_kernel.json]

Scratch copies of inputs/kappa.in (or, with --deck fluid, of inputs/fluid.in: the 36 x 36
Green-Kubo box with its stress and heat-flux samples every 5 steps, the same lengths; its
summary line is kept instead of kappa's) (a temporary folder: the measurement only) with `timer full`
before the run and its pair_style's neigh keyword set to `own` (the reference: the half list
and the list kernel LUCY_SIMD allows, `pair lucy: 2d one-type kernel avx2` on an AVX2 CPU)
and to `cluster` (the cluster-pair list and kernel, `avx2-cluster`; the deck's default).  Each round runs, one after
another, at T = 0.07 (equil 100, run 500, dt 0.02: 30 000 steps) and T = 0.54 (equil 50, run
250, dt 0.01: 30 000 steps), one rank, lmp at nice 5, both ways, the order of the two ways
alternating from round to round.  The machine is shared, so the figures are CPU time: the
sections of LAMMPS's timing breakdown times their %CPU (timing.parse_cpu_breakdown), in ns per atom
and step, and the whole process's user + system seconds; per T and way their medians over
rounds with [min, max], and the per-round ratios cluster / reference with median and range.
"""

import argparse
import json
import os
import re
import resource
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

from lucy_kappa.study import REPO, Study
from modify_shares import TEMPERATURES  # the deck lengths (studies/performance/modify_shares.py)
from timing import cpu_model, ns_per_atom_step, parse_cpu_breakdown, with_neigh, with_timer_full

STUDY = Study.of(__file__)
WAYS = {"reference": "neigh own", "cluster": "neigh cluster"}
SUMMARY_LINE = {"kappa": r"^kappa = .*$", "fluid": r"^Green-Kubo: .*$"}  # each deck's last word


def decks(scratch, name):
    deck = (REPO / "inputs" / f"{name}.in").read_text()
    timed = with_timer_full(deck)
    paths = {}
    for way, neigh in WAYS.items():
        paths[way] = Path(scratch) / f"{name}_{way}.in"
        paths[way].write_text(with_neigh(timed, neigh.split()[1]))
    return paths


def run_one(deck, T, scratch, summary):
    equil, run = TEMPERATURES[T]
    folder = Path(tempfile.mkdtemp(dir=scratch, prefix="run."))
    env = dict(os.environ, PYTHONPATH=str(REPO / "analysis"))
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    with open(folder / "screen", "w") as screen:
        subprocess.run(["nice", "-n", "5", "lmp", "-in", str(deck), "-var", "repo", str(REPO),
                        "-var", "T", T, "-var", "equil", str(equil), "-var", "run", str(run),
                        "-var", "out", str(folder / "out"), "-log", str(folder / "log.lammps")],
                       cwd=REPO, env=env, stdout=screen, stderr=subprocess.STDOUT, check=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    text = (folder / "screen").read_text()
    figures = parse_cpu_breakdown(text)
    figures["kernel"] = re.findall(r"pair lucy: 2d one-type kernel (\S+)", text)[-1]
    figures["process_cpu_s"] = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    figures["kappa_line"] = re.findall(summary, text, re.M)[-1]
    return figures


def spread(values):
    return {"median": round(statistics.median(values), 4), "min": round(min(values), 4),
            "max": round(max(values), 4)}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--deck", choices=sorted(SUMMARY_LINE), default="kappa")
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--out", default=str(STUDY.results / "cluster_kernel.json"))
    args = parser.parse_args()
    runs = {T: {way: [] for way in WAYS} for T in TEMPERATURES}
    loads = []
    with tempfile.TemporaryDirectory(prefix="cluster_kernel.") as scratch:
        paths = decks(scratch, args.deck)
        for rnd in range(args.rounds):
            order = list(WAYS) if rnd % 2 == 0 else list(WAYS)[::-1]
            for T in TEMPERATURES:
                for way in order:
                    loads.append(os.getloadavg()[0])
                    runs[T][way].append(run_one(paths[way], T, scratch,
                                                SUMMARY_LINE[args.deck]))
                    print(f"round {rnd + 1} T {T} {way}: Pair "
                          f"{ns_per_atom_step(runs[T][way][-1], 'Pair_cpu'):.1f} ns (CPU), loop "
                          f"{ns_per_atom_step(runs[T][way][-1], 'loop_cpu'):.1f}", flush=True)
    keys = ["Pair_cpu", "Modify_cpu", "Comm_cpu", "Neigh_cpu", "Other_cpu", "loop_cpu"]
    result = {
        "unit": "ns per atom and step (CPU time: timer full's seconds times %CPU)",
        "cpu": cpu_model(),
        "deck": f"inputs/{args.deck}.in",
        "date": time.strftime("%Y-%m-%d"),
        "rounds": args.rounds,
        "load_average_1min": spread(loads),
        "decks": {T: {"equil": e, "run": r} for T, (e, r) in TEMPERATURES.items()},
        "ways": WAYS,
        "cases": {},
    }
    for T in TEMPERATURES:
        case = {"kernels": {way: sorted({f["kernel"] for f in runs[T][way]}) for way in WAYS},
                "steps": runs[T]["reference"][0]["steps"],
                "atoms": runs[T]["reference"][0]["atoms"]}
        for way in WAYS:
            rounds = runs[T][way]
            case[way] = {key: spread([ns_per_atom_step(f, key) for f in rounds]) for key in keys}
            case[way]["process_cpu_s"] = spread([f["process_cpu_s"] for f in rounds])
            for key in ("Pair_cpu", "loop_cpu"):
                case[way][f"per_round_{key.lower()}"] = [round(ns_per_atom_step(f, key), 2)
                                                         for f in rounds]
            case[way]["kappa_lines"] = [f["kappa_line"] for f in runs[T][way]]
        pairs = list(zip(runs[T]["cluster"], runs[T]["reference"]))
        case["ratio_cluster_over_reference"] = {
            key: spread([ns_per_atom_step(c, key) / ns_per_atom_step(r, key) for c, r in pairs])
            for key in ("Pair_cpu", "loop_cpu")}
        case["ratio_cluster_over_reference"]["process_cpu_s"] = spread(
            [c["process_cpu_s"] / r["process_cpu_s"] for c, r in pairs])
        result["cases"][T] = case
    Path(args.out).write_text(json.dumps(result, indent=1) + "\n")
    print(json.dumps({T: c["ratio_cluster_over_reference"] for T, c in result["cases"].items()},
                     indent=1))


if __name__ == "__main__":
    main()
