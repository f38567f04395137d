#!/usr/bin/env python3
"""The equation of state over the shocked states: results/equilibrium/eos.{json,md}.

Usage, from the repository root, after  studies/equilibrium/run.py --points eos_points.csv run:
    .venv/bin/python studies/equilibrium/eos.py [--runs runs/equilibrium]

Every row of studies/equilibrium/eos_points.csv is one canonical run of the deck kind
"equilibrium" (run.py).  A finished run's equilibrium.json is copied to
results/equilibrium/runs/<folder>.json (the run folders are not committed); a point whose folder
is missing or unfinished is taken from there.  lucy_kappa.equilibrium.eos_table gives, at each
(n, T), P, E/N, c_v (fluctuation route; the slope route d(E/N)/dT beside it), (dP/dn)_T and
(dP/dT)_n (local cubics through the five grid points nearest in ln n or ln T), c_p = c_v +
T (dP/dT)_n^2 / (n^2 (dP/dn)_T) and the adiabatic c^2 = (c_p / c_v)(dP/dn)_T, with the mean-field
values beside them (lucy_kappa.equilibrium.mean_field_state).  eos.md also gives the
Rankine-Hugoniot end states from (n0, T0) = (1, 0.07) and (1, 0.54) with the mean-field equation of state and
with the measured one (the mean field plus bicubic splines of the measured deviations from it;
states outside the grid are marked).
Errors: one standard error (block averaging, the fits' covariances, first-order propagation).
eos.png: P minus the mean field and c^2 against n at each T.
"""

import platform
import shutil
import subprocess
from pathlib import Path

import numpy as np

from lucy_kappa.equilibrium import EquilibriumResult, eos_table, mean_field_state
from lucy_kappa.study import Study
from run import campaign

STUDY = Study.of(__file__)
OUT = STUDY.results
RUNS_COPY = OUT / "runs"
# studies/shock/points.csv's piston speeds and those between
PISTON_SPEEDS = (0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 2.0)
INITIALS = ((1.0, 0.07), (1.0, 0.54))  # (n0, T0) of the shock campaign's two series


def load(runs):
    """(results, folder names) of the finished points of eos_points.csv, and the points."""
    points = campaign("eos_points.csv").points
    results, folders = [], []
    RUNS_COPY.mkdir(parents=True, exist_ok=True)
    for point in points:
        name = Path(point.variables["out"]).name
        fresh, kept = Path(runs) / name / "equilibrium.json", RUNS_COPY / f"{name}.json"
        result = None
        if fresh.exists():
            result = EquilibriumResult.read(fresh)
            if np.isclose(result.production_time, float(point.variables["run"])):
                shutil.copyfile(fresh, kept)
            else:
                result = None
        if result is None and kept.exists():
            result = EquilibriumResult.read(kept)
        if result is not None:
            results.append(result)
            folders.append(name)
    return results, folders, points


def grid_of(points):
    """The densities and temperatures of the points, sorted."""
    densities = sorted({float(p.labels["n"]) for p in points})
    temperatures = sorted({float(p.labels["T"]) for p in points})
    return densities, temperatures


def hugoniot(pressure, energy, u_p, n0, T0):
    """(n, T, P, U_s) behind a shock driven at u_p into (n0, T0) at rest, for the equation of
    state pressure(n, T), energy(n, T) (per particle): the Rankine-Hugoniot conditions
    n0 U_s = n (U_s - u_p), P - P0 = n0 U_s u_p, e - e0 = (P + P0)(1/n0 - 1/n) / 2, solved for
    n (the first sign change of the energy condition on a grid of n in (n0, 4 n0), then
    scipy's brentq) with T from the pressure; None where there is none."""
    from scipy.optimize import brentq
    P0, e0 = pressure(n0, T0), energy(n0, T0)

    def state(n):
        U_s = n * u_p / (n - n0)
        P = P0 + n0 * U_s * u_p
        if pressure(n, 1e-4) > P or pressure(n, 1e4) < P:
            return None
        T = brentq(lambda t: pressure(n, t) - P, 1e-4, 1e4)
        return T, P, U_s

    def residual(n):
        found = state(n)
        if found is None:
            return None
        T, P, _ = found
        return energy(n, T) - e0 - 0.5 * (P + P0) * (1.0 / n0 - 1.0 / n)
    grid = n0 * (1.0 + np.geomspace(1e-3, 3.0, 400))
    values = [residual(n) for n in grid]
    for a, b, ra, rb in zip(grid, grid[1:], values, values[1:]):
        if ra is not None and rb is not None and ra * rb <= 0:
            n = brentq(lambda x: residual(x), a, b)
            T, P, U_s = state(n)
            return n, T, P, U_s
    return None


def measured_eos(table):
    """pressure(n, T) and energy(n, T) of the table's full grid, or None if the grid has holes:
    the mean field plus bicubic splines of the measured deviations from it, P - P_mf and E/N -
    E_mf, which outside the grid keep their value at its nearest edge."""
    from scipy.interpolate import RectBivariateSpline
    if table.missing:
        return None
    n, T = np.array(table.densities), np.array(table.temperatures)
    by = {(s.n, s.T): s for s in table.states}
    dP = np.array([[by[(a, b)].pressure.value - by[(a, b)].mean_field.pressure for b in T]
                   for a in n])
    dE = np.array([[by[(a, b)].energy.value - by[(a, b)].mean_field.energy for b in T]
                   for a in n])
    p_spline, e_spline = RectBivariateSpline(n, T, dP), RectBivariateSpline(n, T, dE)

    def clipped(a, b):
        return float(np.clip(a, n[0], n[-1])), float(np.clip(b, T[0], T[-1]))

    def pressure(a, b):
        return mean_field_state(a, b).pressure + float(p_spline(*clipped(a, b), grid=False))

    def energy(a, b):
        return mean_field_state(a, b).energy + float(e_spline(*clipped(a, b), grid=False))
    return pressure, energy


def figure(table, path):
    """P - P_mean-field and c^2 against n at each T of the grid, the mean field's c^2 = n + 2 T
    dotted."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(6, 8), sharex=True)
    for T in table.temperatures:
        states = [s for s in table.states if s.T == T]
        if not states:
            continue
        n = np.array([s.n for s in states])
        line = top.errorbar(n, [s.pressure.value - s.mean_field.pressure for s in states],
                            [s.pressure.error for s in states], marker="o", ms=3,
                            label=f"T = {T:g}")
        with_c2 = [s for s in states if s.c2 is not None]
        bottom.errorbar([s.n for s in with_c2], [s.c2.value for s in with_c2],
                        [s.c2.error for s in with_c2], marker="o", ms=3, ls="none",
                        color=line[0].get_color())
        bottom.plot(n, n + 2 * T, color=line[0].get_color(), lw=0.8, ls=":")
    top.axhline(0.0, color="grey", lw=0.5)
    top.set_ylabel("P - (n^2/2 + n T)")
    top.legend(fontsize=8)
    bottom.set_ylabel("c^2 = (c_p/c_v)(dP/dn)_T (dotted: n + 2T)")
    bottom.set_xlabel("density n")
    fig.suptitle(f"Lucy fluid, h = 3, N = {table.atoms}, canonical (Langevin)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def machine():
    """The CPU name and the kernel line of this machine."""
    cpu = next((line.split(":", 1)[1].strip() for line in
                subprocess.run(["lscpu"], capture_output=True, text=True).stdout.splitlines()
                if line.startswith("Model name")), platform.processor())
    return cpu, " ".join(platform.uname())


def fmt(estimate, digits=4):
    """value +/- error with digits decimals, or - for None."""
    if estimate is None:
        return "-"
    return f"{estimate.value:.{digits}f} +/- {estimate.error:.{digits}f}"


def markdown(table, hugoniots, cpu, kernel):
    lines = [
        "# Equation of state of the Lucy fluid over the shocked states (h = 3)",
        "",
        f"Canonical runs of `inputs/equilibrium.in` (the deck kind `equilibrium`, "
        f"`studies/equilibrium/run.py --points eos_points.csv`): N = {table.atoms}, L = 24, "
        "dt = 0.01, fix langevin (tdamp = 1) + fix nve, 200 time units discarded, 2000 recorded "
        f"every 0.1; {len(table.states)} of {len(table.states) + len(table.missing)} grid "
        f"points, {table.core_seconds / 60:.1f} CPU minutes on {cpu} ({kernel}), run at nice "
        "10 one at a time beside other campaigns. Written by `studies/equilibrium/eos.py` "
        "from `results/equilibrium/runs/*.json`; the typed table is `eos.json` "
        "(`lucy_kappa.equilibrium.EosTable`).",
        "",
        "Columns: value +/- one standard error, the mean field [in brackets] (P = n^2/2 + n T, "
        "E/N = T + n/2, c_v = 1, (dP/dn)_T = n + T, (dP/dT)_n = n, c_p = 1 + T/(n + T), c^2 = "
        "n + 2T). c_v is the fluctuation route var(E)/(N T^2), which c_p and c^2 use; the slope "
        f"route d(E/N)/dT is beside it. Derivatives: local polynomials of degree "
        f"{table.fit_degree} through the {table.fit_points} grid points nearest in ln n or ln T "
        "(`equilibrium.local_slope`; the Birge factor where chi2/dof > 1). The mean field's "
        "finite-N correction, P_virial (1 - 1/N), is 0.2 % and is not applied.",
        "",
        "| n | T | P | E/N | c_v (fluct.) | c_v (slope) | (dP/dn)_T | (dP/dT)_n | c_p | c^2 |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for s in table.states:
        m = s.mean_field
        lines.append(
            f"| {s.n:g} | {s.T:g} | {fmt(s.pressure)} [{m.pressure:.4f}] | "
            f"{fmt(s.energy)} [{m.energy:.4f}] | {fmt(s.cv_fluctuation, 3)} | "
            f"{fmt(s.cv_slope and s.cv_slope.estimate(), 3)} | "
            f"{fmt(s.dP_dn and s.dP_dn.estimate(), 3)} [{m.dP_dn:.3f}] | "
            f"{fmt(s.dP_dT and s.dP_dT.estimate(), 3)} [{m.dP_dT:.3f}] | "
            f"{fmt(s.c_p, 3)} [{m.c_p:.3f}] | {fmt(s.c2, 3)} [{m.sound_speed_squared:.3f}] |")
    if table.missing:
        lines += ["", "Missing grid points (no finished run): "
                  + ", ".join(f"(n {n:g}, T {T:g})" for n, T in table.missing) + "."]
    warned = [s for s in table.states if s.warnings]
    lines += ["", "Runs with warnings: " + ("none" if not warned else "; ".join(
        f"n {s.n:g}, T {s.T:g}: {' '.join(s.warnings)}" for s in warned)) + "."]
    n_max, T_max = max(table.densities), max(table.temperatures)

    def cell(state):
        if state is None:
            return "-"
        n, T, P, U_s = state
        outside = " (outside the grid)" if n > n_max or T > T_max else ""
        return f"{n:.3f}, {T:.3f}, {P:.3f}, {U_s:.3f}{outside}"
    for (n0, T0), rows in hugoniots.items():
        lines += ["", f"## Rankine-Hugoniot end states from n0 = {n0:g}, T0 = {T0:g}", "",
                  "| u_p | mean field: n, T, P, U_s | measured EOS: n, T, P, U_s |",
                  "|---|---|---|"]
        lines += [f"| {u_p:g} | {cell(mf)} | {cell(measured)} |" for u_p, mf, measured in rows]
    if hugoniots:
        lines += ["", "The measured states use the mean field plus bicubic splines of the "
                  "measured P - P_mf and E/N - E_mf through the grid's means (none while the grid "
                  "has holes); outside the grid the deviations keep their value at its nearest "
                  "edge (an extrapolation)."]
    return "\n".join(lines) + "\n"


def main():
    args = STUDY.arguments(__doc__)
    results, folders, points = load(args.runs or STUDY.runs)
    densities, temperatures = grid_of(points)
    table = eos_table(results, densities, temperatures, folders=folders)
    OUT.mkdir(parents=True, exist_ok=True)
    table.write(OUT / "eos.json")
    measured = measured_eos(table)

    def mf_pressure(n, T):
        return mean_field_state(n, T).pressure

    def mf_energy(n, T):
        return mean_field_state(n, T).energy
    hugoniots = {initial: [(u_p, hugoniot(mf_pressure, mf_energy, u_p, *initial),
                            measured and hugoniot(*measured, u_p, *initial))
                           for u_p in PISTON_SPEEDS] for initial in INITIALS}
    figure(table, OUT / "eos.png")
    cpu, kernel = machine()
    (OUT / "eos.md").write_text(markdown(table, hugoniots, cpu, kernel))
    for s in table.states:
        print(f"n {s.n:g} T {s.T:g}: P {fmt(s.pressure)} (mf {s.mean_field.pressure:.4f}), "
              f"c_v {fmt(s.cv_fluctuation, 3)}, c_p {fmt(s.c_p, 3)}, c^2 {fmt(s.c2, 3)} "
              f"(mf {s.mean_field.sound_speed_squared:.3f})")
    print(f"{len(table.states)} states, {len(table.missing)} missing, "
          f"{table.core_seconds / 60:.1f} CPU minutes")


if __name__ == "__main__":
    main()
