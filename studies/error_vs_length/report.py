#!/usr/bin/env python3
"""kappa's standard error against run length, from the records of one long run.

The production blocks of an output folder are cut to their first t time units for a ladder of
t, and each prefix is analysed as a run of that length. Also reported: the error of the two
estimators (microscopic flux, reservoir heat), of their plain mean (the deck's kappa), and of
their minimum-variance combination with the covariance taken from the blocks.

  .venv/bin/python bench/error_vs_length.py runs/calib_T0.07_G_N18_M18 \
      [--out results/performance/error_vs_length.json] [--figure docs/figures/error_vs_length.png]
"""

import argparse
import json
from pathlib import Path

import numpy as np

from lucy_kappa import records
from lucy_kappa.kappa import analyse, load_folder

REPO = Path(__file__).resolve().parents[1]


def prefix(flux, energy, profile, nblocks):
    """The first nblocks records of each kind."""
    cut = {k: v[:nblocks] for k, v in flux.items()}, {k: v[:nblocks] for k, v in energy.items()}
    return cut + (records.Profile(profile.steps[:nblocks], profile.x, profile.density[:nblocks],
                                  profile.temperature[:nblocks]),)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder")
    parser.add_argument("--out", default=str(REPO / "results" / "performance" / "error_vs_length.json"))
    parser.add_argument("--figure", default=str(REPO / "docs" / "figures" / "error_vs_length.png"))
    args = parser.parse_args()
    flux, energy, profile, p, meta = load_folder(args.folder)
    block, equil = p.block, p.equil
    total_blocks = len(flux["step"])
    equil_blocks = int(round(equil / block))
    seconds_per_block = meta["wall_seconds"] / total_blocks
    rows = []
    t = 250.0
    while t <= (total_blocks - equil_blocks) * block + 1e-9:
        n = equil_blocks + int(round(t / block))
        r = analyse(*prefix(flux, energy, profile, n), p).to_json()
        rows.append({"run": t, "kappa": r["kappa"], "kappa_err": r["kappa_err"],
                     "kappa_flux_err": r["kappa_flux_err"],
                     "kappa_reservoir_err": r["kappa_reservoir_err"],
                     "relative_error": r["kappa_err"] / r["kappa"],
                     "converged": r["error_converged"],
                     "wall_seconds": seconds_per_block * n})
        t *= 2
    full = analyse(flux, energy, profile, p).to_json()
    # t^-1/2 fit of the converged part, and the cost of 5 % and 2 %
    fit_rows = [r for r in rows if r["run"] >= 1000]
    amplitude = np.exp(np.mean([np.log(r["relative_error"]) + 0.5 * np.log(r["run"]) for r in fit_rows]))
    slope = np.polyfit(np.log([r["run"] for r in fit_rows]),
                       np.log([r["relative_error"] for r in fit_rows]), 1)[0]
    per_unit = meta["wall_seconds"] / (total_blocks * block)
    cost = {f"{int(100 * target)}%": {"run": (amplitude / target) ** 2,
                                      "wall_seconds_one_core": (amplitude / target) ** 2 * per_unit + equil * per_unit}
            for target in (0.05, 0.02)}
    result = {"folder": str(args.folder), "N": p.N, "M": p.M, "T": p.T,
              "thermostat": p.thermostat, "dt": p.dt, "rows": rows,
              "fitted_exponent": float(slope), "relative_error_at_unit_time": float(amplitude),
              "cost": cost, "wall_seconds_per_time_unit": per_unit,
              "full_run": {"kappa": full["kappa"], "kappa_err": full["kappa_err"],
                           "kappa_flux": full["kappa_flux"], "kappa_flux_err": full["kappa_flux_err"],
                           "kappa_reservoir": full["kappa_reservoir"],
                           "kappa_reservoir_err": full["kappa_reservoir_err"],
                           "minimum_variance": full["kappa_minimum_variance"]}}
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(result, indent=1) + "\n")
    print(json.dumps({k: v for k, v in result.items() if k != "rows"}, indent=1))
    for r in rows:
        print(f"run {r['run']:8.0f}: kappa {r['kappa']:.3f} +/- {r['kappa_err']:.3f} "
              f"({100 * r['relative_error']:.1f} %), flux {r['kappa_flux_err']:.3f}, "
              f"reservoir {r['kappa_reservoir_err']:.3f}")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(5.5, 4))
    runs = np.array([r["run"] for r in rows])
    for key, label in (("kappa_err", "kappa (mean of both)"), ("kappa_flux_err", "microscopic flux"),
                       ("kappa_reservoir_err", "reservoir heat")):
        ax.loglog(runs, [r[key] for r in rows], "o-", label=label)
    ax.loglog(runs, amplitude * full["kappa"] / np.sqrt(runs), "k:", label="t^-1/2")
    ax.set_xlabel("production run length (time units)")
    ax.set_ylabel("standard error of kappa")
    ax.set_title(f"4({p.N}x{p.M}) {p.thermostat}, T = {p.T:g}, dt = {p.dt:g}")
    ax.legend(fontsize=8)
    fig.tight_layout()
    Path(args.figure).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.figure, dpi=130)


if __name__ == "__main__":
    main()
