#!/usr/bin/env python3
"""How many atom pairs a cluster kernel evaluates per atom with j-clusters of 4 (neigh
cluster's 4 x 4) and of 2 (GROMACS's 4 x 2), at the default decks' pruned reach.

  .venv/bin/python studies/performance/cluster_geometry.py [--side 48] [--seeds 3]
      [--out results/performance/cluster_geometry.json]

Uniform random atoms at density 1 (roofline.cluster_pairs_per_atom, which cuts them as
src/lucy_cluster_list.cpp does); the reach is h + skin / 4 with each deck's automatic skin.
Geometry only: no kernel runs, so the count says what fewer evaluations could give before a
4 x 2 kernel's own costs (two rotations per cluster pair, j-forces of 2 atoms from 4 lanes).
"""

import argparse
import json
import math
import statistics

from roofline import DECK_TEMPERATURES, H, PRUNED_SKINS, STUDY, cluster_pairs_per_atom, deck_skin


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--side", type=float, default=48.0, help="box side (density 1)")
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--out", default=str(STUDY.results / "cluster_geometry.json"))
    args = parser.parse_args()
    cases = {}
    for T in DECK_TEMPERATURES:
        reach = H + PRUNED_SKINS * deck_skin(T)
        counts = {f"4x{j}": statistics.mean(cluster_pairs_per_atom(reach, args.side, seed, j)
                                            for seed in range(args.seeds))
                  for j in (4, 2)}
        cases[T] = {"reach": round(reach, 4),
                    "computed_pairs_per_atom": {k: round(v, 2) for k, v in counts.items()},
                    "4x2_over_4x4": round(counts["4x2"] / counts["4x4"], 3),
                    "interacting_pairs_per_atom": round(math.pi * H * H / 2, 2)}
        print(T, cases[T])
    with open(args.out, "w") as out:
        json.dump({"side": args.side, "seeds": args.seeds, "cases": cases}, out, indent=1)
        out.write("\n")


if __name__ == "__main__":
    main()
