#!/usr/bin/env python3
"""pair lucy's 3d one-type kernels against the scalar loop, in a 3d Lucy fluid; CPU time.

  .venv/bin/python studies/performance/kernel3d.py [--rounds 3] [--steps 3000]
      [--plugin build/lucyplugin.lmp] [--out results/performance/kernel3d.json]
      [--sample-every N] [--baseline PLUGIN --baseline-commit COMMIT] [--states STATE ...]
  .venv/bin/python studies/performance/kernel3d.py --table-from results/performance/kernel3d.json

The Markdown table docs/performance.md includes is written beside the JSON file (the same
name, .md); --table-from writes it again from a JSON file without measuring.

A 3d Lucy fluid (one atom type, 16^3 atoms on `lattice sc 1.0`, density 1, T = 0.07, dt =
0.01, skin 0.3, NVE) at h = 1.5, 2.2 and 3.2 (n h^3 about 3, 10 and 30; 4 pi n h^3 / 3 about 14,
45 and 137 neighbours within h), one rank, lmp at nice 5: 500 steps from the lattice, then
`timer full` and STEPS timed steps (thermo every 1000: a handful of steps with energy and
virial), each of these ways:

  scalar   neigh lammps, the box declared with 2 atom types (all atoms of type 1): the general
           path, the scalar loop every 3d system ran before the 3d kernels (issue 38)
  list     neigh lammps, one type: the list kernel LUCY_SIMD allows on LAMMPS's half list
  own      neigh own: the same kernel on the style's own half list
  cluster  neigh cluster (what runs is the log's `pair lucy: 3d one-type kernel ...`)

and, for the per-pair cost of the 2d kernels in the same conditions, a 2d fluid of 64^2 atoms
(`lattice sq 1.0`, h = 3, the same T, dt and skin) with neigh own and neigh cluster.

--sample-every N: every deck samples as the Green-Kubo deck (inputs/fluid.in) does, compute
heat/flux of ke/atom, pe/atom and stress/atom with the pressure, averaged by fix ave/time
every N steps: every Nth step needs the per-atom and global energy and virial.
--baseline PLUGIN: the 3d states also run `list` and `own` with that plugin (the ways
`list baseline`, `own baseline`; --baseline-commit names its sources in the result), in the
same rounds.  --states: only these states.

Each round runs every case one after another, the order of the ways alternating from round to
round.  The machine is shared, so the figures are CPU time: the Pair section of LAMMPS's
timing breakdown times its %CPU (timing.parse_cpu_breakdown), in ns per atom and step, and
per pair within h (half the mean coordination number within h, compute coord/atom at the end
of the list way's run; the half list with its skin holds more, `Ave neighs/atom`), and Pair
plus Neigh (LAMMPS's list build counts in Neigh, the own and cluster lists' in Pair); medians
over rounds with [min, max], and per round the ratios of Pair time to the scalar loop's.
"""

import argparse
import json
import os
import re
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

from lucy_kappa.study import REPO, Study
from timing import cpu_model, ns_per_atom_step, parse_cpu_breakdown

STUDY = Study.of(__file__)
# state: dimension, h, atoms per side
STATES = {"3d h 1.5": (3, 1.5, 16), "3d h 2.2": (3, 2.2, 16), "3d h 3.2": (3, 3.2, 16),
          "2d h 3.0": (2, 3.0, 64)}
WAYS = {3: {"scalar": ("lammps", 2), "list": ("lammps", 1), "own": ("own", 1),
            "cluster": ("cluster", 1)},
        2: {"own": ("own", 1), "cluster": ("cluster", 1)}}
COUNTED = {3: "list", 2: "own"}    # the way whose run ends with the count of pairs within h

DECK = """include {plugin}
units lj
dimension {dim}
atom_style atomic
boundary p p p
lattice {lattice} 1.0
region box block 0 {side} 0 {side} {zrange}
create_box {ntypes} box
create_atoms 1 box
mass * 1.0
pair_style lucy {h} neigh {neigh}
pair_coeff * *
velocity all create 0.07 4928459 loop geom dist gaussian
neighbor 0.3 bin
neigh_modify every 1 delay 0 check yes
timestep 0.01
fix nve all nve
{sample}thermo 1000
thermo_style custom step temp pe etotal press
run 500
timer full
run {steps}
{count}"""

SAMPLE = """compute ke all ke/atom
compute pe all pe/atom
compute stress all stress/atom NULL virial
compute flux all heat/flux ke pe stress
compute press all pressure thermo_temp
fix sample all ave/time {every} 1 {every} c_flux[1] c_flux[2] c_flux[3] c_press[4] c_press[5] &
    c_press[6]
"""
BASELINE = " baseline"    # the suffix of a way run with the --baseline plugin

COUNT = """print "end of the timed run"
compute coord all coord/atom cutoff {h}
compute coordavg all reduce ave c_coord
thermo_style custom step c_coordavg
run 0
print "coordination within h: $(c_coordavg:%.6f)"
"""


def ways_of(dim, baseline):
    """The ways of a state of this dimension: WAYS, and with a baseline plugin its 3d list
    and own ways again with it."""
    ways = dict(WAYS[dim])
    if baseline and dim == 3:
        ways.update({way + BASELINE: WAYS[dim][way] for way in ("list", "own")})
    return ways


def deck(plugin, state, way, steps, sample_every):
    dim, h, side = STATES[state]
    neigh, ntypes = ways_of(dim, True)[way]
    return DECK.format(plugin=plugin, dim=dim, lattice="sc" if dim == 3 else "sq", side=side,
                       zrange=f"0 {side}" if dim == 3 else "-0.5 0.5", ntypes=ntypes, h=h,
                       neigh=neigh, steps=steps,
                       sample=SAMPLE.format(every=sample_every) if sample_every else "",
                       count=COUNT.format(h=h) if way == COUNTED[dim] else "")


def run_one(text, scratch):
    path = Path(tempfile.mkdtemp(dir=scratch, prefix="run.")) / "in.lucy"
    path.write_text(text)
    out = subprocess.run(["nice", "-n", "5", "lmp", "-in", str(path), "-log", "none"],
                         cwd=path.parent, capture_output=True, text=True, check=True).stdout
    figures = parse_cpu_breakdown(out.split("end of the timed run")[0])
    # (the general path, with two atom types declared, prints no kernel line)
    kernel = re.findall(r"pair lucy: (\dd one-type kernel \S+)", out)
    figures["kernel"] = kernel[-1] if kernel else "general path"
    neighs = re.findall(r"Ave neighs/atom = ([\d.e+-]+)", out)
    figures["ave_neighs"] = float(neighs[0]) if neighs else None
    coordination = re.findall(r"coordination within h: ([\d.]+)", out)
    figures["coordination"] = float(coordination[-1]) if coordination else None
    return figures


def spread(values, digits=3):
    return {"median": round(statistics.median(values), digits),
            "min": round(min(values), digits), "max": round(max(values), digits)}


def table(result):
    """The Markdown table of a result: per state and way, medians over the rounds."""
    rows = ["| state | neighbours within h | way | kernel | Pair ns / atom-step | "
            "Pair + Neigh ns / atom-step | Pair ns / pair within h | Pair / scalar |",
            "|---|---|---|---|---|---|---|---|"]
    for state, case in result["cases"].items():
        for way, entry in case["ways"].items():
            ratio = entry.get("ratio_to_scalar")
            rows.append(
                f"| {state} | {case['neighbours_within_h']} | {way} | "
                f"{', '.join(k.split()[-1] if 'kernel' in k else k for k in entry['kernel'])} | "
                f"{entry['ns_per_atom_step']['median']} | "
                f"{entry['ns_per_atom_step_pair_and_neigh']['median']} | "
                f"{entry['ns_per_pair']['median']} | "
                f"{ratio['median'] if ratio else ''} |")
    return "\n".join(rows) + "\n"


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--steps", type=int, default=3000)
    parser.add_argument("--plugin", default=str(REPO / "build" / "lucyplugin.lmp"))
    parser.add_argument("--out", default=str(STUDY.results / "kernel3d.json"))
    parser.add_argument("--sample-every", type=int, default=0, metavar="N",
                        help="sample heat/flux, pe/atom, stress/atom and pressure every N steps")
    parser.add_argument("--baseline", metavar="PLUGIN",
                        help="also run the 3d list and own ways with this plugin")
    parser.add_argument("--baseline-commit", default="",
                        help="the commit the baseline plugin was built from (for the result)")
    parser.add_argument("--states", nargs="+", choices=list(STATES), default=list(STATES))
    parser.add_argument("--table-from", type=Path, metavar="JSON",
                        help="write the table of this result file, measure nothing")
    args = parser.parse_args()
    if args.table_from:
        args.table_from.with_suffix(".md").write_text(
            table(json.loads(args.table_from.read_text())))
        return
    # the commit of the sources the plugin was built from (read first: the checkout may move on)
    commit = subprocess.run(["git", "-C", str(REPO), "rev-parse", "--short", "HEAD"],
                            capture_output=True, text=True).stdout.strip()
    runs = {state: {way: [] for way in ways_of(STATES[state][0], args.baseline)}
            for state in args.states}
    loads = []
    with tempfile.TemporaryDirectory(prefix="kernel3d.") as scratch:
        for rnd in range(args.rounds):
            for state in args.states:
                ways = list(runs[state])
                for way in ways if rnd % 2 == 0 else ways[::-1]:
                    loads.append(os.getloadavg()[0])
                    plugin = args.baseline if way.endswith(BASELINE) else args.plugin
                    runs[state][way].append(run_one(
                        deck(plugin, state, way, args.steps, args.sample_every), scratch))
                    print(f"round {rnd + 1} {state} {way}: Pair "
                          f"{ns_per_atom_step(runs[state][way][-1], 'Pair_cpu'):.1f} ns CPU "
                          f"per atom-step ({runs[state][way][-1]['kernel']})", flush=True)
    kernel_release = subprocess.run(["uname", "-r"], capture_output=True, text=True).stdout.strip()
    result = {
        "unit": "ns of Pair CPU time (timer full's seconds times %CPU) per atom and step, "
                "and per pair within h",
        "cpu": cpu_model(),
        "kernel_release": kernel_release,
        "commit": commit,
        "date": time.strftime("%Y-%m-%d"),
        "rounds": args.rounds,
        "timed_steps": args.steps,
        "sample_every": args.sample_every or None,
        "baseline_commit": (args.baseline_commit or None) if args.baseline else None,
        "load_average_1min": spread(loads, 2),
        "cases": {},
    }
    for state in args.states:
        dim, h, side = STATES[state]
        counted = runs[state][COUNTED[dim]]
        coordination = statistics.median(f["coordination"] for f in counted)
        case = {"dimension": dim, "h": h, "atoms": side ** dim,
                "neighbours_within_h": round(coordination, 1), "ways": {}}
        if WAYS[dim][COUNTED[dim]][0] == "lammps":
            case["half_list_neighbours"] = round(
                statistics.median(f["ave_neighs"] for f in counted), 1)
        for way, rounds in runs[state].items():
            per_atom = [ns_per_atom_step(f, "Pair_cpu") for f in rounds]
            entry = {"kernel": sorted({f["kernel"] for f in rounds}),
                     "ns_per_atom_step": spread(per_atom, 1),
                     # LAMMPS's list build counts in Neigh, the own and cluster lists' in Pair
                     "ns_per_atom_step_pair_and_neigh": spread(
                         [ns_per_atom_step(f, "Pair_cpu") + ns_per_atom_step(f, "Neigh_cpu")
                          for f in rounds], 1),
                     "ns_per_pair": spread([t / (0.5 * coordination) for t in per_atom], 2)}
            if "scalar" in runs[state]:
                entry["ratio_to_scalar"] = spread(
                    [ns_per_atom_step(f, "Pair_cpu") / ns_per_atom_step(s, "Pair_cpu")
                     for f, s in zip(rounds, runs[state]["scalar"])], 2)
            case["ways"][way] = entry
        result["cases"][state] = case
    Path(args.out).write_text(json.dumps(result, indent=1) + "\n")
    Path(args.out).with_suffix(".md").write_text(table(result))
    print(json.dumps({s: {w: (e["ns_per_atom_step"]["median"], e["ns_per_pair"]["median"])
                          for w, e in c["ways"].items()} for s, c in result["cases"].items()},
                     indent=1))


if __name__ == "__main__":
    main()
