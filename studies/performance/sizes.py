#!/usr/bin/env python3
"""ns per atom and step of the default kappa deck against system size, section by section.

  .venv/bin/python studies/performance/sizes.py [--sizes 18x18,72x36,216x36,144x144]
      [--temperatures 0.07,0.54] [--steps 4000] [--rounds 3] [--neigh own] [--load "..."]
      [--out results/performance/sizes.json]

Each run is inputs/kappa.in (Gaussian reservoirs, the deck's automatic dt and skin) on one
rank, from the lattice, with `timer full` added (timing.with_timer_full), for about STEPS
steps: equilibration and production of 1/5 and 4/5 of them in 8 blocks, so every record
the deck writes is still written.  Sizes run one after another within a round, so that
their ratios compare runs under the same load.  Reported per size and T, medians over
rounds: LAMMPS's sections in ns per atom and step, wall and CPU (timer full's %CPU: on a
shared machine CPU time is the figure to compare), the kernel that ran, list builds per
step, and the bytes of the per-atom arrays a step streams (x, v, f: 3 x 24 bytes per
atom, against the CPU's L2 and L3).  Where caches matter the CPU ns per atom and step
grow with size; 4(144x144) holds as many atoms as the width campaign's widest strips.
--neigh sets pair lucy's neigh keyword (the deck's is cluster; own is the list kernel).
"""

import argparse
import json
import os
import statistics
import subprocess
import tempfile
from pathlib import Path

from lucy_kappa.study import REPO, Study
from timing import (SECTIONS, cpu_model, ns_per_atom_step, parse_cpu_breakdown, with_neigh,
                    with_timer_full)

STUDY = Study.of(__file__)
BLOCKS = 8  # the deck's records need blocks; 8 is the analysis's minimum of production
# bytes of x, v and f per atom (3 doubles each): what a step reads and writes at least
STREAMED_BYTES_PER_ATOM = 3 * 3 * 8


def deck_dt(T):
    """The deck's automatic timestep (inputs/kappa.in: 0.02 up to T = 0.07, else 0.01)."""
    return 0.02 if float(T) <= 0.07 else 0.01


def run_once(deck, size, T, steps, scratch):
    """One timed run; parse_cpu_breakdown's figures, with the run's list builds."""
    N, M = size.split("x")
    dt = deck_dt(T)
    time_units = steps * dt
    block = time_units * 4 / 5 / BLOCKS
    folder = Path(tempfile.mkdtemp(dir=scratch, prefix=f"{size}_T{T}."))
    command = ["lmp", "-in", str(deck), "-var", "repo", str(REPO), "-var", "N", N, "-var", "M", M,
               "-var", "T", T, "-var", "equil", f"{time_units / 5:g}", "-var", "run",
               f"{time_units * 4 / 5:g}", "-var", "block", f"{block:g}", "-var",
               "restart_every", f"{time_units:g}", "-var", "out", str(folder / "out"),
               "-log", str(folder / "log.lammps")]
    env = dict(os.environ, PYTHONPATH=str(REPO / "analysis"))
    screen = subprocess.run(command, cwd=REPO, env=env, capture_output=True, text=True).stdout
    figures = parse_cpu_breakdown(screen)
    if figures is None:
        raise SystemExit(f"{size} at T = {T}: no timing breakdown; the run's end:\n"
                         + "\n".join(screen.splitlines()[-20:]))
    builds = [line for line in screen.splitlines() if line.startswith("Neighbor list builds")]
    figures["list_builds"] = int(builds[-1].split("=")[1]) if builds else None
    return figures


def summary(runs):
    """The medians over rounds of one size and T."""
    keys = list(SECTIONS) + [s + "_cpu" for s in SECTIONS] + ["loop", "loop_cpu"]
    first = runs[0]
    return {"atoms": first["atoms"], "steps": first["steps"], "rounds": len(runs),
            "kernel": first["kernel"],
            "streamed_kib": round(first["atoms"] * STREAMED_BYTES_PER_ATOM / 1024, 1),
            "steps_per_list_build": round(statistics.median(
                r["steps"] / r["list_builds"] for r in runs if r["list_builds"]), 1),
            "ns_per_atom_step": {key: round(statistics.median(ns_per_atom_step(r, key)
                                                              for r in runs), 1)
                                 for key in keys}}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="18x18,72x36,216x36,144x144")
    parser.add_argument("--temperatures", default="0.07,0.54")
    parser.add_argument("--steps", type=int, default=4000)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--neigh", choices=("lammps", "own", "cluster"),
                        help="pair lucy's neigh keyword (default: the deck's)")
    parser.add_argument("--load", help="the load averages seen while the runs ran (uptime)")
    parser.add_argument("--out", default=str(STUDY.results / "sizes.json"))
    args = parser.parse_args()
    scratch = Path(tempfile.mkdtemp(prefix="sizes."))
    deck = scratch / "kappa_timed.in"
    text = with_timer_full((REPO / "inputs" / "kappa.in").read_text())
    if args.neigh:
        text = with_neigh(text, args.neigh)
    deck.write_text(text)
    sizes, temperatures = args.sizes.split(","), args.temperatures.split(",")
    runs = {(size, T): [] for T in temperatures for size in sizes}
    for round_number in range(1, args.rounds + 1):
        for T in temperatures:
            for size in sizes:
                runs[(size, T)].append(run_once(deck, size, T, args.steps, scratch))
        print(f"round {round_number} of {args.rounds} done", flush=True)
    with open("/proc/loadavg") as handle:
        load_after = " ".join(handle.read().split()[:3])
    result = {"unit": "ns per atom and step", "cpu": cpu_model(), "ranks": 1,
              "neigh": args.neigh or "the deck's",
              "load_averages": args.load or f"{load_after} (1, 5, 15 minutes, at the end)",
              "cases": {T: {size: summary(runs[(size, T)]) for size in sizes}
                        for T in temperatures}}
    Path(args.out).write_text(json.dumps(result, indent=1) + "\n")
    print(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
