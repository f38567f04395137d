#!/usr/bin/env python3
"""Does the precursor of fast particles ahead of the front reach a steady length, or run away?

Usage, from the repository root (after the campaign, studies/shock/campaign.py run):
    .venv/bin/python studies/shock/precursor.py [--runs runs/shock]

(the runs' folders are needed: they are not committed; --runs defaults to runs/shock).

Every finished run folder of studies/shock/points.csv is followed in the lab frame
(lucy_kappa.shock.precursor_edge): the velocity front and the edge of the anisotropy T_xx -
T_yy ahead of it, group of blocks by group, and the lab speeds of both.  Seeds of one (T0,
u_p, Lx, Ly) are combined (stats.seed_mean: mean, the seeds' standard error).  Beside each
box, the binary mean free path of a particle moving at the edge's speed through the fluid
ahead: lambda = 1 / (n0 Q^(1)(g)), g = edge speed + u_p its speed relative to that fluid,
Q^(1) the Lucy potential's momentum-transfer cross-section at g (lucy_kappa.kinetic,
exact deflections, n0 = 1, H = h); and the front's travel in the box (its position at the
last group).  A runaway edge whose lambda exceeds the travel is a precursor that no box of
this length makes steady: fast particles cross the fluid ahead without scattering.

Writes results/shock/precursor.{json,md,png}.
"""

import json
import sys
import warnings
from dataclasses import dataclass

import numpy as np

from lucy_kappa import kinetic, records, shock
from lucy_kappa.campaign import finished_points
from lucy_kappa.shock_params import RHO0
from lucy_kappa.stats import Estimate, seed_mean
from lucy_kappa.study import Study, to_json

STUDY = Study.of(__file__)
OUT = STUDY.results
SCHEMA_VERSION = 1


@dataclass(frozen=True, kw_only=True)
class BoxPrecursor:
    """The seeds of one (T0, u_p, Lx, Ly): seeds, how many of them run away; front_speed,
    edge_speed, length_growth (lab, length per time unit; Estimates over the seeds); travel:
    the front's largest distance from the wall (length, mean over seeds); g: edge speed +
    u_p; mean_free_path: 1 / (n0 Q^(1)(g)) (length); runs_away: the seeds' mean growth of
    the length above shock.RUNAWAY_SIGMA of its error; edges: per seed the
    PrecursorEdge."""

    T0: float
    u_p: float
    Lx: int
    Ly: int
    seeds: int
    runaway: int
    front_speed: Estimate
    edge_speed: Estimate
    length_growth: Estimate
    travel: float
    g: float
    mean_free_path: float
    runs_away: bool
    edges: tuple


def mean_free_path(g, h):
    """1 / (n0 Q^(1)(g)) of the 2d Lucy potential of range h (length)."""
    return float(1.0 / (RHO0 * kinetic.lucy_cross_section(g, 2, l=1, H=h)))


def box_precursor(edges, h):
    """The BoxPrecursor of one box's PrecursorEdges (one per seed) at kernel range h."""
    first = edges[0]
    combine = lambda name: seed_mean([getattr(e, name).value for e in edges],
                                     [getattr(e, name).error for e in edges])
    edge_speed, growth = combine("edge_speed"), combine("length_growth")
    g = edge_speed.value + first.u_p
    return BoxPrecursor(
        T0=first.T0, u_p=first.u_p, Lx=first.Lx, Ly=first.Ly, seeds=len(edges),
        runaway=sum(e.runaway for e in edges), front_speed=combine("front_speed"),
        edge_speed=edge_speed, length_growth=growth,
        travel=float(np.mean([max(e.front) for e in edges])), g=g,
        mean_free_path=mean_free_path(g, h),
        runs_away=bool(growth.value > shock.RUNAWAY_SIGMA * growth.error), edges=tuple(edges))


def markdown(boxes):
    lines = ["# The precursor ahead of the front: steady or running away", "",
             "Written by studies/shock/precursor.py from the run folders of "
             "studies/shock/points.csv (lucy_kappa.shock.precursor_edge). Lab frame: front "
             "where the flow first drops below -u_p / 2; edge where T_xx - T_yy ahead falls "
             f"below {shock.EDGE_FRACTION:g} of its peak (bins over "
             f"{shock.EDGE_COARSE_LENGTH:g}, {shock.EDGE_GROUP_BLOCKS} blocks a group); speeds "
             "of lines through the later groups; errors: the seeds' standard error (one seed: "
             "its fit's); runs away: the growth of the length edge - front above "
             f"{shock.RUNAWAY_SIGMA:g} of its error. g = edge speed + u_p, the edge's speed through the fluid ahead; "
             "lambda = 1 / (n0 Q^(1)(g)), the binary momentum-transfer mean free path there "
             "(lucy_kappa.kinetic); travel: the front's distance from the wall at the last "
             "group.", "",
             "| T0 | u_p | Lx | Ly | seeds | front speed | edge speed | growth of the length | "
             "runs away | seeds running away | g | lambda | travel | lambda / travel |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for b in boxes:
        lines.append(f"| {b.T0:g} | {b.u_p:g} | {b.Lx} | {b.Ly} | {b.seeds} | {b.front_speed} | "
                     f"{b.edge_speed} | {b.length_growth} | {'yes' if b.runs_away else 'no'} | "
                     f"{b.runaway} of {b.seeds} | "
                     f"{b.g:.3g} | {b.mean_free_path:.3g} | {b.travel:.0f} | "
                     f"{b.mean_free_path / b.travel:.2g} |")
    return "\n".join(lines) + "\n"


def figure(boxes, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    # the longest box of each strength, its first seed
    longest = {}
    for b in boxes:
        key = (b.T0, b.u_p)
        if key not in longest or b.Lx > longest[key].Lx:
            longest[key] = b
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for k, b in enumerate(sorted(longest.values(), key=lambda b: (b.T0, b.u_p))):
        e = b.edges[0]
        t, front, edge = (np.array(v, dtype=float) for v in (e.t, e.front, e.edge))
        ax.plot(t, edge - front, "-", color=f"C{k}", lw=1,
                label=f"T0 {b.T0:g}, u_p {b.u_p:g}, Lx {b.Lx}: growth {b.length_growth}")
    ax.set_xlabel("t after the stream started")
    ax.set_ylabel("precursor length: edge - front (lab)")
    ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None):
    args = STUDY.arguments(__doc__, argv)
    warnings.simplefilter("ignore")
    by_box, h = {}, None
    for point, _ in finished_points(STUDY.points, "shock",
                                    (args.runs or STUDY.runs).resolve(), STUDY.repo):
        folder = STUDY.repo / point.variables["out"]
        try:
            profiles, _, p, _ = shock.load_folder(folder)
            edge = shock.precursor_edge(profiles, p)
        except (records.RecordError, ValueError) as error:
            print(f"{point.name}: not analysed: {error}")
            continue
        h = p.h
        by_box.setdefault((p.T0, p.u_p, p.Lx, p.Ly), []).append(edge)
        print(f"{point.name}: front {edge.front_speed}, edge {edge.edge_speed}, "
              f"runaway {edge.runaway}")
    boxes = [box_precursor(edges, h) for _, edges in sorted(by_box.items())]
    OUT.mkdir(parents=True, exist_ok=True)
    (OUT / "precursor.json").write_text(json.dumps(
        {"schema_version": SCHEMA_VERSION, "boxes": to_json(boxes)}, indent=1) + "\n")
    (OUT / "precursor.md").write_text(markdown(boxes))
    figure(boxes, OUT / "precursor.png")
    print((OUT / "precursor.md").read_text())
    return 0


if __name__ == "__main__":
    sys.exit(main())
