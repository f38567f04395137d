"""The decks' parameter types: one source of defaults, parsing and derived values."""

import dataclasses
import re

import pytest
from conftest import REPO_ROOT

from lucy_kappa.deck import FILE_VARIABLES
from lucy_kappa.fluid_params import FluidParams
from lucy_kappa.params import KappaParams, ParameterError

DECKS = [(KappaParams, "inputs/kappa.in"), (FluidParams, "inputs/fluid.in")]


def deck_index_defaults(deck):
    """name -> default text of the deck's `variable NAME index VALUE` lines."""
    lines = (REPO_ROOT / deck).read_text().splitlines()
    found = (re.match(r"^variable\s+(\w+)\s+index\s+(\S+)", line) for line in lines)
    return {m[1]: m[2] for m in found if m}


def readme_variables(deck):
    """The names of the README's list 'Deck variables (defaults in `deck`): `...`'."""
    text = (REPO_ROOT / "README.md").read_text()
    listed = re.search(rf"Deck variables \(defaults in `{re.escape(deck)}`\): `([^`]*)`", text)
    assert listed, f"README.md lists no deck variables of {deck}"
    return [re.sub(r"\(.*\)", "", word) for word in listed[1].split()]


@pytest.mark.parametrize("kind, deck", DECKS, ids=["kappa", "fluid"])
def test_deck_index_defaults_are_the_types_defaults(kind, deck):
    in_deck = deck_index_defaults(deck)
    assert [n for n in in_deck if n not in FILE_VARIABLES] == list(kind.names())
    kinds = kind.kinds()
    for name, default in kind.defaults().items():
        if name != "out":  # the deck names its folder after the parameters
            assert kinds[name](in_deck[name]) == default, (deck, name)


@pytest.mark.parametrize("kind, deck", DECKS, ids=["kappa", "fluid"])
def test_readme_lists_the_types_parameters(kind, deck):
    assert readme_variables(deck) == list(kind.names())


def test_parse_gives_the_type_and_checks_every_name():
    text = " ".join(f"{n}={d}" for n, d in KappaParams.defaults().items() if n != "out")
    p = KappaParams.parse(text + " out=x")
    assert p == KappaParams(out="x") and p.N == 18 and p.sample == "auto"
    with pytest.raises(ParameterError, match="missing deck parameters: out"):
        KappaParams.parse(text)
    with pytest.raises(ParameterError, match="N must be an integer"):
        KappaParams.parse(text.replace("N=18", "N=1.5") + " out=x")


def test_parameters_are_frozen_and_validated_when_made():
    p = KappaParams(out="x")
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.N = 6
    with pytest.raises(ParameterError, match="dt must be > 0"):
        dataclasses.replace(p, dt=-1.0)
    with pytest.raises(ParameterError, match="out"):
        FluidParams()


def test_auto_values_are_resolved_in_derived():
    d = KappaParams(out="x", dt=0.01).derived
    # sample: one per time unit (100 steps of 0.01); skin: 2 x 16 steps of a 3.4 sigma atom
    assert (d.blocksteps, d.sample, d.nrepeat) == (1000, 100, 10)
    assert d.skin == round(2 * 16 * 3.4 * 0.105**0.5 * 0.01, 2)
    assert d.exclude == 3.0 and d.T_cold == pytest.approx(0.035)
    assert d.nsteps == 120000
    assert KappaParams(out="x", sample="50", skin="0.4", exclude="1").derived.sample == 50
    assert FluidParams(out="x").derived.equilsteps == 10000


def test_dt_and_out_auto_are_resolved_when_the_parameters_are_made():
    """One timestep rule for every door (inputs/kappa.in's dt = auto, lucy-kappa run, the
    sweeps): 0.02 up to T = 0.07, 0.01 above; the folder is named after the resolved dt."""
    cool, warm = KappaParams(), KappaParams(T=0.54, thermostat="N")
    assert (cool.dt, warm.dt) == (0.02, 0.01)
    assert cool.out == "out/kappa_T0.07_G_N18_M18_dt0.02"
    assert warm.out == "out/kappa_T0.54_N_N18_M18_dt0.01"
    assert KappaParams(dt="0.005", out="x").dt == 0.005 and KappaParams.parse(
        " ".join(f"{n}={d}" for n, d in KappaParams.defaults().items())).dt == 0.02
    assert cool.as_dict()["dt"] == 0.02 and KappaParams.from_mapping(cool.as_dict()) == cool
    with pytest.raises(ParameterError, match="dt must be a finite number or 'auto', got 'x'"):
        KappaParams(dt="x")


def test_meta_json_params_read_back_as_the_same_parameters():
    p = KappaParams(N=6, M=6, run=100.0, out="x")
    assert KappaParams.from_mapping(p.as_dict()) == p


def test_fluid_skin_is_auto_from_the_fastest_atom_and_older_runs_read_as_skin_0_3():
    still = FluidParams(out="x")  # T = 0.07, dt = 0.02
    assert still.derived.skin == round(2 * 16 * 3.4 * 0.07**0.5 * 0.02, 2)
    # a sheared box adds the flow's largest speed, shear_rate L / 2
    sheared = FluidParams(out="x", shear_rate=0.01)
    assert sheared.derived.skin == round(2 * 16 * (3.4 * 0.07**0.5 + 0.18) * 0.02, 2)
    # a meta.json written before the deck had a skin variable ran at 0.3
    older = {k: v for k, v in still.as_dict().items() if k != "skin"}
    assert FluidParams.from_mapping(older).derived.skin == 0.3
