"""inputs/shock.in and lucy_kappa.shock: a plane shock against a reflecting wall.

The mean-field Hugoniot against its own jump conditions; the deck's refusals by name, through
the parameter type and through the launcher before anything runs; the local fields (the heat
flux in the flow's frame) against per-atom sums; the analysis on synthetic tanh shocks of
known speed and width; a short real run through the launcher (lucy-kappa run --deck shock):
Rankine-Hugoniot residuals and the resumed extension.
"""

import dataclasses
import json
import math
import re

import numpy as np
import pytest
from conftest import CLI, REPO_ROOT, run_command

from lucy_kappa import shock
from lucy_kappa.kinds import deck_kind
from lucy_kappa.params import FILE_VARIABLES, ParameterError
from lucy_kappa.shock_params import (MARGIN_H, ShockParams, mean_field_energy,
                                     mean_field_hugoniot, mean_field_pressure,
                                     mean_field_sound_speed)

# 4800 particles (240 x 20), 90 time units: seconds per run
SMALL = {"T0": "0.07", "u_p": "0.5", "Lx": "240", "Ly": "20", "equil": "10", "run": "80",
         "restart_every": "20"}


def params(**changes):
    return ShockParams(**{name: ShockParams.kinds()[name](value)
                          for name, value in dict(SMALL, out="x", **changes).items()})


# ---- the mean-field equation of state and Hugoniot

@pytest.mark.parametrize("u_p", [0.1, 0.5, 1.5])
def test_the_mean_field_hugoniot_meets_its_jump_conditions(u_p):
    h = mean_field_hugoniot(1.0, 0.07, u_p)
    assert h.c0 == pytest.approx(math.sqrt(2 * 0.07 + 1.0))
    # the gamma = 2 polytrope: P = rho e on both sides; T1 from e1
    assert h.P1 == pytest.approx(h.rho1 * h.e1)
    assert h.P1 == pytest.approx(mean_field_pressure(h.rho1, h.T1))
    assert h.e1 == pytest.approx(mean_field_energy(h.rho1, h.T1))
    residuals = shock.rankine_hugoniot(1.0, h.rho1, mean_field_pressure(1.0, 0.07), h.P1,
                                       mean_field_energy(1.0, 0.07), h.e1, h.U_s, u_p)
    assert np.allclose(residuals, 0.0, atol=1e-12)
    assert h.U_s > h.c0 and h.U_s - u_p < mean_field_sound_speed(h.rho1, h.T1)
    assert h.T1 > 0.07 and 1.0 < h.rho1 < 3.0  # at most (gamma + 1) / (gamma - 1)
    # a weak shock is a sound wave
    assert mean_field_hugoniot(1.0, 0.07, 1e-8).U_s == pytest.approx(h.c0)


# ---- the parameters

def test_the_deck_is_its_types_defaults():
    lines = (REPO_ROOT / "inputs" / "shock.in").read_text().splitlines()
    found = [m for m in (re.match(r"^variable\s+(\w+)\s+index\s+(\S+)", line) for line in lines)
             if m]
    assert [m[1] for m in found if m[1] not in FILE_VARIABLES] == list(ShockParams.names())
    defaults = ShockParams.defaults()
    assert defaults["out"] is None and defaults["T0"] == 0.07 and defaults["Lx"] == 600
    assert all(ShockParams.help().values())
    d = params().derived
    assert (d.atoms, d.blocksteps, d.nrepeat, d.equilsteps, d.nsteps) == (4800, 50, 10, 500, 4500)
    assert d.meeting_time == pytest.approx(240 / (d.U_s + d.c0))
    assert set(d.deck_variables()) == {"nsteps", "equilsteps", "blocksteps", "nrepeat",
                                       "restartsteps", "dumpsteps", "front_speed", "Lx", "Ly",
                                       "skin"}
    # no atom dumps unless asked; dump_every in whole blocks
    assert defaults["dump_every"] == 0 and d.dumpsteps == 0
    assert params(dump_every="250").derived.dumpsteps == 250


@pytest.mark.parametrize("changes, expected", [
    ({"u_p": "0"}, "u_p (piston speed) must be > 0, got 0.0"),
    ({"u_p": "-0.5"}, "u_p (piston speed) must be > 0, got -0.5"),
    ({"T0": "0"}, "T0 (temperature ahead of the shock) must be > 0"),
    ({"run": "150"}, "box too short: Lx = 240 with run = 150"),
    ({"Lx": "100"}, "box too short: Lx = 100 with run = 80"),
    ({"binwidth": "100"}, "binwidth = 100.0 must be in (0, Lx / 4 = 60]"),
    ({"binwidth": "0.7"}, "binwidth 0.7 must divide the box length Lx = 240"),
    ({"Ly": "6"}, "box side Ly = 6 is below"),
    ({"sample": "7"}, "sample (7) must divide the 50 steps of a block"),
    ({"dt": "0.2"}, "more than h / 10; choose a smaller dt"),
    ({"dump_every": "-1"}, "dump_every (steps between dumps of the atoms near the front; 0 = "
                           "none) must be >= 0, got -1"),
])
def test_bad_parameters_are_refused_by_name(changes, expected):
    with pytest.raises(ParameterError, match=re.escape(expected)):
        params(**changes)


def test_the_box_rule_is_the_kinematics_of_the_rarefaction():
    """The rarefaction's head leaves xhi at -(u_p + c0), the shock the wall at U_s - u_p: the
    largest run leaves the head MARGIN_H h ahead of the front, and the refusal says which Lx
    serves the run asked."""
    p = params()
    h = p.hugoniot()
    usable = p.usable_time()
    front = (h.U_s - p.u_p) * usable
    head = p.Lx - (p.u_p + h.c0) * usable
    assert head - front == pytest.approx(MARGIN_H * p.h)
    assert params(run=str(usable * 0.999)).run < usable
    with pytest.raises(ParameterError) as refused:
        params(run="100")
    wanted = math.ceil(100 * (h.U_s + h.c0) + MARGIN_H * p.h)
    assert f"give Lx >= {wanted}" in str(refused.value)
    params(run="100", Lx=str(wanted))


# ---- the local fields

def test_the_heat_flux_is_the_energy_flux_of_the_peculiar_velocities():
    """local_fields from the per-atom means the deck records equals the sums over the atoms of
    a bin with their velocities taken relative to the bin's mean."""
    rng = np.random.default_rng(5)
    n_atoms, area = 40, 40.0 / 1.3
    v = rng.normal(size=(n_atoms, 2)) * [0.3, 0.25] + [-0.4, 0.05]
    pe = rng.uniform(0.3, 0.6, n_atoms)
    W = rng.normal(size=(n_atoms, 2, 2)) * 0.1 + 0.5 * np.eye(2)
    W[:, 1, 0] = W[:, 0, 1]
    m = {"density": n_atoms / area, "vx": v[:, 0].mean(), "vy": v[:, 1].mean(),
         "vx2": (v[:, 0] ** 2).mean(), "vy2": (v[:, 1] ** 2).mean(),
         "vxvy": (v[:, 0] * v[:, 1]).mean(), "vx3": (v[:, 0] ** 3).mean(),
         "vxvy2": (v[:, 0] * v[:, 1] ** 2).mean(), "pe": pe.mean(), "Wxx": W[:, 0, 0].mean(),
         "Wyy": W[:, 1, 1].mean(), "Wxy": W[:, 0, 1].mean(), "pevx": (pe * v[:, 0]).mean(),
         "Wxxvx": (W[:, 0, 0] * v[:, 0]).mean(), "Wxyvy": (W[:, 0, 1] * v[:, 1]).mean()}
    f = shock.local_fields(m)
    corrected = shock.local_fields(m, bin_area=area)
    # Bessel's factor on the temperatures, the pressures' and energy's kinetic parts; q_x as is
    factor = n_atoms / (n_atoms - 1)
    assert corrected["T_xx"] == pytest.approx(f["T_xx"] * factor)
    assert corrected["T_yy"] == pytest.approx(f["T_yy"] * factor)
    assert corrected["P_xx"] - f["P_xx"] == pytest.approx(f["density"] * f["T_xx"] / (n_atoms - 1))
    assert corrected["energy"] - f["energy"] == pytest.approx(
        0.5 * (f["T_xx"] + f["T_yy"]) / (n_atoms - 1))
    assert corrected["q_x"] == f["q_x"]
    c = v - v.mean(axis=0)
    q_x = (np.sum((0.5 * (c**2).sum(axis=1) + pe) * c[:, 0])
           + np.sum(W[:, 0, 0] * c[:, 0] + W[:, 0, 1] * c[:, 1])) / area
    assert f["q_x"] == pytest.approx(q_x, rel=1e-10, abs=1e-12)
    assert f["P_xx"] == pytest.approx((np.sum(c[:, 0] ** 2) + W[:, 0, 0].sum()) / area)
    assert f["P_yy"] == pytest.approx((np.sum(c[:, 1] ** 2) + W[:, 1, 1].sum()) / area)
    assert f["T_xx"] == pytest.approx(np.mean(c[:, 0] ** 2))
    assert f["energy"] == pytest.approx(np.mean(0.5 * (c**2).sum(axis=1) + pe))
    # an empty bin has no fields
    empty = shock.local_fields({**m, "density": 0.0})
    assert empty["density"] == 0.0 and np.isnan(empty["T_xx"]) and np.isnan(empty["q_x"])


def test_bin_temperatures_are_not_low_by_T_over_N():
    """Gaussian atoms of temperature T streaming at -u_p through bins of N = 30 atoms (the
    samples of a block hold the same atoms): the bin's <v^2> - <v>^2 reads T (1 - 1/N); the
    fields read T, and the stream's q_x reads 0, to well inside the old bias T / N."""
    rng = np.random.default_rng(11)
    T, N, bins, u_p = 0.07, 30, 20000, 0.5
    v = rng.normal(size=(bins, N, 2)) * math.sqrt(T) + [-u_p, 0.0]
    zero = np.zeros(bins)
    m = {"density": np.full(bins, 1.0), "vx": v[..., 0].mean(1), "vy": v[..., 1].mean(1),
         "vx2": (v[..., 0] ** 2).mean(1), "vy2": (v[..., 1] ** 2).mean(1),
         "vxvy": (v[..., 0] * v[..., 1]).mean(1), "vx3": (v[..., 0] ** 3).mean(1),
         "vxvy2": (v[..., 0] * v[..., 1] ** 2).mean(1), "pe": zero + 0.5, "Wxx": zero + 0.5,
         "Wyy": zero + 0.5, "Wxy": zero, "pevx": 0.5 * v[..., 0].mean(1),
         "Wxxvx": 0.5 * v[..., 0].mean(1), "Wxyvy": zero}
    f = shock.local_fields(m, bin_area=float(N))   # density 1: N atoms in the bin
    error = T * math.sqrt(2.0 / (bins * N))        # of a mean of squares of Gaussians
    for name in ("T_xx", "T_yy"):
        assert abs(np.mean(f[name]) - T) < 4 * error < 0.25 * T / N, name
        raw = np.mean(shock.local_fields(m)[name])
        assert abs(raw - T * (1 - 1 / N)) < 4 * error
    assert np.mean(f["P_xx"]) == pytest.approx(T + 0.5, abs=4 * error)
    assert np.mean(f["energy"]) == pytest.approx(T + 0.5, abs=4 * error)
    assert abs(np.mean(f["q_x"])) < 4 * T**1.5 * math.sqrt(6.0 / (bins * N))


# ---- the analysis on synthetic shocks

def synthetic(p, length, noise=0.0, seed=1):
    """The records of a tanh shock of half-width `length` between the mean-field states,
    moving at the mean-field lab speed U_s - u_p from x = 2 at the start of production (the
    fluid ahead at -u_p, behind at rest), with Gaussian velocities and the mean-field
    potential energy and virial; noise: Gaussian noise on the density and velocity."""
    d = p.derived
    hug = mean_field_hugoniot(1.0, p.T0, p.u_p)
    x = np.arange(p.binwidth / 2, p.Lx, p.binwidth)
    steps = np.arange(1, d.nsteps // d.blocksteps + 1) * d.blocksteps
    t_mid = (steps - d.equilsteps) * p.dt - p.block / 2
    front = 2.0 + (hug.U_s - p.u_p) * t_mid
    behind = 0.5 * (1 - np.tanh((x[None, :] - front[:, None]) / length))
    rng = np.random.default_rng(seed)
    rho = 1.0 + (hug.rho1 - 1.0) * behind + noise * rng.normal(size=behind.shape)
    ux = -p.u_p * (1 - behind) + noise * rng.normal(size=behind.shape)
    T = p.T0 + (hug.T1 - p.T0) * behind
    at_rest = steps <= d.equilsteps
    ux[at_rest], rho[at_rest], T[at_rest] = 0.0, 1.0, p.T0
    zero = np.zeros_like(ux)
    # the bin's atoms about their own mean velocity: T (1 - 1/N), N = rho Ly b atoms
    T = T * (1.0 - 1.0 / (rho * p.Ly * p.binwidth))
    moments = {"density": rho, "vx": ux, "vy": zero, "vx2": ux**2 + T, "vy2": T, "vxvy": zero,
               "vx3": ux**3 + 3 * ux * T, "vxvy2": ux * T, "pe": rho / 2, "Wxx": rho / 2,
               "Wyy": rho / 2, "Wxy": zero, "pevx": rho / 2 * ux, "Wxxvx": rho / 2 * ux,
               "Wxyvy": zero}
    return shock.Profiles(steps=steps, x=x, moments=moments), hug


@pytest.fixture(scope="module")
def exact_shock():
    p = ShockParams(out="x", Lx=300, run=100, equil=10)
    profiles, hug = synthetic(p, 3.0)
    return p, hug, shock.analyse(profiles, None, p)


def test_a_tanh_shock_has_its_speed_widths_and_states(exact_shock):
    p, hug, r = exact_shock
    assert r.U_s.value == pytest.approx(hug.U_s, rel=1e-4)
    assert r.front_speed.value == pytest.approx(hug.U_s - p.u_p, rel=1e-3)
    assert r.mach.value == pytest.approx(hug.U_s / hug.c0, rel=1e-4)
    # tanh((xi - xi0) / l): 10-90 % width 2 atanh(0.8) l, maximum gradient and tanh widths 2 l
    assert r.widths.ten_ninety.value == pytest.approx(2 * math.atanh(0.8) * 3.0, rel=0.005)
    assert r.widths.max_gradient.value == pytest.approx(6.0, rel=0.015)
    assert r.widths.tanh.value == pytest.approx(6.0, rel=0.005)
    assert abs(r.widths.tanh_center) < 0.01
    assert r.upstream.density.value == pytest.approx(1.0, abs=1e-4)
    assert r.downstream.density.value == pytest.approx(hug.rho1, rel=1e-4)
    assert r.downstream.velocity.value == pytest.approx(p.u_p, rel=1e-4)
    assert r.upstream.velocity.value == pytest.approx(0.0, abs=1e-4)
    assert r.downstream.T_xx.value == pytest.approx(hug.T1, rel=1e-4)
    assert r.downstream.P_xx.value == pytest.approx(hug.P1, rel=1e-4)
    assert r.downstream.energy.value == pytest.approx(hug.e1, rel=1e-4)
    assert r.downstream.T_yy.value == pytest.approx(hug.T1, rel=1e-4)
    assert r.upstream.T_xx.value == pytest.approx(p.T0, rel=1e-4)
    for name in ("mass", "momentum", "energy"):
        assert abs(getattr(r.rankine_hugoniot, name).value) < 1e-3, name
        assert abs(getattr(r.rankine_hugoniot_piston, name).value) < 1e-3, name
    assert r.rankine_hugoniot.du == pytest.approx(p.u_p, rel=1e-4)
    # Gaussian velocities at the local flow carry no heat
    assert max(abs(q) for q in r.profiles["q_x"] if q is not None) < 1e-12
    assert r.usable.blocks > 80 and r.usable.windows == 4 and not r.warnings
    # the usable blocks start where the front is MIN_FRONT_H h from the wall
    usable_t = [t for t, u in zip(r.trajectory["t"], r.trajectory["usable"]) if u]
    assert usable_t[0] == r.usable.t_start and usable_t[-1] == r.usable.t_end
    assert 2.0 + (hug.U_s - p.u_p) * r.usable.t_start >= shock.MIN_FRONT_H * p.h


def test_the_rarefactions_head_ends_the_usable_blocks():
    """A head faster than the mean-field estimate u_p + c0 (here 3 against 1.57), found in the
    flow velocity: the blocks in which it comes within MIN_AHEAD_H h of the front are left out,
    and its speed is measured."""
    p = ShockParams(out="x", Lx=300, run=100, equil=10)
    profiles, hug = synthetic(p, 3.0)
    t_end = (profiles.steps - p.derived.equilsteps) * p.dt
    head = np.where(t_end > 0, p.Lx - 3.0 * t_end, np.inf)
    # the fan: the stream slowed from -u_p to rest over 5 bins behind the head
    slowed = np.clip((profiles.x[None, :] - head[:, None]) / 5.0, 0.0, 1.0)
    profiles.moments["vx"][:] = profiles.moments["vx"] * (1.0 - slowed)
    r = shock.analyse(profiles, None, p)
    assert r.usable.head_speed == pytest.approx(p.u_p + hug.c0)
    assert r.usable.head_speed_detected == pytest.approx(3.0, rel=0.01)
    # the front (2 + 1.007 t) and the head (300 - 3 t) are 3 h apart near t = 72
    assert 68 < r.usable.t_end < 73
    for t, x, usable, found in zip(r.trajectory["t"], r.trajectory["x_front"],
                                   r.trajectory["usable"], r.trajectory["head"]):
        assert not usable or found - x >= shock.MIN_AHEAD_H * p.h


def test_rankine_hugoniot_takes_the_measured_velocity_jump():
    """The shocked fluid still drifts at 0.05 towards the wall (the stream at -u_p - 0.05
    behind, the whole pattern moving with it): the jump conditions hold with the measured
    velocities and miss by the drift with the piston's u_p."""
    p = ShockParams(out="x", Lx=300, run=100, equil=10)
    profiles, hug = synthetic(p, 3.0)
    drift = 0.05
    prod = profiles.steps > p.derived.equilsteps
    profiles.moments["vx"][prod] -= drift
    m = profiles.moments
    T = m["vy2"]
    ux = m["vx"]
    m["vx2"][:], m["vx3"][:], m["vxvy2"][:] = ux**2 + T, ux**3 + 3 * ux * T, ux * T
    m["pevx"][:], m["Wxxvx"][:] = m["pe"] * ux, m["Wxx"] * ux
    # the front moves at D - drift in the lab: the measured U_s = D + u_p is low by drift
    x0 = profiles.x
    t_mid = (profiles.steps - p.derived.equilsteps) * p.dt - p.block / 2
    for name, value in m.items():
        for b in np.flatnonzero(prod):
            value[b] = np.interp(x0 + drift * t_mid[b], x0, value[b])
    r = shock.analyse(profiles, None, p)
    assert r.U_s.value == pytest.approx(hug.U_s - drift, abs=2e-3)
    assert r.rankine_hugoniot.du == pytest.approx(p.u_p, abs=2e-3)
    assert r.rankine_hugoniot.U == pytest.approx(hug.U_s, abs=2e-3)
    for name in ("mass", "momentum"):
        assert abs(getattr(r.rankine_hugoniot, name).value) < 3e-3, name
        assert abs(getattr(r.rankine_hugoniot_piston, name).value) > 0.01, name


def test_noisy_shocks_are_covered_by_their_errors():
    p = ShockParams(out="x", Lx=300, run=100, equil=10)
    inside, total = 0, 0
    for seed in range(4):
        profiles, hug = synthetic(p, 3.0, noise=0.01, seed=seed)
        r = shock.analyse(profiles, None, p)
        for estimate, truth in ((r.U_s, hug.U_s), (r.downstream.density, hug.rho1),
                                (r.widths.tanh, 6.0), (r.widths.ten_ninety, 6.59)):
            assert 0 < estimate.error < 0.05 * truth
            inside += abs(estimate.value - truth) < 3 * estimate.error
            total += 1
    assert inside >= total - 2


def test_widths_against_the_jump_do_not_depend_on_the_plateaus_window():
    """A tanh front with a precursor ahead (excess 0.1 exp(-xi / 40) beyond the front): the
    plateaus of a narrow window hold the precursor and their widths shrink with the window;
    against the jump's end states (rho0 = 1, rho1 from the mass balance) they do not."""
    p = ShockParams(out="x", Lx=600, run=100, equil=10)
    profiles, hug = synthetic(p, 3.0)
    t_mid = (profiles.steps - p.derived.equilsteps) * p.dt - p.block / 2
    ahead = profiles.x[None, :] - (2.0 + (hug.U_s - p.u_p) * t_mid)[:, None]
    produced = (profiles.steps > p.derived.equilsteps)[:, None]
    # the precursor rises with the tanh's own front, so that the profile stays smooth
    rise = 0.5 * (1.0 + np.tanh(ahead / 3.0))
    profiles.moments["density"][:] += np.where(
        produced, 0.1 * rise * np.exp(-np.maximum(ahead, 0.0) / 40.0), 0.0)
    narrow, wide = (shock.analyse(profiles, None, p, window=w) for w in (30.0, 200.0))
    assert narrow.widths.ten_ninety.value < 0.8 * wide.widths.ten_ninety.value
    j_narrow = shock.jump_widths(narrow, hug.U_s)
    j_wide = shock.jump_widths(wide, hug.U_s)
    assert j_narrow.rho1 == pytest.approx(hug.rho1, rel=1e-9)
    assert j_narrow.max_gradient == pytest.approx(j_wide.max_gradient, rel=0.01)
    assert j_narrow.ten_ninety == pytest.approx(j_wide.ten_ninety, rel=0.01)
    assert j_wide.ten_ninety > wide.widths.ten_ninety.value > narrow.widths.ten_ninety.value
    # a window that does not reach 10 % of the jump ahead gives no 10-90 % width
    assert shock.jump_widths(shock.analyse(profiles, None, p, window=20.0),
                             hug.U_s).ten_ninety is None


def test_time_windows_are_analysed_each_on_its_own():
    p = ShockParams(out="x", Lx=300, run=100, equil=10)
    profiles, hug = synthetic(p, 3.0)
    windows = shock.analyse_in_windows(profiles, p, [0.0, 10.0, 55.0, 100.0])
    assert [(w.t_from, w.t_to) for w in windows] == [(0.0, 10.0), (10.0, 55.0), (55.0, 100.0)]
    assert windows[0].result is None and "usable blocks" in windows[0].error
    for w in windows[1:]:
        assert w.t_from < w.result.usable.t_start and w.result.usable.t_end < w.t_to
        assert w.result.U_s.value == pytest.approx(hug.U_s, rel=1e-3)
        assert w.result.widths.tanh.value == pytest.approx(6.0, rel=0.01)


def test_too_few_usable_blocks_are_refused_by_name():
    p = ShockParams(out="x", Lx=300, run=10, equil=10)
    profiles, _ = synthetic(p, 3.0)
    with pytest.raises(shock.records.RecordError, match="usable blocks"):
        shock.analyse(profiles, None, p)


def test_shock_json_reads_back_as_the_result(tmp_path, exact_shock):
    _, _, r = exact_shock
    r = dataclasses.replace(r, wall_seconds=1.5, mpi_ranks=(1,), kernels=("k",))
    r.write(tmp_path / "shock.json")
    assert shock.ShockResult.read(tmp_path / "shock.json") == r
    data = json.loads((tmp_path / "shock.json").read_text())
    assert data["schema_version"] == 2 and data["deck"] == "shock"
    assert set(data["profiles"]) == {"xi", "blocks", *shock.PROFILE_FIELDS}
    assert "shock: U_s = " in shock.summary_line(r)


def test_the_registry_holds_the_kind_and_its_points_rule():
    kind = deck_kind("shock")
    assert kind.params is ShockParams and kind.result_type is shock.ShockResult
    assert kind.deck == "inputs/shock.in" and kind.result_file == "shock.json"
    spec = kind.point({"T0": "0.07", "u_p": "0.5", "Lx": "600", "run": "200", "seed": "7"})
    assert spec.name == "T0.07_up0.5_Lx600_seed7"
    assert spec.folder == "T0.07_up0.5_Lx600_Ly30_seed7"
    assert spec.variables == {"T0": "0.07", "u_p": "0.5", "Lx": "600", "run": "200",
                              "seed": "7"}
    assert spec.labels == {"T0": "0.07", "u_p": "0.5", "Lx": "600", "Ly": "30", "seed": "7"}
    assert kind.point({"T0": "0.07", "u_p": "1", "Lx": "900", "run": "200", "Ly": "120",
                       "dt": "0.01"}).folder == "T0.07_up1_Lx900_Ly120_seed2024_dt0.01"
    assert kind.point({"T0": "0.07", "u_p": "1", "Lx": "900", "run": "200", "Ly": "120"}
                      ).name == "T0.07_up1_Lx900_seed2024_Ly120"
    assert kind.point({"T0": "0.07", "u_p": "1", "Lx": "900", "run": "200", "Ly": "30"}
                      ).name == "T0.07_up1_Lx900_seed2024"
    with pytest.raises(ValueError, match="has no run"):
        kind.point({"T0": "0.07", "u_p": "0.5", "Lx": "600"})


# ---- the deck, through the launcher

def lucy_kappa_run(out, **variables):
    words = [f"{k}={v}" for k, v in dict(SMALL, **variables).items()]
    return run_command([*CLI, "run", "--deck", "shock", f"out={out}", *words], timeout=300)


@pytest.mark.parametrize("changes, expected", [
    ({"u_p": "0"}, "u_p (piston speed) must be > 0"),
    ({"run": "150"}, "box too short: Lx = 240 with run = 150"),
    ({"binwidth": "120"}, "binwidth = 120.0 must be in (0, Lx / 4 = 60]"),
])
def test_bad_parameters_are_refused_before_anything_runs(tmp_path, changes, expected):
    code, output = lucy_kappa_run(tmp_path / "r", **changes)
    assert code == 2, output
    assert f"lucy-kappa: error: {expected}" in output
    assert "Traceback" not in output and not (tmp_path / "r").exists()


def test_a_variable_of_another_deck_is_refused(tmp_path):
    code, output = run_command([*CLI, "run", "--deck", "shock", f"out={tmp_path}/r", "N=18"])
    assert code == 2 and "N is not a variable of inputs/shock.in but of inputs/kappa.in" in output


@pytest.mark.slow
@pytest.mark.launcher
def test_a_short_shock_meets_rankine_hugoniot_and_resumes(tmp_path):
    out = tmp_path / "shock"
    code, output = lucy_kappa_run(out, run="40", dump_every="250")
    assert code == 0, output
    assert "shock: U_s = " in output and "Lx x Ly = 240 x 20" in output
    first = shock.ShockResult.read(out / "shock.json")
    assert first.usable.t_end == 39.5
    # the dump: every 250 steps from step 0, the atoms from 10 h behind to 25 h ahead of the
    # mean-field front only
    frames = shock.read_dump_frames(out / "traj.0.lammpstrj")
    assert [step for step, _ in frames] == list(range(0, 2501, 250))
    d = params().derived
    for step, rows in frames[3:]:
        front = (step - d.equilsteps) * 0.02 * (d.U_s - 0.5)
        assert rows[:, 0].min() >= front - 30 - 1e-6 and rows[:, 0].max() <= front + 75 + 1e-6
        assert 0.5 * 105 * 20 < len(rows) < 1.5 * 105 * 20
    found = shock.velocity_distribution(out, first, [(0.0, 10.0), (10.0, 30.0)])
    assert all(f.samples > 100 and f.frames >= 3 for f in found)
    # the fluid well ahead is the stream at rest in its own frame
    assert abs(found[1].mean) < 0.1 and 0.03 < found[1].T_xx < 0.12
    # a longer run extends the folder from its last restart file: the result covers both
    code, output = lucy_kappa_run(out)
    assert code == 0, output
    meta = json.loads((out / "meta.json").read_text())
    assert meta["deck"] == "shock" and [s["start_step"] for s in meta["segments"]] == [0, 2500]
    profiles, energy, p, _ = shock.load_folder(out)
    assert np.array_equal(profiles.steps, np.arange(1, 91) * 50)
    r = shock.ShockResult.read(out / "shock.json")
    assert r.trajectory["t"][-1] == 79.5 and r.usable.t_end == 79.5
    assert r.usable.blocks > first.usable.blocks
    # the stream was added once: the fluid ahead moves at -u_p, the shocked fluid is at rest
    assert abs(r.upstream.velocity.value) < 0.05 and abs(r.downstream.velocity.value - 0.5) < 0.05
    # NVE between reflecting walls: the energy stays (the stream added twice would be 1.8 T0
    # per atom)
    assert abs(r.energy_drift_per_atom) < shock.MAX_DRIFT_PER_ATOM
    # the shock moves near the mean-field speed; the jump conditions hold within a few %
    assert abs(r.U_s.value - r.U_s_mean_field) < max(0.1 * r.U_s_mean_field, 3 * r.U_s.error)
    assert r.upstream.density.value == pytest.approx(1.0, abs=0.03)
    for name in ("mass", "momentum", "energy"):
        residual = getattr(r.rankine_hugoniot, name)
        assert abs(residual.value) < max(0.1, 3 * residual.error), (name, residual)
    assert r.widths.max_gradient.value > 0 and r.widths.ten_ninety.value > 0


# ---- behind and ahead of the front

def profiled(result, **fields):
    """result with its profiles' fields replaced (arrays over its xi)."""
    profiles = dict(result.profiles)
    profiles.update({name: [float(v) for v in value] for name, value in fields.items()})
    return dataclasses.replace(result, profiles=profiles)


def test_the_anisotropy_behind_the_front_decays_at_its_length(exact_shock):
    p, hug, r = exact_shock
    xi = np.array(r.profiles["xi"])
    T_yy = np.array(r.profiles["T_yy"])
    peak_at, length, peak = -1.0, 7.0, 0.03
    delta = np.where(xi <= peak_at, peak * np.exp((xi - peak_at) / length),
                     peak * np.exp(-(xi - peak_at) ** 2 / 4.0))
    a = shock.anisotropy(profiled(r, T_xx=T_yy + delta))
    assert a.peak == pytest.approx(peak, rel=1e-3) and a.peak_at == peak_at
    assert a.decay_length == pytest.approx(length, rel=0.02)
    w1 = r.rankine_hugoniot.U - r.rankine_hugoniot.du
    assert a.decay_time == pytest.approx(length / w1, rel=0.02)
    assert abs(a.downstream) < 1e-3
    # none: no decay length
    assert shock.anisotropy(profiled(r, T_xx=T_yy)).peak == pytest.approx(0.0, abs=1e-12)


def test_the_precursor_reaches_as_far_as_its_excess_stands_above_the_noise(exact_shock):
    p, hug, r = exact_shock
    xi = np.array(r.profiles["xi"])
    rng = np.random.default_rng(3)
    noise = 0.001 * rng.normal(size=xi.size)
    # T_xx ahead: T0 plus a tail 0.01 exp(-xi / 10): above 2 sigma = 0.002 to xi = 10 ln 5
    tail = np.where(xi > 0, 0.01 * np.exp(-xi / 10.0), 0.0)
    T_xx = np.where(xi > 0, p.T0 + tail + noise, np.array(r.profiles["T_xx"]))
    # the tanh's density, jump 0.5 and l = 3, with noise 0.002: its excess 0.5 exp(-2 xi / 3)
    # falls below 2 sigma at xi = 1.5 ln 125
    density = np.array(r.profiles["density"]) + 0.002 * rng.normal(size=xi.size)
    found = {f.field: f for f in shock.precursor(profiled(r, T_xx=T_xx, density=density))}
    assert found["T_xx"].sigma == pytest.approx(0.001, rel=0.3)
    assert found["T_xx"].reach == pytest.approx(10 * math.log(5), abs=3.0)
    assert found["density"].reach == pytest.approx(1.5 * math.log(0.5 * (hug.rho1 - 1) / 0.004),
                                                   abs=2.0)


def with_precursor(profiles, p, hug, length, growth, excess=0.3):
    """The synthetic shock's records with T_xx raised by `excess` from the front to
    `length` + growth t ahead of it (time t after the stream started)."""
    d = p.derived
    t_mid = (profiles.steps - d.equilsteps) * p.dt - p.block / 2
    front = 2.0 + (hug.U_s - p.u_p) * t_mid
    edge = front + length + growth * np.clip(t_mid, 0.0, None)
    x = profiles.x[None, :]
    inside = (x > front[:, None]) & (x < edge[:, None]) & (t_mid[:, None] > 0)
    return dataclasses.replace(profiles, moments=dict(
        profiles.moments, vx2=profiles.moments["vx2"] + excess * inside))


@pytest.mark.parametrize("growth", [0.0, 1.0])
def test_the_precursor_edge_runs_ahead_of_the_front_as_fast_as_it_grows(growth):
    """A precursor of fixed length moves with the front; one that grows by `growth` length
    per time unit has an edge that much faster (within the coarse bins' 30), and runs away."""
    p = ShockParams(out="x", Lx=1500, run=300, equil=10)
    profiles, hug = synthetic(p, 3.0)
    r = shock.precursor_edge(with_precursor(profiles, p, hug, 60.0, growth), p)
    lab_speed = hug.U_s - p.u_p
    assert r.front_speed.value == pytest.approx(lab_speed, rel=0.02)
    assert r.edge_speed.value == pytest.approx(lab_speed + growth, abs=0.1)
    assert r.runaway is (growth > 0)
    assert max(r.peak) == pytest.approx(0.3, rel=0.05)


@pytest.mark.parametrize("run, growth", [(300, None), (20, 1.0)])
def test_no_precursor_or_too_short_a_run_is_refused_by_name(run, growth):
    """Without a precursor (T_xx = T_yy everywhere) there is no edge; in 20 time units too
    few groups of blocks."""
    p = ShockParams(out="x", Lx=1500, run=run, equil=10)
    profiles, hug = synthetic(p, 3.0)
    if growth is not None:
        profiles = with_precursor(profiles, p, hug, 60.0, growth)
    with pytest.raises(shock.records.RecordError, match="precursor edge"):
        shock.precursor_edge(profiles, p)


def test_a_bimodal_velocity_distribution_is_told_from_a_gaussian():
    rng = np.random.default_rng(8)
    ahead, behind = (0.0, 0.07), (1.5, 0.3)
    gaussian = shock.distribution(rng.normal(0.0, math.sqrt(0.07), 20000), ahead, behind)
    assert gaussian.modes == 1 and gaussian.mixture < 0.02
    assert gaussian.bimodality == pytest.approx(1 / 3, abs=0.02)
    assert gaussian.chi2_gauss < 2 and abs(gaussian.skewness) < 0.05
    both = np.concatenate([rng.normal(0.0, math.sqrt(0.07), 12000),
                           rng.normal(1.5, math.sqrt(0.3), 8000)])
    mixed = shock.distribution(both, ahead, behind)
    assert mixed.modes == 2 and mixed.bimodality > 5 / 9
    assert mixed.mixture == pytest.approx(0.4, abs=0.02)
    assert mixed.chi2_mixture < 2 < mixed.chi2_gauss
    assert sum(mixed.density) * (mixed.edges[1] - mixed.edges[0]) == pytest.approx(1, abs=0.01)
