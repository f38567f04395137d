"""inputs/nemd.in and lucy_kappa.nemd: wall-free NEMD kappa with fix ehex.

The analysis is checked on synthetic profiles of known gradient; the deck's refusals by
name before anything runs; the deck on short real runs through the launcher (lucy-kappa
run --deck nemd): energy conservation, the slabs' temperatures, resume and extension.
"""

import json

import numpy as np
import pytest
from conftest import CLI, run_command

from lucy_kappa import nemd, records
from lucy_kappa.kinds import deck_kind
from lucy_kappa.nemd_params import NemdParams
from lucy_kappa.params import ParameterError

# 576 particles (48 x 12): seconds per run
SMALL = {"T": "0.07", "Lx": "48", "Ly": "12", "melt": "20", "equil": "60", "run": "400",
         "block": "10", "restart_every": "100"}


def params(**changes):
    return NemdParams(**{name: NemdParams.kinds()[name](value)
                         for name, value in dict(SMALL, out="x", **changes).items()})


# ---- parameters

@pytest.mark.parametrize("changes, expected", [
    ({"dT": "0.8"}, "dT (temperature difference / T) must be in (0, 0.5]"),
    ({"F": "-1"}, "F (energy per time unit into the hot slab) must be 'auto' or > 0"),
    ({"kappa0": "0"}, "kappa0 (the kappa F = auto aims with) must be 'auto' or > 0"),
    ({"binwidth": "4"}, "binwidth = 4.0 must divide slab = 6"),
    ({"binwidth": "5", "slab": "5"}, "binwidth = 5.0 must divide Lx / 2 = 24"),
    ({"Lx": "24"}, "leave 0 bins between the slabs"),
    ({"Ly": "6"}, "each side must be at least"),
    ({"melt": "100"}, "equil (60.0) must include melt (100.0)"),
    ({"F": "1"}, "would take more than a tenth of the cold slab's kinetic energy"),
])
def test_bad_parameters_are_refused_by_name(changes, expected):
    with pytest.raises(ParameterError, match=expected.replace("(", r"\(").replace(")", r"\)")
                       .replace(".", r"\.").replace("+", r"\+")):
        params(**changes)


def test_auto_flux_aims_at_the_temperature_difference():
    p = params(kappa0="2")
    # F = 2 Ly kappa0 dT T / (Lx / 2); J = F / (2 Ly); the initial profile's gradient J / kappa0
    assert p.derived.F == pytest.approx(2 * 12 * 2 * 0.2 * 0.07 / 24)
    assert p.derived.flux == pytest.approx(p.derived.F / 24)
    assert p.derived.gradient == pytest.approx(0.2 * 0.07 / 24)
    assert params(F="0.01").derived.F == 0.01


def test_the_registry_holds_the_kind_and_its_points_rule():
    kind = deck_kind("nemd")
    assert kind.params is NemdParams and kind.result_type is nemd.NemdResult
    spec = kind.point({"T": "0.07", "Lx": "144", "run": "1000", "kappa0": "1.5"})
    assert spec.name == "T0.07_Lx144" and spec.variables["kappa0"] == "1.5"
    assert spec.folder == "T0.07_Lx144_Ly36_dT0.2_Fauto_kappa01.5_seed2024"
    with pytest.raises(ValueError, match="has no run"):
        kind.point({"T": "0.07", "Lx": "144"})


# ---- analysis on synthetic profiles

def synthetic_profile(p, gradient, blocks, noise, rng):
    """records.Profile of the steady triangle profile of |dT/dx| = gradient with Gaussian
    noise of `noise` per bin and block, the hot slab's centre at slab / 2."""
    x = (np.arange(round(p.Lx / p.binwidth)) + 0.5) * p.binwidth
    distance = np.abs((x - p.slab / 2 + p.Lx / 2) % p.Lx - p.Lx / 2)
    mean = p.T + gradient * (p.Lx / 4 - distance)
    steps = p.derived.blocksteps * np.arange(1, blocks + 1)
    temperature = mean + noise * rng.normal(size=(blocks, x.size))
    return records.Profile(steps=steps, x=x, density=np.ones_like(temperature),
                           temperature=temperature)


def synthetic_energy(p, steps):
    n = steps.size
    return {"step": steps, "etotal": np.full(n, 100.0), "temp": np.full(n, p.T),
            "T_hot": np.full(n, 1.1 * p.T), "T_cold": np.full(n, 0.9 * p.T)}


def test_kappa_of_a_known_gradient_is_found_within_its_error():
    rng = np.random.default_rng(3)
    p = params(kappa0="2", run="2000")
    inside, values = 0, []
    for _ in range(40):
        profile = synthetic_profile(p, p.derived.gradient, p.total_blocks(), 0.002, rng)
        r = nemd.analyse(profile, synthetic_energy(p, profile.steps), p)
        inside += abs(r.kappa.value - 2.0) < r.kappa.error
        values.append(r.kappa.value)
    # F aimed with kappa0 = 2 and the profile made with J / 2: kappa = 2, the errors cover it
    assert np.mean(values) == pytest.approx(2.0, rel=0.02)
    assert 20 <= inside <= 36
    assert r.blocks == p.total_blocks() - p.equilibration_blocks()
    assert r.delta_T == pytest.approx(0.2 * (24 - 6 - 6 - 2) / 24, rel=0.2)
    assert r.interior.temperature.value == pytest.approx(0.07, rel=0.01)
    assert not r.warnings


def test_a_profile_still_relaxing_is_warned_about():
    rng = np.random.default_rng(4)
    p = params(kappa0="2", run="2000")
    profile = synthetic_profile(p, p.derived.gradient, p.total_blocks(), 0.0005, rng)
    # the gradient decays by a third over the run: the halves of the production disagree
    ramp = np.linspace(1.5, 1.0, profile.steps.size)[:, None]
    profile.temperature = p.T + (profile.temperature - p.T) * ramp
    r = nemd.analyse(profile, synthetic_energy(p, profile.steps), p)
    assert any("two halves of the production differs" in w for w in r.warnings)


def test_the_result_round_trips_through_json(tmp_path):
    rng = np.random.default_rng(5)
    p = params()
    profile = synthetic_profile(p, p.derived.gradient, p.total_blocks(), 0.002, rng)
    r = nemd.analyse(profile, synthetic_energy(p, profile.steps), p)
    r.write(tmp_path / "nemd.json")
    assert nemd.NemdResult.read(tmp_path / "nemd.json") == r
    assert json.loads((tmp_path / "nemd.json").read_text())["schema_version"] == 1


# ---- the deck, through the launcher

def lucy_kappa_run(out, **variables):
    words = [f"{k}={v}" for k, v in dict(SMALL, **variables).items()]
    return run_command([*CLI, "run", "--deck", "nemd", f"out={out}", *words], timeout=300)


def test_bad_parameters_are_refused_before_anything_runs(tmp_path):
    code, output = lucy_kappa_run(tmp_path / "r", dT="0.9")
    assert code == 2, output
    assert "dT (temperature difference / T) must be in (0, 0.5]" in output
    assert "Traceback" not in output and not (tmp_path / "r").exists()
    code, output = run_command([*CLI, "run", "--deck", "nemd", f"out={tmp_path}/r", "N=18"])
    assert code == 2 and "N is not a variable of inputs/nemd.in but of inputs/kappa.in" in output


@pytest.mark.slow
@pytest.mark.launcher
def test_a_short_run_conserves_energy_heats_one_slab_and_resumes(tmp_path):
    out = tmp_path / "nemd"
    code, output = lucy_kappa_run(out)
    assert code == 0, output
    assert "kappa = " in output and "eHEX 48 x 12" in output
    first = nemd.NemdResult.read(out / "nemd.json")
    # eHEX moves energy, it does not make it: the total changes little (units of T per atom)
    assert abs(first.energy_drift_per_atom) < 0.01
    assert first.T_hot > first.interior.temperature.value > first.T_cold
    assert first.kappa.value > 0 and first.blocks == 40
    # a longer run extends the folder: the production covers both segments
    code, output = lucy_kappa_run(out, run="600")
    assert code == 0, output
    second = nemd.NemdResult.read(out / "nemd.json")
    assert second.blocks == 60 and second.production_time == 600
    meta = json.loads((out / "meta.json").read_text())
    assert meta["deck"] == "nemd" and len(meta["segments"]) == 2
