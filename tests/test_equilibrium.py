"""analysis/lucy_kappa/equilibrium.py on synthetic series; the parameters of
inputs/equilibrium.in refused by name (EquilibriumParams and lucy-kappa run --deck equilibrium);
the equation-of-state table on the mean-field fluid; a short real run through the launcher that
resumes (slow, launcher)."""

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest
from conftest import CLI, run_command
from scipy import integrate

from lucy_kappa import equilibrium, records, theory
from lucy_kappa.equilibrium_params import EquilibriumParams
from lucy_kappa.kinds import deck_kind
from lucy_kappa.params import ParameterError
from lucy_kappa.stats import Estimate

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
    """The folders of the deck before it was a kind, which report.py still reads (run.py's
    campaign names its folders by equilibrium.equilibrium_point)."""
    run = study_script("report", monkeypatch)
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


# ---- the deck kind: parameters, registry, result

# 256 particles (L = 16): seconds per run
SMALL = {"T": "0.3", "L": "16", "n": "1.6", "equil": "20", "run": "200", "restart_every": "100"}


def params(**changes):
    return EquilibriumParams(**{name: EquilibriumParams.kinds()[name](value)
                                for name, value in dict(SMALL, out="x", **changes).items()})


@pytest.mark.parametrize("changes, expected", [
    ({"T": "0"}, "T (temperature) must be > 0"),
    ({"n": "-1"}, "n (number density) must be > 0"),
    ({"L": "0"}, "L (box side in lattice spacings) must be >= 1"),
    ({"L": "8"},
     "box side L n^(-1/2) = 8 x 1.6^(-1/2) = 6.325 must be at least 6.6 = 2 (h + skin)"),
    ({"L": "24", "n": "16"}, "box side L n^(-1/2) = 24 x 16^(-1/2) = 6 must be at least 6.6"),
    ({"tdamp": "0"}, "tdamp (Langevin damping time) must be > 0"),
    ({"tdamp": "0.001"}, "tdamp (0.001) must be at least one timestep"),
    ({"h": "0"}, "h (kernel range) must be > 0"),
    ({"dt": "-0.01"}, "dt must be > 0"),
    ({"dt": "0.2"}, "a thermal particle (5 sigma) would move"),
    ({"run": "0"}, "run must be > 0"),
    ({"sample": "0"}, "sample must be >= 1 step"),
    ({"sample": "7"}, "sample (7) must divide the 1000 steps of a block"),
    ({"skin": "0"}, "skin must be > 0"),
    ({"seed": "0"}, "seed must be an integer in [1, 2^30)"),
    ({"restart_every": "5"}, "restart_every (5.0) must be at least one block (10.0)"),
])
def test_bad_parameters_are_refused_by_name(changes, expected):
    with pytest.raises(ParameterError) as refused:
        params(**changes)
    assert expected in str(refused.value)


def test_warnings_name_a_short_equilibration_and_a_short_production():
    assert params().warnings() == []
    assert any("shorter than 10 Langevin damping times" in w
               for w in params(equil="5", tdamp="1").warnings())
    assert any("production block(s)" in w for w in params(run="50").warnings())


def test_derived_steps_and_box():
    d = params().derived
    assert (d.blocksteps, d.recordsteps, d.equilsteps, d.nsteps) == (1000, 10, 2000, 22000)
    assert d.atoms == 256 and d.area == pytest.approx(256 / 1.6)
    assert d.side == pytest.approx(16 / np.sqrt(1.6))
    # the committed scan's runs: equil 200 and run 8000 at dt = 0.01 are 820 000 steps
    assert params(equil="200", run="8000", dt="0.01").derived.nsteps == 820000


def test_the_registry_holds_the_kind_and_its_points_rule():
    kind = deck_kind("equilibrium")
    assert kind.params is EquilibriumParams and kind.result_type is equilibrium.EquilibriumResult
    assert kind.deck == "inputs/equilibrium.in" and kind.result_file == "equilibrium.json"
    spec = kind.point({"T": "0.07", "n": "1", "run": "2000", "L": "24", "tdamp": "1.0"})
    assert spec.name == "T0.07_L24_n1" and spec.variables["n"] == "1"
    assert spec.folder == "T0.07_L24_n1_h3_dt0.01_tdamp1_seed2024"
    assert kind.point({"T": "0.07", "n": "1.0", "run": "8000"}).folder == spec.folder
    with pytest.raises(ValueError, match="has no run"):
        kind.point({"T": "0.07", "n": "1"})


def synthetic_result(**changes):
    p = params()
    rng = np.random.default_rng(11)
    n, atoms = 4000, p.derived.atoms
    samples = equilibrium.Samples(kinetic=atoms * p.T + np.sqrt(atoms) * p.T * rng.normal(size=n),
                                  potential=np.full(n, 0.8 * atoms) + rng.normal(size=n),
                                  virial_pressure=np.full(n, 1.25) + 1e-3 * rng.normal(size=n))
    point = equilibrium.analyse(samples, p.T, atoms, p.derived.area)
    return dataclasses.replace(equilibrium.result_of(point, p), **changes)


def test_the_result_round_trips_through_json_and_names_its_state(tmp_path):
    r = synthetic_result()
    r.write(tmp_path / "equilibrium.json")
    assert equilibrium.EquilibriumResult.read(tmp_path / "equilibrium.json") == r
    assert json.loads((tmp_path / "equilibrium.json").read_text())["schema_version"] == 1
    assert r.production_time == pytest.approx(3999 * 10 * 0.01) and not r.warnings
    assert r.pressure_kinetic.value == pytest.approx(1.6 * 0.3, rel=0.01)
    assert "canonical T=0.3 n=1.6 L=16" in equilibrium.summary_line(r)


def test_a_thermostat_that_is_not_canonical_is_warned_about():
    r = synthetic_result(cv_kinetic_fluctuation=Estimate(0.8, 0.02))
    assert any("not canonical" in w for w in equilibrium.checks(r))


# ---- the equation of state on a grid

DENSITIES = (0.9, 1.0, 1.2, 1.4, 1.6, 1.8, 2.0, 2.2)
TEMPERATURES = (0.07, 0.15, 0.3, 0.54, 0.8)


def mean_field_result(n, T, error=1e-4):
    """An EquilibriumResult of the mean-field fluid at (n, T)."""
    m = equilibrium.mean_field_state(n, T)
    return dataclasses.replace(
        synthetic_result(), n=n, T=T, energy=Estimate(m.energy, error),
        pressure=Estimate(m.pressure, error), cv_fluctuation=Estimate(1.0, 0.02))


def test_the_table_of_the_mean_field_fluid_is_its_mean_field(tmp_path):
    """P = n^2/2 + n T and E/N = T + n/2 on the grid: every derivative, c_p and c^2 = n + 2 T
    come back, and the table round-trips through JSON."""
    results = [mean_field_result(n, T) for T in TEMPERATURES for n in DENSITIES
               if (n, T) != (2.2, 0.8)]
    table = equilibrium.eos_table(results, DENSITIES, TEMPERATURES)
    assert table.missing == ((2.2, 0.8),) and len(table.states) == 39
    for s in table.states:
        m = s.mean_field
        assert s.dP_dn.value == pytest.approx(m.dP_dn, rel=1e-6)
        assert s.dP_dT.value == pytest.approx(m.dP_dT, rel=1e-6)
        assert s.cv_slope.value == pytest.approx(1.0, rel=1e-6)
        assert s.c_p.value == pytest.approx(m.c_p, rel=1e-6)
        assert s.c2.value == pytest.approx(m.sound_speed_squared, rel=1e-6)
        assert 0 < s.c2.error < 0.05
    table.write(tmp_path / "eos.json")
    assert equilibrium.EosTable.read(tmp_path / "eos.json") == table
    assert json.loads((tmp_path / "eos.json").read_text())["schema_version"] == 1
    with pytest.raises(ValueError, match="two runs at n = 1, T = 0.07"):
        equilibrium.eos_table(results + [mean_field_result(1.0, 0.07)], DENSITIES, TEMPERATURES)


def test_the_mean_field_hugoniot_of_the_study(monkeypatch):
    """eos.py's Rankine-Hugoniot solver on the mean-field fluid: u_p = 1 from (1, 0.07) reaches
    n = 1.948, T = 0.373 (mass, momentum and energy balances hold)."""
    eos = study_script("eos", monkeypatch)

    def pressure(n, T):
        return equilibrium.mean_field_state(n, T).pressure

    def energy(n, T):
        return equilibrium.mean_field_state(n, T).energy
    n, T, P, U_s = eos.hugoniot(pressure, energy, 1.0, 1.0, 0.07)
    assert (n, T) == (pytest.approx(1.948, abs=1e-3), pytest.approx(0.373, abs=1e-3))
    assert n * (U_s - 1.0) == pytest.approx(U_s)
    assert P - pressure(1.0, 0.07) == pytest.approx(U_s * 1.0)
    assert energy(n, T) - energy(1.0, 0.07) == pytest.approx(
        0.5 * (P + pressure(1.0, 0.07)) * (1 - 1 / n))


# ---- the deck, through the launcher

def lucy_kappa_run(out, **variables):
    words = [f"{k}={v}" for k, v in dict(SMALL, **variables).items()]
    return run_command([*CLI, "run", "--deck", "equilibrium", f"out={out}", *words], timeout=300)


@pytest.mark.parametrize("changes, expected", [
    ({"T": "0"}, "T (temperature) must be > 0"),
    ({"n": "0"}, "n (number density) must be > 0"),
    ({"L": "6"}, "must be at least 6.6 = 2 (h + skin)"),
    ({"tdamp": "-1"}, "tdamp (Langevin damping time) must be > 0"),
])
def test_bad_parameters_are_refused_before_anything_runs(tmp_path, changes, expected):
    code, output = lucy_kappa_run(tmp_path / "r", **changes)
    assert code == 2, output
    assert expected in output
    assert "Traceback" not in output and not (tmp_path / "r").exists()


def test_bin_lucy_kappa_refuses_by_name(tmp_path):
    """The checkout's bin/lucy-kappa (the README's command): exit 2, the parameter named, no
    folder made."""
    code, output = run_command([str(REPO / "bin" / "lucy-kappa"), "run", "--deck", "equilibrium",
                                f"out={tmp_path / 'r'}", "T=0.07", "tdamp=0"])
    assert code == 2 and "tdamp (Langevin damping time) must be > 0, got 0.0" in output
    assert "Traceback" not in output and not (tmp_path / "r").exists()


def test_a_variable_of_another_deck_is_refused(tmp_path):
    code, output = run_command([*CLI, "run", "--deck", "equilibrium", f"out={tmp_path}/r",
                                "Lx=18"])
    assert code == 2 and "Lx is not a variable of inputs/equilibrium.in" in output
    assert not (tmp_path / "r").exists()


@pytest.mark.slow
@pytest.mark.launcher
def test_a_short_run_is_canonical_and_resumes(tmp_path):
    out = tmp_path / "eq"
    code, output = lucy_kappa_run(out)
    assert code == 0, output
    assert "canonical T=0.3 n=1.6 L=16, 200 time units" in output
    first = equilibrium.EquilibriumResult.read(out / "equilibrium.json")
    assert first.samples == 2001 and first.atoms == 256
    # the mean field P = n^2/2 + n T = 1.76 within 3 %, the kinetic part exactly n T
    assert first.pressure.value == pytest.approx(1.76, rel=0.03)
    assert first.kinetic.value == pytest.approx(0.3, rel=0.05)
    assert first.cv_kinetic_fluctuation.value == pytest.approx(1.0, abs=0.3)
    # a longer run resumes from the last restart: two segments, the records cover both
    code, output = lucy_kappa_run(out, run="300")
    assert code == 0, output
    meta = json.loads((out / "meta.json").read_text())
    assert meta["deck"] == "equilibrium" and len(meta["segments"]) == 2
    second_start = meta["segments"][1]["start_step"]
    assert second_start == 22000 and meta["finished_step"] == 32000
    assert (out / f"series.{second_start}.dat").exists()
    assert (out / f"energy.{second_start}.dat").exists()
    series = records.read_series(out, "series", equilibrium.SERIES_COLUMNS, 10)
    assert np.array_equal(series["step"], np.arange(10, 32001, 10))
    energy = records.read_series(out, "energy", equilibrium.ENERGY_COLUMNS, 1000)
    assert np.array_equal(energy["step"], np.arange(1000, 32001, 1000))
    second = equilibrium.EquilibriumResult.read(out / "equilibrium.json")
    assert second.samples == 3001 and second.production_time == pytest.approx(300)
    assert second == equilibrium.analyse_folder(out)
