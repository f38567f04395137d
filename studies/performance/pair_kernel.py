#!/usr/bin/env python3
"""Time one force evaluation of several pair styles on the same frozen 2d Lucy-fluid configuration.

Every style runs `run STEPS` with no integrator: positions never change, so each step is one force
evaluation on an identical configuration and neighbour list (built once). Reported: LAMMPS's Pair
time per step, ns per neighbour pair, and steps/s, medians of REPEAT rounds; within a round the
styles run one after another, so that each ratio to lj/cut compares runs taken side by side under
the same machine load (these machines are noisy: quote the ratios).

  .venv/bin/python studies/performance/pair_kernel.py [--repeat 5] [--out results/performance/pair_kernel.json]
"""

import argparse
import json
import re
import statistics
import subprocess
import tempfile
from pathlib import Path

import numpy as np
from lucy_kappa.study import REPO, Study

STUDY = Study.of(__file__)
H = 3.0


def lucy_table(path, n=2000, rlo=1e-4):
    """pair_style table file of the 2d Lucy kernel, r from rlo to h (r = 0 cannot be tabulated)."""
    r = np.linspace(rlo, H, n)
    c = 5.0 / (np.pi * H * H)
    s = r / H
    e = c * (1 + 3 * s) * (1 - s) ** 3
    f = 12 * c * r * (1 - s) ** 2 / H**2
    lines = ["LUCY", f"N {n} R {rlo} {H}", ""]
    lines += [f"{i + 1} {ri:.12g} {ei:.12g} {fi:.12g}" for i, (ri, ei, fi) in enumerate(zip(r, e, f))]
    Path(path).write_text("\n".join(lines) + "\n")


# pair_style python of LAMMPS 29Sep2021 wants map_coeff, check_units, compute_force, compute_energy
PYTHON_POTENTIAL = '''
import math
H = 3.0
C = 5.0 / (math.pi * H * H)
class LucyPython:
    def __init__(self):
        self.pmap = {}
        self.units = "lj"
    def map_coeff(self, name, ltype):
        self.pmap[ltype] = name
    def check_units(self, units):
        if units != self.units:
            raise Exception("LucyPython is for lj units, not " + units)
    def compute_force(self, rsq, itype, jtype):
        w = 1.0 - math.sqrt(rsq) / H
        return 12.0 * C * w * w / (H * H)
    def compute_energy(self, rsq, itype, jtype):
        s = math.sqrt(rsq) / H
        return C * (1 + 3 * s) * (1 - s) ** 3
'''

STYLES = {
    "lucy": "pair_style lucy 3.0\npair_coeff 1 1",
    "lj/cut": "pair_style lj/cut 3.0\npair_coeff 1 1 1e-12 1.0",
    "table": "pair_style table linear 2000\npair_coeff 1 1 {table} LUCY 3.0",
    "python": "pair_style python 3.0\npair_coeff * * lucy_python.LucyPython LUCY",
}


def run_style(style, data, steps, workdir, skin=0.3):
    deck = f"""
include {REPO}/build/lucyplugin.lmp
units lj
dimension 2
atom_style atomic
read_data {data}
{STYLES[style].format(table=workdir / 'lucy.table')}
neighbor {skin} bin
neigh_modify every 1 delay 0 check yes
thermo_style custom step pe press
thermo {steps}
run {steps}
"""
    (workdir / "in.bench").write_text(deck)
    proc = subprocess.run(["lmp", "-in", "in.bench", "-log", "none"], cwd=workdir, capture_output=True,
                          text=True, env={"PYTHONPATH": str(workdir), "PATH": "/usr/bin:/bin",
                                          "OMP_NUM_THREADS": "1"})
    out = proc.stdout + proc.stderr
    if proc.returncode != 0:
        error = [line for line in out.splitlines() if "ERROR" in line]
        return {"error": error[0] if error else out[-300:]}
    pair = float(re.search(r"^Pair\s*\|\s*([\d.e+-]+)", out, re.M).group(1))
    loop = float(re.search(r"Loop time of ([\d.e+-]+)", out).group(1))
    neighbours = int(re.search(r"Total # of neighbors = (\d+)", out).group(1))
    return {"pair_seconds_per_step": pair / steps, "ns_per_pair": 1e9 * pair / steps / neighbours,
            "steps_per_second": steps / loop, "neighbours": neighbours}


def steps_for(style, atoms):
    """Enough steps for a stable timing: ~2e6 atom-steps, a few for the slow Python style."""
    return max(2, int(2.6e4 / atoms)) if style == "python" else max(200, int(2e6 / atoms))


def lattice_nve_deck(pair, T, extra):
    """An NVE deck of 1296 atoms started on the square lattice at T, with the given pair lines."""
    return f"""
include {REPO}/build/lucyplugin.lmp
units lj
dimension 2
atom_style atomic
lattice sq 1.0 origin 0.5 0.5 0.0
region box block 0 36 0 36 -0.5 0.5
create_box 1 box
create_atoms 1 box
mass 1 1.0
{pair}
velocity all create {T} 4928 loop geom
fix integrate all nve
timestep 0.01
{extra}
"""


def closest_approach(work, T=0.07, steps=50000):
    """Smallest pair distance seen every 10 steps of an NVE run of pair lucy from a lattice at T."""
    deck = lattice_nve_deck("pair_style lucy 3.0\npair_coeff 1 1", T, f"""
compute pairs all pair/local dist
compute closest all reduce min c_pairs
thermo_style custom step c_closest
thermo_modify format float %.6g
thermo 10
run {steps}""")
    (work / "in.closest").write_text(deck)
    out = subprocess.run(["lmp", "-in", "in.closest", "-log", "none"], cwd=work, capture_output=True,
                         text=True, check=True).stdout
    rows = [line.split() for line in out.splitlines()
            if len(line.split()) == 2 and line.split()[0].isdigit()]
    closest = [(int(step), float(d)) for step, d in rows]
    first_below = {str(r): next((step for step, d in closest if d < r), None) for r in (0.1, 0.01, 1e-4)}
    return {"T": T, "steps": steps, "min_distance": min(d for _, d in closest),
            "first_step_below": first_below}


def table_in_dynamics(work, rlo, T=0.07, steps=50000):
    """Run NVE with the tabulated kernel (inner cutoff rlo) from a lattice at T.

    Returns the step LAMMPS reached and its ERROR line (None if the run finished).
    """
    lucy_table(work / "lucy_dyn.table", rlo=rlo)
    deck = lattice_nve_deck(f"pair_style table linear 2000\npair_coeff 1 1 {work / 'lucy_dyn.table'} LUCY 3.0",
                            T, f"thermo 100\nrun {steps}")
    (work / "in.table").write_text(deck)
    proc = subprocess.run(["lmp", "-in", "in.table", "-log", "none"], cwd=work, capture_output=True,
                          text=True)
    out = proc.stdout + proc.stderr
    steps_done = [int(line.split()[0]) for line in out.splitlines()
                  if line.strip() and line.split()[0].isdigit()]
    errors = [line for line in out.splitlines() if "ERROR" in line]
    return {"T": T, "table_inner_cutoff": rlo, "last_thermo_step": max(steps_done, default=0),
            "error": errors[0] if errors else None}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--sizes", default="36x36,144x72",
                        help="boxes LxxLy: 36x36 -> 1296 atoms, 144x72 -> 10368")
    parser.add_argument("--temperatures", default="0.07,0.54")
    parser.add_argument("--styles", default="lucy,lj/cut,table,python")
    parser.add_argument("--skin", type=float, default=0.3, help="neighbour skin")
    parser.add_argument("--dynamics", action=argparse.BooleanOptionalAction, default=True,
                        help="also the closest approach in dynamics and pair_style table's "
                        "abort (default: yes)")
    parser.add_argument("--out", default=str(STUDY.results / "pair_kernel.json"))
    args = parser.parse_args()
    results = []
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        lucy_table(work / "lucy.table")
        (work / "lucy_python.py").write_text(PYTHON_POTENTIAL)
        for size in args.sizes.split(","):
            lx, ly = map(int, size.split("x"))
            atoms = lx * ly
            for T in map(float, args.temperatures.split(",")):
                data = work / f"config_T{T}_{size}.data"
                subprocess.run(["lmp", "-in", str(REPO / "studies" / "performance" / "make_config.in"), "-log", "none",
                                "-screen", "none", "-var", "Lx", str(lx), "-var", "Ly", str(ly),
                                "-var", "T", str(T),
                                "-var", "data", str(data), "-var", "repo", str(REPO)], check=True)
                styles = args.styles.split(",")
                rounds = [{style: run_style(style, data, steps_for(style, atoms), work, args.skin)
                           for style in styles} for _ in range(args.repeat)]
                for style in styles:
                    runs = [r[style] for r in rounds]
                    ok = [r for r in runs if "error" not in r]
                    entry = {"style": style, "atoms": atoms, "T": T, "skin": args.skin,
                             "steps": steps_for(style, atoms), "repeat": args.repeat}
                    if ok:
                        for key in ("pair_seconds_per_step", "ns_per_pair", "steps_per_second"):
                            entry[key] = statistics.median(r[key] for r in ok)
                        entry["neighbours"] = ok[0]["neighbours"]
                        reference = [r["lj/cut"] for r in rounds if "error" not in r.get("lj/cut", {"error": 1})
                                     and "error" not in r[style]]
                        if reference:
                            entry["pair_time_ratio_to_lj_cut"] = statistics.median(
                                r[style]["pair_seconds_per_step"] / r["lj/cut"]["pair_seconds_per_step"]
                                for r in rounds if "error" not in r[style] and "error" not in r["lj/cut"])
                    else:
                        entry["error"] = runs[0]["error"]
                    results.append(entry)
                    print(json.dumps(entry), flush=True)
        dynamics = None
        if args.dynamics:
            dynamics = {"lucy_closest_approach": closest_approach(work),
                        "table": [table_in_dynamics(work, rlo) for rlo in (0.1, 0.01, 1e-4)]}
            print(json.dumps(dynamics), flush=True)
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps({"styles": results, "dynamics": dynamics}, indent=1) + "\n")


if __name__ == "__main__":
    main()
