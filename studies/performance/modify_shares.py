#!/usr/bin/env python3
"""Each fix's share of Modify in the default kappa deck, and the deck before/after a change.

  .venv/bin/python studies/performance/modify_shares.py run BASE=CHECKOUT NEW=CHECKOUT
      [--rounds 5] [--list runs.txt]
  .venv/bin/python studies/performance/modify_shares.py summarise runs.txt [more.txt ...]
      [--out results/performance/modify_shares.json]

`run` writes scratch copies of inputs/kappa.in (to a temporary folder: the measurement only)
with `timer full` before the run and one group of commands removed each: no_nve (fix nve),
no_tstat (both temp/rescale and their fix_modify), no_walls (the four reflect/internal),
no_sampling (flux_blocks, profile_blocks and the computes they sample), no_energy
(energy_blocks), no_halt (both fix halt and fix python/invoke); `full` keeps them all.  In
every round it runs, one after another at T = 0.07 (equil 100, run 500: 30 000 steps) and
T = 0.54 (equil 50, run 250: 30 000 steps), one rank, lmp at nice 5: BASE full, NEW full,
BASE no_walls, NEW no_walls, then every other variant on BASE (the variants remove LAMMPS's
own fixes, the same code in both checkouts).  Each line of the list names round, T, case
and run folder.  `summarise` reads the screen outputs and writes, per T and case, the
medians over rounds of the sections of LAMMPS's timing breakdown in ns per atom and step:
wall seconds and, from timer full's %CPU column, CPU seconds (the machine is shared: CPU
time is the less noisy of the two); the share of each removed group (full minus variant,
medians of per-round differences) and the per-round ratios NEW / BASE of Modify and loop.
"""

import argparse
import collections
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

SECTIONS = ("Pair", "Neigh", "Comm", "Output", "Modify", "Other")
TEMPERATURES = {"0.07": (100, 500), "0.54": (50, 250)}
VARIANTS = ("no_nve", "no_tstat", "no_walls", "no_sampling", "no_energy", "no_halt")


def drop(text, patterns):
    return "\n".join(line for line in text.split("\n")
                     if not any(re.search(p, line) for p in patterns))


def variants(deck):
    """The scratch decks: name -> text."""
    v = {"full": deck}
    v["no_nve"] = deck.replace('"fix nve all nve" &\n', "")
    t = deck.replace('"fix tstat_cold cold temp/rescale 1 ${lk_Tcold} ${lk_Tcold} 0.0 1.0" &\n', "")
    t = t.replace('"fix tstat_hot  hot  temp/rescale 1 ${lk_Thot} ${lk_Thot} 0.0 1.0" &\n', "")
    t = drop(t, [r"^fix_modify\s+tstat"])
    t = t.replace("v_etotal f_tstat_cold f_tstat_hot &", "v_etotal &")
    v["no_tstat"] = t.replace("f_tstat_cold f_tstat_hot\n", "\n")
    w = drop(deck, [r"^fix\s+wall_"])
    v["no_walls"] = w.replace("                f_wall_cold f_wall_newt1 f_wall_hot f_wall_newt2 &\n", "")
    s = re.sub(r"fix             flux_blocks.*?flux\.\$\{lk_start\}\.dat\n", "", deck, flags=re.S)
    s = re.sub(r"fix             profile_blocks.*?profile\.\$\{lk_start\}\.dat\n", "", s, flags=re.S)
    v["no_sampling"] = drop(s, [r"^compute\s+(ke_atom|pe_atom|stress_atom|flux_newt|jke_newt|xbins)",
                                r"^variable\s+(jx_kinetic|tkin)"])
    v["no_energy"] = re.sub(r"fix             energy_blocks.*?energy\.\$\{lk_start\}\.dat\n", "",
                            deck, flags=re.S)
    h = drop(deck, [r"^fix\s+halt_on_stop"])
    h = h.replace('  "fix checkpoint all python/invoke ${lk_restartsteps} end_of_step lk_checkpoint" &\n', "")
    v["no_halt"] = h.replace('  "fix halt_on_failed_write all halt ${lk_restartsteps} diskfree < 0.0 '
                             'path ${lk_go_on} error soft message no"', '  "print nohalt"')
    for name, text in v.items():
        if name != "full":
            assert text != deck, name
    return {name: text.replace("\nrun             ${lk_nsteps} upto",
                               "\ntimer           full\nrun             ${lk_nsteps} upto")
            for name, text in v.items()}


def run_one(decks, name, T, checkout, scratch):
    equil, run = TEMPERATURES[T]
    folder = Path(tempfile.mkdtemp(dir=scratch, prefix="run."))
    env = dict(os.environ, PYTHONPATH=str(Path(checkout) / "analysis"))
    with open(folder / "screen", "w") as screen:
        subprocess.run(["nice", "-n", "5", "lmp", "-in", str(decks / f"kappa_{name}.in"),
                        "-var", "repo", str(checkout), "-var", "T", T, "-var", "equil", str(equil),
                        "-var", "run", str(run), "-var", "out", str(folder / "out"),
                        "-log", str(folder / "log.lammps")],
                       cwd=checkout, env=env, stdout=screen, stderr=subprocess.STDOUT)
    return folder


def parse(folder):
    """Timing breakdown of a run's screen output, seconds (wall and CPU) per section."""
    text = (Path(folder) / "screen").read_text()
    loop = re.findall(r"Loop time of ([\d.e+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms", text)
    if not loop or "MPI task timing breakdown" not in text:
        return None
    seconds, _, steps, atoms = loop[-1]
    table = text[text.rindex("MPI task timing breakdown"):]
    out = {"loop": float(seconds), "steps": int(steps), "atoms": int(atoms)}
    for section in SECTIONS:
        cols = [c.strip() for c in re.search(rf"^{section}\s*\|(.*)$", table, re.M).group(1).split("|")]
        out[section] = float(cols[1])
        out[section + "_cpu"] = float(cols[1]) * float(cols[4]) / 100 if cols[4] else float(cols[1])
    out["loop_cpu"] = sum(out[s + "_cpu"] for s in SECTIONS)
    kernel = re.search(r"pair lucy: (2d one-type kernel \S+)", text)
    out["kernel"] = kernel.group(1) if kernel else None
    return out


def ns(run, key):
    return run[key] / run["steps"] / run["atoms"] * 1e9


def summarise(lists, out_path, load):
    runs = collections.defaultdict(dict)    # (T, case) -> round -> figures
    failed = []
    for name in lists:
        for line in Path(name).read_text().split("\n"):
            if not line.strip():
                continue
            rnd, T, case, folder = line.split()
            figures = parse(folder)
            if figures is None:
                failed.append(line)
                continue
            runs[(T, case)][(name, rnd)] = figures
    keys = [s for s in SECTIONS] + [s + "_cpu" for s in SECTIONS] + ["loop", "loop_cpu"]
    cpu = re.search(r"^Model name:\s*(.*)$", subprocess.run(["lscpu"], capture_output=True,
                                                           text=True).stdout, re.M)
    result = {"unit": "ns per atom and step", "cpu": cpu.group(1) if cpu else None,
              "load_averages_during_runs": load, "lists": list(lists), "failed_runs": failed,
              "kernels": sorted({f["kernel"] for r in runs.values() for f in r.values() if f["kernel"]}),
              "cases": {}, "shares": {}, "ratios": {}}
    for (T, case), rounds in sorted(runs.items()):
        result["cases"].setdefault(T, {})[case] = dict(
            rounds=len(rounds),
            **{k: round(statistics.median(ns(f, k) for f in rounds.values()), 1) for k in keys})
    for T in TEMPERATURES:
        for base in ("full", "base_full", "modify_full"):
            for variant, rounds in runs.items():
                if variant[0] != T or (T, base) not in runs:
                    continue
                prefix = base[: -len("full")]
                if not variant[1].startswith(prefix) or variant[1] == base:
                    continue
                if variant[1][len(prefix):] not in VARIANTS:
                    continue
                common = [r for r in rounds if r in runs[(T, base)]]
                if not common:
                    continue
                diffs = {k: [ns(runs[(T, base)][r], k) - ns(rounds[r], k) for r in common]
                         for k in ("Modify", "Modify_cpu")}
                result["shares"].setdefault(T, {})[variant[1]] = dict(
                    rounds=len(common), **{k: round(statistics.median(d), 1) for k, d in diffs.items()})
        if (T, "base_full") in runs and (T, "modify_full") in runs:
            a, b = runs[(T, "modify_full")], runs[(T, "base_full")]
            common = sorted(r for r in a if r in b)
            ratios = {k: [ns(a[r], k) / ns(b[r], k) for r in common]
                      for k in ("Modify", "Modify_cpu", "loop", "loop_cpu")}
            result["ratios"][T] = dict(
                pairs=len(common),
                **{k: dict(median=round(statistics.median(v), 3), min=round(min(v), 3),
                           max=round(max(v), 3)) for k, v in ratios.items()})
    Path(out_path).write_text(json.dumps(result, indent=1) + "\n")
    print(json.dumps(result, indent=1))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run")
    r.add_argument("checkouts", nargs=2, metavar="NAME=CHECKOUT")
    r.add_argument("--rounds", type=int, default=5)
    r.add_argument("--list", default="modify_shares_runs.txt")
    s = sub.add_parser("summarise")
    s.add_argument("lists", nargs="+")
    s.add_argument("--out", default="results/performance/modify_shares.json")
    s.add_argument("--load", default=None, help="the load averages seen while the runs ran (uptime)")
    args = parser.parse_args()
    if args.command == "summarise":
        return summarise(args.lists, args.out, args.load)
    (base, base_dir), (new, new_dir) = (c.split("=", 1) for c in args.checkouts)
    scratch = Path(tempfile.mkdtemp(prefix="modify_shares."))
    decks = variants((Path(base_dir) / "inputs/kappa.in").read_text())
    for name, text in decks.items():
        (scratch / f"kappa_{name}.in").write_text(text)
    with open(args.list, "a") as listing:
        for rnd in range(1, args.rounds + 1):
            for T in TEMPERATURES:
                order = [(f"{base}_full", "full", base_dir), (f"{new}_full", "full", new_dir),
                         (f"{base}_no_walls", "no_walls", base_dir),
                         (f"{new}_no_walls", "no_walls", new_dir)]
                order += [(f"{base}_{v}", v, base_dir) for v in VARIANTS if v != "no_walls"]
                for case, variant, checkout in order:
                    folder = run_one(scratch, variant, T, checkout, scratch)
                    listing.write(f"{rnd} {T} {case} {folder}\n")
                    listing.flush()
            print(f"round {rnd} of {args.rounds} done", flush=True)


if __name__ == "__main__":
    sys.exit(main())
