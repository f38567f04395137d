#!/usr/bin/env python3
"""The floor of pair lucy's two 2d kernels on this CPU: their operations and bytes per computed pair
against the core's measured peaks.

  .venv/bin/python studies/performance/roofline.py [--rounds 3] [--sizes results/performance/sizes.json]
      [--sizes-own results/performance/sizes_own.json] [--out results/performance/roofline.json]

roofline_probe.c (compiled here with the system's cc, -O2) measures one core's AVX2 fused
multiply-add rate, its AVX2 square-root rate, and the read bandwidth of arrays that fit L1,
L2, L3 and memory (median of ROUNDS runs; both cores should be free).  The work per computed
pair of each kernel is counted from its source (KERNELS): the list kernel of neigh own (a
gather of separations, an arithmetic loop on contiguous buffers, a scatter) and the 4 x 4
cluster kernel of neigh cluster (registers, no gathers).  Each resource gives a time per
pair, the largest is the floor.  Pairs per atom: the half list's pi (h + skin)^2 / 2 at
density 1 with the decks' automatic skins, and for the cluster kernel 16 per cluster pair
of its pruned list (cluster_pairs_per_atom, on uniform random atoms).  The measured Pair
time per atom and step comes from sizes.py's runs of 4(18x18) on one rank (CPU time): the
default deck (neigh cluster) and its --neigh own runs, so that peaks and kernels were
measured on the same machine.
"""

import argparse
import json
import math
import statistics
import subprocess
import tempfile
from pathlib import Path

import numpy as np
from lucy_kappa import params
from lucy_kappa.study import Study
from timing import cpu_model

STUDY = Study.of(__file__)
PROBE = STUDY.folder / "roofline_probe.c"
# the work per computed pair of each kernel, counted from its source (an FMA counts 2 flops):
# flops, square roots and bytes loaded or stored through L1
KERNELS = {
    # neigh own, src/lucy_kernel_generic.cpp list_forces_2d, per listed pair: gather 2
    # subtractions, j (4 bytes), x_j and y_j (16), buffers stored (16); arithmetic r^2 (a
    # multiply and an FMA), 1 - r / h (an FMA), w * w, fcoeff * w^2, the two components,
    # buffers loaded and stored (32); scatter 2 additions into atom i and 2 subtractions from
    # atom j, buffers (16), j (4), f_j loaded and stored (32)
    "list": {"flops": 2 + (1 + 2) + 2 + 1 + 1 + 2 + 4, "sqrts": 1,
             "l1_bytes": (4 + 16 + 16) + 32 + (16 + 4 + 32)},
    # neigh cluster, src/lucy_kernel_cluster.cpp, per atom pair of a 4 x 4 cluster pair:
    # the arithmetic above in registers, the sums into the i- and j-clusters (3 + 1 of 16
    # lanes' additions per component); per cluster pair j's x and y (64 bytes), its index and
    # mask (6), the four lane masks (128), j's forces loaded and stored (128)
    "cluster": {"flops": 2 + (1 + 2) + 2 + 1 + 1 + 2 + 4, "sqrts": 1,
                "l1_bytes": (64 + 6 + 128 + 128) / 16},
}
# the cluster kernel's atoms per cluster, and the distance of its pruned list beyond h in
# skins (src/lucy_cluster_list.h)
CLUSTER_SIZE = 4
COLUMN_WIDTH = 1.4  # src/lucy_cluster_list.cpp: columns this many times a square cluster's side
PRUNED_SKINS = 0.25
H = 3.0
DECK_TEMPERATURES = ("0.07", "0.54")


def probe_once(binary):
    """The probe's figures: name -> value (fma GFLOP/s, sqrt per ns, read_<size> GB/s)."""
    lines = subprocess.run([binary], capture_output=True, text=True, check=True).stdout
    return {name: float(value) for name, value, _ in (line.split(maxsplit=2) for line in lines.splitlines())}


def deck_skin(T):
    """The default deck's automatic neighbour skin at T (KappaParams.derived)."""
    return params.KappaParams.from_mapping(dict(params.KappaParams.defaults(), T=T)).derived.skin


def cluster_pairs_per_atom(reach, side=36.0, seed=0, j_size=CLUSTER_SIZE):
    """Atom pairs per atom that a cluster kernel computes (CLUSTER_SIZE x j_size per cluster
    pair) at density 1: uniform random atoms in a periodic side x side box, cut as
    src/lucy_cluster_list.cpp cuts them (columns along x COLUMN_WIDTH times as wide as a
    square of CLUSTER_SIZE atoms, sorted by y, i-clusters of CLUSTER_SIZE and j-clusters of
    j_size consecutive atoms of a column), each pair of an i-cluster and a j-cluster whose
    bounding boxes lie within reach, every atom pair once (j_size = CLUSTER_SIZE: the
    kernel of neigh cluster)."""
    rng = np.random.default_rng(seed)
    atoms = int(round(side * side))
    xy = rng.uniform(0.0, side, (atoms, 2))
    columns = int(round(side / (COLUMN_WIDTH * math.sqrt(CLUSTER_SIZE))))
    column = np.minimum((xy[:, 0] * columns / side).astype(int), columns - 1)

    def boxes(size):
        """Bounding boxes of the clusters of size atoms, and the i-cluster each lies in."""
        low, high, parent = [], [], []
        first_i = 0
        for c in range(columns):
            inside = xy[column == c]
            inside = inside[np.argsort(inside[:, 1])]
            for k in range(0, len(inside), size):
                low.append(inside[k:k + size].min(axis=0))
                high.append(inside[k:k + size].max(axis=0))
                parent.append(first_i + k // CLUSTER_SIZE)
            first_i += -(-len(inside) // CLUSTER_SIZE)
        return np.array(low), np.array(high), np.array(parent)

    (ilow, ihigh, _), (jlow, jhigh, jparent) = boxes(CLUSTER_SIZE), boxes(j_size)
    gap2 = np.zeros((len(ilow), len(jlow)))
    for d in range(2):
        gap = np.full(gap2.shape, np.inf)
        for image in (-side, 0.0, side):  # the nearest image of each box
            apart = np.maximum(ilow[:, None, d] - jhigh[None, :, d] - image,
                               jlow[None, :, d] + image - ihigh[:, None, d])
            gap = np.minimum(gap, np.maximum(apart, 0.0))
        gap2 += gap * gap
    # each atom pair once: an i-cluster against the j-clusters inside it counted whole (the
    # kernel evaluates all their lanes), against the others half (each pair in one direction)
    within = np.sqrt(gap2) < reach
    own = within & (jparent[None, :] == np.arange(len(ilow))[:, None])
    pairs = 0.5 * (within.sum() - own.sum()) + own.sum()
    return CLUSTER_SIZE * j_size * pairs / atoms


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--sizes", default=str(STUDY.results / "sizes.json"),
                        help="sizes.py's runs of the default deck (neigh cluster)")
    parser.add_argument("--sizes-own", default=str(STUDY.results / "sizes_own.json"),
                        help="sizes.py's runs with --neigh own (the list kernel)")
    parser.add_argument("--out", default=str(STUDY.results / "roofline.json"))
    args = parser.parse_args()
    binary = Path(tempfile.mkdtemp(prefix="roofline.")) / "probe"
    subprocess.run(["cc", "-O2", "-o", str(binary), str(PROBE)], check=True)
    rounds = [probe_once(binary) for _ in range(args.rounds)]
    peaks = {name: round(statistics.median(r[name] for r in rounds), 3) for name in rounds[0]}
    measured = {"list": json.loads(Path(args.sizes_own).read_text()),
                "cluster": json.loads(Path(args.sizes).read_text())}
    kernels = {}
    for name, work in KERNELS.items():
        per_pair = {"flops": work["flops"] / peaks["fma"], "sqrt": work["sqrts"] / peaks["sqrt"],
                    "l1_bytes": work["l1_bytes"] / peaks["read_16KiB"]}
        floor = max(per_pair.values())
        decks = {}
        for T in DECK_TEMPERATURES:
            skin = deck_skin(T)
            pairs = (params.neighbours_per_atom(H, skin) if name == "list"
                     else cluster_pairs_per_atom(H + PRUNED_SKINS * skin))
            case = measured[name]["cases"][T]["18x18"]
            pair_ns = case["ns_per_atom_step"]["Pair_cpu"]
            decks[T] = {"skin": skin, "pairs_per_atom": round(pairs, 1),
                        "interacting_pairs_per_atom": round(math.pi * H * H / 2, 1),
                        "kernel": case["kernel"],
                        "floor_ns_per_atom_step": round(pairs * floor, 1),
                        "measured_pair_ns_per_atom_step": pair_ns,
                        "measured_ns_per_pair": round(pair_ns / pairs, 2),
                        "measured_over_floor": round(pair_ns / (pairs * floor), 1)}
        kernels[name] = {**work, "ns_per_pair": {k: round(v, 3) for k, v in per_pair.items()},
                         "floor_ns_per_pair": round(floor, 3),
                         "bound_by": max(per_pair, key=per_pair.get), "decks": decks}
    result = {"cpu": cpu_model(), "rounds": args.rounds,
              "peaks": {"fma_gflops": peaks["fma"], "sqrt_per_ns": peaks["sqrt"],
                        **{f"read_gb_per_s_{name[5:]}": value for name, value in peaks.items()
                           if name.startswith("read_")}},
              "kernels": kernels}
    Path(args.out).write_text(json.dumps(result, indent=1) + "\n")
    print(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
