"""analysis/lucy_kappa/equilibrium.py on synthetic series; no LAMMPS."""

from pathlib import Path

import numpy as np
import pytest
from scipy import integrate

from lucy_kappa import equilibrium, theory

REPO = Path(__file__).resolve().parents[1]


def ar1(rng, n, phi, sigma):
    """Stationary AR(1) series of standard deviation sigma and lag-1 correlation phi."""
    noise = rng.normal(0.0, sigma * np.sqrt(1.0 - phi * phi), n)
    x = np.empty(n)
    x[0] = rng.normal(0.0, sigma)
    for i in range(1, n):
        x[i] = phi * x[i - 1] + noise[i]
    return x


def test_fluctuation_cv_recovers_a_known_variance_with_a_fair_error():
    """var(E) / (N T^2) of correlated series: the error covers the truth about as it says."""
    rng = np.random.default_rng(7)
    N, T, cv = 576, 0.07, 1.2
    sigma = np.sqrt(cv * N) * T
    estimates = [equilibrium.fluctuation_cv(ar1(rng, 20000, 0.95, sigma), T, N)
                 for _ in range(40)]
    pulls = np.array([(e.value - cv) / e.error for e in estimates])
    assert abs(np.mean([e.value for e in estimates]) - cv) < 0.02
    assert 0.7 < np.std(pulls) < 1.4


def test_analyse_splits_the_pressure():
    """P_kin = 2 <K> / (d V) in 2d, P = P_kin + P_virial, energies per particle."""
    n = 64
    samples = equilibrium.Samples(kinetic=np.full(n, 50.0) + np.arange(n) % 2,
                                  potential=np.full(n, 200.0) + np.arange(n) % 3, virial_pressure=np.full(n, 0.4))
    point = equilibrium.analyse(samples, T=0.1, n_atoms=500, area=500.0)
    assert point.pressure_kinetic.value == pytest.approx(50.5 / 500.0)
    assert point.pressure.value == pytest.approx(50.5 / 500.0 + 0.4)
    assert point.energy.value == pytest.approx((50.5 + 200.0 + np.mean(np.arange(n) % 3)) / 500.0)
    assert point.potential.value == pytest.approx((200.0 + np.mean(np.arange(n) % 3)) / 500.0)


def test_local_slope_of_a_cubic_is_exact():
    T = np.array([0.03, 0.05, 0.07, 0.1, 0.15, 0.2])
    y = 0.4 + 1.2 * T + 3.0 * T ** 2 - 5.0 * T ** 3
    slope = equilibrium.local_slope(T, y, np.full(T.size, 1e-4), 0.07)
    assert slope.value == pytest.approx(1.2 + 6.0 * 0.07 - 15.0 * 0.07 ** 2, rel=1e-9)
    assert slope.temperatures == (0.03, 0.05, 0.07, 0.1, 0.15)
    assert slope.dof == 1 and slope.chi2 < 1e-12


def test_mean_field_values_follow_from_the_unit_integral():
    """In 2d the Lucy kernel integrates to 1 and r phi'(r) to -2 (= -d), which is what
    makes U/N = (N-1)/2V and P_virial V = N(N-1)/2V for uncorrelated pairs."""
    h = 3.0
    phi = lambda r: float(theory.lucy_potential(r, h))  # noqa: E731
    dphi = lambda r: (phi(r + 1e-6) - phi(r - 1e-6)) / 2e-6  # noqa: E731
    area_integral = integrate.quad(lambda r: phi(r) * 2 * np.pi * r, 0, h)[0]
    virial_integral = integrate.quad(lambda r: r * dphi(r) * 2 * np.pi * r, 1e-6, h - 1e-6)[0]
    assert area_integral == pytest.approx(1.0, rel=1e-8)
    assert virial_integral == pytest.approx(-2.0, rel=1e-5)
    assert equilibrium.mean_field_potential_energy(576, 576.0) == pytest.approx(575 / 1152)
    assert equilibrium.mean_field_virial_pressure(576, 576.0) == pytest.approx(576 * 575
                                                                               / (2 * 576.0**2))


def test_local_slope_error_grows_with_a_bad_fit():
    """A fit that misses its points (chi2 / dof > 1) widens the slope's error by sqrt(chi2/dof)."""
    T = np.array([0.03, 0.05, 0.07, 0.1, 0.15])
    y = 0.4 + 1.2 * T + np.array([0.0, 1e-3, -1e-3, 1e-3, 0.0])
    good = equilibrium.local_slope(T, y, np.full(T.size, 1.0), 0.07)
    bad = equilibrium.local_slope(T, y, np.full(T.size, 1e-5), 0.07)
    assert bad.chi2 / bad.dof > 1
    assert bad.error == pytest.approx(good.error * 1e-5 * np.sqrt(bad.chi2 / bad.dof))


def study_script(name, monkeypatch):
    """studies/equilibrium/<name>.py as a module (report.py imports run.py beside it)."""
    monkeypatch.syspath_prepend(str(REPO / "studies/equilibrium"))
    from conftest import load_study_script
    return load_study_script(f"studies/equilibrium/{name}.py")


def test_density_1_keeps_the_run_folder_names_and_the_committed_runs_match(monkeypatch):
    run = study_script("run", monkeypatch)
    point = {"T": 0.07, "L": 24.0, "n": 1.0, "dt": 0.01, "run": 8000.0, "equil": 200.0,
             "tdamp": 1.0, "seed": 2024.0}
    assert run.folder_name(point) == "T0.07_L24"
    assert run.folder_name(dict(point, n=0.95)) == "T0.07_L24_n0.95"
    older = {key: value for key, value in point.items() if key != "n"}  # before the n column
    runs = [{"n": 1.0, **older}]
    assert run.committed_run(point, runs) is not None
    assert run.committed_run(dict(point, n=1.05), runs) is None


def test_c_p_of_the_mean_field_fluid(monkeypatch):
    """Rows of the mean-field fluid, E/N = T + n/2 and P = n T + n^2/2: (dP/dn)_T = T + 1,
    (dP/dT)_n = 1 and c_p = 1 + T / (T + 1) at n = 1."""
    report = study_script("report", monkeypatch)

    def point(T, n):
        return {"T": T, "n": n, "energy": T + n / 2.0, "energy_err": 1e-4,
                "pressure": n * T + n * n / 2.0, "pressure_err": 1e-4}
    T0 = 0.49
    rows = ([point(T, 1.0) for T in (0.3, 0.4, 0.54, 0.7, 1.0)]
            + [point(T0, n) for n in (0.9, 0.95, 1.05, 1.1)])
    c = report.constant_pressure(rows, T0)
    assert c["dP_dn"]["value"] == pytest.approx(T0 + 1.0, rel=1e-9)
    assert c["dP_dn"]["densities"] == (0.9, 0.95, 1.05, 1.1)
    assert c["dP_dT"]["value"] == pytest.approx(1.0, rel=1e-9)
    assert c["c_v"][0] == pytest.approx(1.0, rel=1e-9)
    assert c["c_p"][0] == pytest.approx(1.0 + T0 / (T0 + 1.0), rel=1e-9)
    assert 0.0 < c["c_p"][1] < 0.01
