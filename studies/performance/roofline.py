#!/usr/bin/env python3
"""The floor of pair lucy's kernel on this CPU: its operations and bytes per listed pair against
the core's measured peaks.

  .venv/bin/python studies/performance/roofline.py [--rounds 3] [--sizes results/performance/sizes.json]
      [--out results/performance/roofline.json]

roofline_probe.c (compiled here with the system's cc, -O2) measures one core's AVX2 fused
multiply-add rate, its AVX2 square-root rate, and the read bandwidth of arrays that fit L1,
L2, L3 and memory (median of ROUNDS runs; both cores should be free).  The kernel's work per
listed pair is counted from its source (src/lucy_kernel_2d_generic.cpp, list_forces_2d: a
gather of separations, an arithmetic loop on contiguous buffers, a scatter; the AVX2 kernel
is the same loops compiled for AVX2 and FMA): PAIR_FLOPS, one square root, and PAIR_BYTES
loaded or stored through L1.  Each resource gives a time per listed pair; the largest is
the floor.  The listed pairs per atom, pi (h + skin)^2 / 2 at density 1, use the decks'
automatic skins; the measured Pair time per atom and step comes from sizes.py's runs
(CPU time, 4(18x18), one rank), so that both were measured on the same machine.
"""

import argparse
import json
import math
import statistics
import subprocess
import tempfile
from pathlib import Path

from lucy_kappa import params
from lucy_kappa.study import Study
from timing import cpu_model

STUDY = Study.of(__file__)
PROBE = STUDY.folder / "roofline_probe.c"
# list_forces_2d per listed pair: gather 2 subtractions; arithmetic r^2 (a multiply and an
# FMA), 1 - r / h (an FMA), w * w, fcoeff * w^2, the two components (2 multiplies); scatter
# 2 additions into atom i and 2 subtractions from atom j (an FMA counts 2)
PAIR_FLOPS = 2 + (1 + 2) + 2 + 1 + 1 + 2 + 4
PAIR_SQRTS = 1
# bytes per listed pair through L1: gather j (4), x_j and y_j (16), buffers stored (16);
# arithmetic buffers loaded and stored (32); scatter buffers (16), j (4), f_j loaded and
# stored (32)
PAIR_BYTES = (4 + 16 + 16) + 32 + (16 + 4 + 32)
# the interacting pairs per atom of a half list, pi h^2 / 2 at density 1 (h = 3)
H = 3.0
DECK_TEMPERATURES = ("0.07", "0.54")


def probe_once(binary):
    """The probe's figures: name -> value (fma GFLOP/s, sqrt per ns, read_<size> GB/s)."""
    lines = subprocess.run([binary], capture_output=True, text=True, check=True).stdout
    return {name: float(value) for name, value, _ in (line.split(maxsplit=2) for line in lines.splitlines())}


def deck_skin(T):
    """The default deck's automatic neighbour skin at T (KappaParams.derived)."""
    return params.KappaParams.from_mapping(dict(params.KappaParams.defaults(), T=T)).derived.skin


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--sizes", default=str(STUDY.results / "sizes.json"))
    parser.add_argument("--out", default=str(STUDY.results / "roofline.json"))
    args = parser.parse_args()
    binary = Path(tempfile.mkdtemp(prefix="roofline.")) / "probe"
    subprocess.run(["cc", "-O2", "-o", str(binary), str(PROBE)], check=True)
    rounds = [probe_once(binary) for _ in range(args.rounds)]
    peaks = {name: round(statistics.median(r[name] for r in rounds), 3) for name in rounds[0]}
    per_pair_ns = {"flops": PAIR_FLOPS / peaks["fma"], "sqrt": PAIR_SQRTS / peaks["sqrt"],
                   "L1 bytes": PAIR_BYTES / peaks["read_16KiB"]}
    floor_ns = max(per_pair_ns.values())
    sizes = json.loads(Path(args.sizes).read_text())
    decks = {}
    for T in DECK_TEMPERATURES:
        skin = deck_skin(T)
        listed = params.neighbours_per_atom(H, skin)
        measured = sizes["cases"][T]["18x18"]["ns_per_atom_step"]["Pair_cpu"]
        decks[T] = {"skin": skin, "listed_pairs_per_atom": round(listed, 1),
                    "interacting_pairs_per_atom": round(math.pi * H * H / 2, 1),
                    "floor_ns_per_atom_step": round(listed * floor_ns, 1),
                    "measured_pair_ns_per_atom_step": measured,
                    "measured_ns_per_listed_pair": round(measured / listed, 2),
                    "measured_over_floor": round(measured / (listed * floor_ns), 1)}
    result = {"cpu": cpu_model(), "rounds": args.rounds,
              "peaks": {"fma_gflops": peaks["fma"], "sqrt_per_ns": peaks["sqrt"],
                        **{f"read_gb_per_s_{name[5:]}": value for name, value in peaks.items()
                           if name.startswith("read_")}},
              "per_listed_pair": {"flops": PAIR_FLOPS, "sqrts": PAIR_SQRTS, "l1_bytes": PAIR_BYTES,
                                  "ns": {name: round(value, 3)
                                         for name, value in per_pair_ns.items()},
                                  "floor_ns": round(floor_ns, 3),
                                  "bound_by": max(per_pair_ns, key=per_pair_ns.get)},
              "kernel": sizes["cases"][DECK_TEMPERATURES[0]]["18x18"]["kernel"],
              "decks": decks}
    Path(args.out).write_text(json.dumps(result, indent=1) + "\n")
    print(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
