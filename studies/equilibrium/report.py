#!/usr/bin/env python3
"""Equilibrium properties of the Lucy fluid across the temperature scan of points.csv.

Usage, from the repository root, after studies/equilibrium/run.py:
    .venv/bin/python studies/equilibrium/report.py [--root runs/equilibrium]

Writes results/equilibrium/points.csv (one row per temperature), results/equilibrium/
equilibrium.json (those rows, c_v by both routes and the temperature derivatives of pressure
and potential energy at the two state points of the paper, the mean-field values, the CPU time)
and results/equilibrium/equilibrium.png.  Errors: one standard error (block averaging; the
slopes from the fit's covariance).
"""

import argparse
import csv
import json
import sys
from dataclasses import asdict
from pathlib import Path

import numpy as np

from lucy_kappa import equilibrium
from run import folder_name, read_points

REPO = Path(__file__).resolve().parents[2]

OUT = REPO / "results/equilibrium"
STATE_POINTS = (0.07, 0.54)   # the paper's two mean temperatures
QUANTITIES = ("energy", "kinetic", "potential", "pressure", "pressure_kinetic",
              "pressure_virial", "cv_fluctuation", "cv_kinetic_fluctuation")


def load(root):
    """(EquilibriumPoint, point.json record) of every finished point of points.csv, by T.

    Points without point.json (not run yet) are named on stderr and left out.
    """
    loaded = []
    for point in read_points():
        folder = Path(root) / folder_name(point)
        if not (folder / "point.json").exists():
            print(f"WARNING: {folder} not finished, left out", file=sys.stderr)
            continue
        record = json.loads((folder / "point.json").read_text())
        samples = equilibrium.read_samples(folder / "samples.dat")
        loaded.append((equilibrium.analyse(samples, record["T"], record["n_atoms"],
                                           record["area"]), record))
    return loaded


def slope(points, name, T0):
    """equilibrium.local_slope of one quantity of the scan at T0."""
    return equilibrium.local_slope([p.T for p in points],
                                   [getattr(p, name).value for p in points],
                                   [getattr(p, name).error for p in points], T0)


def row(point):
    """A flat CSV row of one EquilibriumPoint: value and error of each quantity."""
    out = {"T": point.T, "n_atoms": point.n_atoms, "area": point.area, "samples": point.samples,
           "drift_sigma": round(point.drift_sigma, 3)}
    for name in QUANTITIES:
        out[name] = getattr(point, name).value
        out[f"{name}_err"] = getattr(point, name).error
    return out


def state_point(points, T0):
    """c_v by both routes and the temperature derivatives at the scan point T0."""
    point = next(p for p in points if np.isclose(p.T, T0))
    volume_per_particle = point.area / point.n_atoms
    pressure_slope = slope(points, "pressure", T0)
    return {
        "T": T0,
        "cv_fluctuation": [point.cv_fluctuation.value, point.cv_fluctuation.error],
        "cv_kinetic_fluctuation": [point.cv_kinetic_fluctuation.value,
                                   point.cv_kinetic_fluctuation.error],
        "cv_slope": asdict(slope(points, "energy", T0)),
        "potential_energy_slope": asdict(slope(points, "potential", T0)),
        "V_over_Nk_dP_dT": [volume_per_particle * pressure_slope.value,
                            volume_per_particle * pressure_slope.error],
        "virial_pressure_slope": asdict(slope(points, "pressure_virial", T0)),
        "potential_energy": [point.potential.value, point.potential.error],
        "pressure": [point.pressure.value, point.pressure.error],
        "pressure_virial": [point.pressure_virial.value, point.pressure_virial.error],
        "mean_field_potential_energy": equilibrium.mean_field_potential_energy(
            point.n_atoms, point.area),
        "mean_field_virial_pressure": equilibrium.mean_field_virial_pressure(
            point.n_atoms, point.area),
    }


def figure(points, path):
    """U/N, the pressure and its parts, and c_v by both routes against T."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    T = np.array([p.T for p in points])
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(6, 7), sharex=True)
    for name, label in (("potential", "U/N"), ("pressure", "P"),
                        ("pressure_kinetic", "P kinetic"), ("pressure_virial", "P virial")):
        top.errorbar(T, [getattr(p, name).value for p in points],
                     [getattr(p, name).error for p in points], marker="o", ms=3, label=label)
    top.axhline(0.5, color="grey", lw=0.8, ls=":", label="mean field 1/2")
    top.set_ylabel("energy per particle, pressure")
    top.legend(fontsize=8)
    bottom.errorbar(T, [p.cv_fluctuation.value for p in points],
                    [p.cv_fluctuation.error for p in points], marker="o", ms=3,
                    label="var(E) / (N T^2)")
    slopes = [slope(points, "energy", t) for t in T]
    bottom.errorbar(T * 1.02, [s.value for s in slopes], [s.error for s in slopes],
                    marker="s", ms=3, label="d(E/N)/dT, local cubic fit")
    bottom.axhline(1.0, color="grey", lw=0.8, ls=":", label="kinetic part k")
    for t in STATE_POINTS:
        bottom.axvline(t, color="grey", lw=0.5)
    bottom.set_xscale("log")
    bottom.set_xlabel("T")
    bottom.set_ylabel("c_v per particle (k)")
    bottom.legend(fontsize=8)
    fig.suptitle(f"Lucy fluid, density 1, h = 3, N = {points[0].n_atoms}, canonical (Langevin)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--root", type=Path, default=REPO / "runs/equilibrium")
    args = parser.parse_args()
    loaded = load(args.root)
    points = [p for p, _ in loaded]
    OUT.mkdir(parents=True, exist_ok=True)
    rows = [row(p) for p in points]
    with open(OUT / "points.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    summary = {
        "system": {"n_atoms": points[0].n_atoms, "area": points[0].area, "h": 3.0,
                   "thermostat": "fix langevin + fix nve"},
        "runs": [{key: record[key] for key in ("T", "L", "dt", "run", "equil", "tdamp", "seed",
                                               "cpu_seconds")} for _, record in loaded],
        "cpu_seconds": round(sum(record["cpu_seconds"] for _, record in loaded), 1),
        "state_points": {f"{t:g}": state_point(points, t) for t in STATE_POINTS},
        "points": rows,
    }
    (OUT / "equilibrium.json").write_text(json.dumps(summary, indent=1) + "\n")
    figure(points, OUT / "equilibrium.png")
    for t, s in summary["state_points"].items():
        print(f"T = {t}: c_v fluctuation {s['cv_fluctuation'][0]:.3f} +/- "
              f"{s['cv_fluctuation'][1]:.3f}, slope {s['cv_slope']['value']:.3f} +/- "
              f"{s['cv_slope']['error']:.3f} (chi2 {s['cv_slope']['chi2']:.1f}/"
              f"{s['cv_slope']['dof']})")
    print(f"{len(points)} points, {summary['cpu_seconds'] / 60:.1f} CPU minutes")


if __name__ == "__main__":
    main()
