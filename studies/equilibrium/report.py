#!/usr/bin/env python3
"""Equilibrium properties of the Lucy fluid across the temperature scan of points.csv.

Usage, from the repository root, after studies/equilibrium/run.py:
    .venv/bin/python studies/equilibrium/report.py [--runs runs/equilibrium]

Writes results/equilibrium/points.csv (one row per point: temperature and density),
results/equilibrium/equilibrium.json (those rows; c_v by both routes and the temperature
derivatives of pressure and potential energy at the two state points of the paper, from the scan
at density 1; (dP/dn)_T, (dP/dT)_n and c_p at CP_TEMPERATURES; the mean-field values; the CPU
time) and results/equilibrium/equilibrium.png.  Errors: one standard error (block averaging; the
slopes from the fit's covariance; c_p by first-order propagation, stats.propagate).

The run folders are not committed.  A point is analysed from its run folder of the deck kind
"equilibrium" (run.py, lucy_kappa.equilibrium.equilibrium_point) when that holds its
equilibrium.json, else from a folder of the deck before it was a kind (T<T>_L<L>[_n<n>]/ with
point.json and samples.dat), else taken from the committed results/equilibrium/equilibrium.json
(its row and run record: the committed scan was run by that older deck); without --runs (--root
is the same), the folders are looked for in runs/equilibrium/.
"""

import csv
import json
import sys
from dataclasses import asdict
from pathlib import Path

import numpy as np

from lucy_kappa import equilibrium, stats, theory
from lucy_kappa.study import Study, read_rows

STUDY = Study.of(__file__)
OUT = STUDY.results
POINTS = STUDY.points
RESULTS = STUDY.results / "equilibrium.json"
PARAMETERS = ("T", "L", "n", "dt", "run", "equil", "tdamp", "seed")  # the columns of points.csv
STATE_POINTS = (0.07, 0.54)   # the paper's two mean temperatures
CP_TEMPERATURES = (0.07, 0.49, 0.54)  # with density scans; 0.49: the hot strips' interior
DENSITY_FIT_DEGREE = 2  # P(n) near n = 1: mean field n T + n^2 / 2 is a quadratic
QUANTITIES = ("energy", "kinetic", "potential", "pressure", "pressure_kinetic",
              "pressure_virial", "cv_fluctuation", "cv_kinetic_fluctuation")


def read_points(path=POINTS):
    """The rows of a points file as dicts of floats (comment lines start with #)."""
    return [{key: float(value) for key, value in row.items()} for row in read_rows(path)]


def folder_name(point):
    """The run folder of one point of the deck before it was a kind: T0.07_L24 at density 1,
    T0.07_L24_n0.9 at another."""
    density = "" if point["n"] == 1.0 else f"_n{point['n']:g}"
    return f"T{point['T']:g}_L{int(point['L'])}{density}"


def kind_folder(point):
    """The run folder's name of one point as a run of the deck kind (run.py's campaign)."""
    return equilibrium.equilibrium_point({key: f"{value:g}" for key, value in point.items()}
                                         ).folder


def committed_runs(path=RESULTS):
    """The run records (point.json of each run) that the committed results were made from.

    Results written before the density column existed have no "n": their runs are at n = 1.
    """
    if not path.exists():
        return []
    return [{"n": 1.0, **run} for run in json.loads(path.read_text())["runs"]]


def committed_run(point, runs):
    """The record in runs (committed_runs) of the same point, or None."""
    return next((run for run in runs if all(run[key] == point[key] for key in PARAMETERS)), None)


def kind_row(result):
    """The row (as row() gives it) of an EquilibriumResult."""
    out = {"T": result.T, "n": result.n, "n_atoms": result.atoms, "area": result.area,
           "samples": result.samples, "drift_sigma": round(result.drift_sigma, 3)}
    for name in QUANTITIES:
        out[name] = getattr(result, name).value
        out[f"{name}_err"] = getattr(result, name).error
    return out


def load(root):
    """(row, run record) of every finished point of points.csv, in its order.

    A point whose run folder of the deck kind holds equilibrium.json of its run length is taken
    from it; one with point.json of the older deck under root is analysed there (row of its
    EquilibriumPoint); one with neither is taken from the committed results when they hold its
    run, else named on stderr and left out.
    """
    runs = committed_runs()
    committed_rows = json.loads(RESULTS.read_text())["points"] if RESULTS.exists() else []
    loaded = []
    for point in read_points():
        folder = Path(root) / kind_folder(point)
        result = (equilibrium.EquilibriumResult.read(folder / "equilibrium.json")
                  if (folder / "equilibrium.json").exists() else None)
        # the folder of a shorter run of the same state (eos_points.csv) is not this point's
        if result is not None and np.isclose(result.production_time, point["run"]):
            loaded.append((kind_row(result),
                           dict(point, cpu_seconds=round(result.core_seconds or 0.0, 1))))
            continue
        folder = Path(root) / folder_name(point)
        if (folder / "point.json").exists():
            record = json.loads((folder / "point.json").read_text())
            samples = equilibrium.read_samples(folder / "samples.dat")
            point_row = row(equilibrium.analyse(samples, record["T"], record["n_atoms"],
                                                record["area"]))
            loaded.append((dict(point_row, n=record["n"]), record))  # n as points.csv has it
            continue
        record = committed_run(point, runs)
        if record is None:
            print(f"WARNING: {folder} not finished, left out", file=sys.stderr)
            continue
        loaded.append((committed_row(point, committed_rows), record))
    return loaded


def committed_row(point, rows):
    """The row of the committed results at point's temperature, atoms and area.

    Rows written before the density column existed get it from n_atoms / area.
    """
    n_atoms, area = int(point["L"]) ** 2, point["L"] ** 2 / point["n"]
    for r in rows:
        if np.isclose(r["T"], point["T"]) and r["n_atoms"] == n_atoms and np.isclose(r["area"],
                                                                                    area):
            return {"T": r["T"], "n": r["n_atoms"] / r["area"], **r}
    raise SystemExit(f"{RESULTS}: a run of T = {point['T']:g}, n = {point['n']:g} but no row")


def at_density(rows, n=1.0):
    """The rows at density n (the temperature scan: n = 1)."""
    return [r for r in rows if np.isclose(r["n"], n)]


def slope(rows, name, T0):
    """equilibrium.local_slope of one quantity of the temperature scan at density 1 at T0."""
    scan = at_density(rows)
    return equilibrium.local_slope([r["T"] for r in scan], [r[name] for r in scan],
                                   [r[f"{name}_err"] for r in scan], T0)


def density_slope(rows, T0):
    """(dP/dn)_T at n = 1 and T0: a weighted polynomial fit through every point at T0."""
    at_T = sorted((r for r in rows if np.isclose(r["T"], T0)), key=lambda r: r["n"])
    fit = equilibrium.local_slope([r["n"] for r in at_T], [r["pressure"] for r in at_T],
                                  [r["pressure_err"] for r in at_T], 1.0, npoints=len(at_T),
                                  degree=DENSITY_FIT_DEGREE)
    return {"value": fit.value, "error": fit.error, "chi2": fit.chi2, "dof": fit.dof,
            "densities": fit.temperatures, "degree": DENSITY_FIT_DEGREE}


def row(point):
    """A flat CSV row of one EquilibriumPoint: value and error of each quantity."""
    out = {"T": point.T, "n": point.n_atoms / point.area, "n_atoms": point.n_atoms,
           "area": point.area, "samples": point.samples,
           "drift_sigma": round(point.drift_sigma, 3)}
    for name in QUANTITIES:
        out[name] = getattr(point, name).value
        out[f"{name}_err"] = getattr(point, name).error
    return out


def state_point(rows, T0):
    """c_v by both routes and the temperature derivatives at the scan point T0 (density 1)."""
    r = next(r for r in at_density(rows) if np.isclose(r["T"], T0))
    volume_per_particle = r["area"] / r["n_atoms"]
    pressure_slope = slope(rows, "pressure", T0)
    return {
        "T": T0,
        "cv_fluctuation": [r["cv_fluctuation"], r["cv_fluctuation_err"]],
        "cv_kinetic_fluctuation": [r["cv_kinetic_fluctuation"], r["cv_kinetic_fluctuation_err"]],
        "cv_slope": asdict(slope(rows, "energy", T0)),
        "potential_energy_slope": asdict(slope(rows, "potential", T0)),
        "V_over_Nk_dP_dT": [volume_per_particle * pressure_slope.value,
                            volume_per_particle * pressure_slope.error],
        "virial_pressure_slope": asdict(slope(rows, "pressure_virial", T0)),
        "potential_energy": [r["potential"], r["potential_err"]],
        "pressure": [r["pressure"], r["pressure_err"]],
        "pressure_virial": [r["pressure_virial"], r["pressure_virial_err"]],
        "mean_field_potential_energy": equilibrium.mean_field_potential_energy(
            r["n_atoms"], r["area"]),
        "mean_field_virial_pressure": equilibrium.mean_field_virial_pressure(
            r["n_atoms"], r["area"]),
    }


def constant_pressure(rows, T0):
    """c_p = c_v + T (dP/dT)_n^2 / (n^2 (dP/dn)_T) at T0 and n = 1, with its inputs.

    c_v is the slope route's (d<E/N>/dT), (dP/dT)_n the slope of the scan at n = 1, (dP/dn)_T
    density_slope's; their errors are propagated as independent (c_v and (dP/dT)_n come from
    the same runs, but the c_p - c_v term's share of the error is small).
    """
    c_v, dP_dT, dP_dn = slope(rows, "energy", T0), slope(rows, "pressure", T0), \
        density_slope(rows, T0)
    inputs = ([c_v.value, dP_dT.value, dP_dn["value"]], [c_v.error, dP_dT.error, dP_dn["error"]])
    c_p = stats.propagate(lambda cv, dT, dn: theory.heat_capacity_at_constant_pressure(
        cv, T0, 1.0, dT, dn), *inputs)
    difference = stats.propagate(lambda cv, dT, dn: theory.heat_capacity_at_constant_pressure(
        0.0, T0, 1.0, dT, dn), *inputs)
    return {"T": T0, "n": 1.0, "dP_dn": dP_dn,
            "mean_field_dP_dn": float(theory.mean_field_dP_dn(1.0, T0)),
            "dP_dT": {"value": dP_dT.value, "error": dP_dT.error, "chi2": dP_dT.chi2,
                      "dof": dP_dT.dof, "temperatures": dP_dT.temperatures},
            "c_v": [c_v.value, c_v.error], "c_p_minus_c_v": list(difference), "c_p": list(c_p)}


def figure(rows, cp, path):
    """U/N, the pressure and its parts, and c_v by both routes against T at density 1; the
    pressure against density at CP_TEMPERATURES beside the mean field n T + n^2 / 2."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    scan = at_density(rows)
    T = np.array([r["T"] for r in scan])
    fig, (top, middle, bottom) = plt.subplots(3, 1, figsize=(6, 10))
    for name, label in (("potential", "U/N"), ("pressure", "P"),
                        ("pressure_kinetic", "P kinetic"), ("pressure_virial", "P virial")):
        top.errorbar(T, [r[name] for r in scan], [r[f"{name}_err"] for r in scan], marker="o",
                     ms=3, label=label)
    top.axhline(0.5, color="grey", lw=0.8, ls=":", label="mean field 1/2")
    top.set_ylabel("energy per particle, pressure")
    top.legend(fontsize=8)
    middle.errorbar(T, [r["cv_fluctuation"] for r in scan],
                    [r["cv_fluctuation_err"] for r in scan], marker="o", ms=3,
                    label="var(E) / (N T^2)")
    slopes = [slope(rows, "energy", t) for t in T]
    middle.errorbar(T * 1.02, [s.value for s in slopes], [s.error for s in slopes],
                    marker="s", ms=3, label="d(E/N)/dT, local cubic fit")
    middle.axhline(1.0, color="grey", lw=0.8, ls=":", label="kinetic part k")
    for t in STATE_POINTS:
        top.axvline(t, color="grey", lw=0.5)
        middle.axvline(t, color="grey", lw=0.5)
    for axis in (top, middle):
        axis.set_xscale("log")
        axis.set_xlabel("T (density 1)")
    middle.set_ylabel("c_v per particle (k)")
    middle.legend(fontsize=8)
    for t, c in cp.items():
        at_T = sorted((r for r in rows if np.isclose(r["T"], c["T"])), key=lambda r: r["n"])
        n = np.array([r["n"] for r in at_T])
        line = bottom.errorbar(n, [r["pressure"] for r in at_T], [r["pressure_err"] for r in at_T],
                               marker="o", ms=3, ls="none",
                               label=f"T = {t}: (dP/dn)_T = {c['dP_dn']['value']:.4f}, "
                                     f"c_p = {c['c_p'][0]:.3f}")
        bottom.plot(n, n * c["T"] + n * n / 2.0, color=line[0].get_color(), lw=0.8, ls=":")
    bottom.set_xlabel("density n")
    bottom.set_ylabel("P (dotted: mean field n T + n^2/2)")
    bottom.legend(fontsize=8)
    fig.suptitle(f"Lucy fluid, h = 3, N = {scan[0]['n_atoms']}, canonical (Langevin)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main():
    args = STUDY.arguments(__doc__, options=lambda parser: parser.add_argument(
        "--root", dest="runs", type=Path, help="the same as --runs"))
    loaded = load(args.runs or STUDY.runs)
    rows = [r for r, _ in loaded]
    scan = at_density(rows)
    OUT.mkdir(parents=True, exist_ok=True)
    with open(OUT / "points.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    cp = {f"{t:g}": constant_pressure(rows, t) for t in CP_TEMPERATURES}
    summary = {
        "system": {"n_atoms": scan[0]["n_atoms"], "area": scan[0]["area"], "h": 3.0,
                   "thermostat": "fix langevin + fix nve"},
        "runs": [{key: record[key] for key in ("T", "L", "n", "dt", "run", "equil", "tdamp",
                                               "seed", "cpu_seconds")}
                 for _, record in loaded],
        "cpu_seconds": round(sum(record["cpu_seconds"] for _, record in loaded), 1),
        "state_points": {f"{t:g}": state_point(rows, t) for t in STATE_POINTS},
        "constant_pressure": cp,
        "points": rows,
    }
    (OUT / "equilibrium.json").write_text(json.dumps(summary, indent=1) + "\n")
    figure(rows, cp, OUT / "equilibrium.png")
    for t, s in summary["state_points"].items():
        print(f"T = {t}: c_v fluctuation {s['cv_fluctuation'][0]:.3f} +/- "
              f"{s['cv_fluctuation'][1]:.3f}, slope {s['cv_slope']['value']:.3f} +/- "
              f"{s['cv_slope']['error']:.3f} (chi2 {s['cv_slope']['chi2']:.1f}/"
              f"{s['cv_slope']['dof']})")
    for t, c in cp.items():
        d = c["dP_dn"]
        print(f"T = {t}: (dP/dn)_T {d['value']:.4f} +/- {d['error']:.4f} (chi2 {d['chi2']:.1f}/"
              f"{d['dof']}, mean field {c['mean_field_dP_dn']:.3f}), (dP/dT)_n "
              f"{c['dP_dT']['value']:.4f} +/- {c['dP_dT']['error']:.4f}, c_p {c['c_p'][0]:.4f} "
              f"+/- {c['c_p'][1]:.4f}")
    print(f"{len(rows)} points, {summary['cpu_seconds'] / 60:.1f} CPU minutes")


if __name__ == "__main__":
    main()
