"""One default per parameter whatever the door: the entry deck run by hand and `lucy-kappa run`
of the same state run the same parameters (inputs/kappa.in's dt = auto and out = auto resolved
by lucy_kappa.params, the one rule)."""

import json

import pytest
from conftest import CLI, LMP, run_command

pytestmark = pytest.mark.slow

TINY = {"N": 6, "M": 6, "equil": 20, "run": 100}


def test_the_entry_deck_and_lucy_kappa_run_give_the_same_meta_json(tmp_path):
    by_hand, launched = tmp_path / "by_hand", tmp_path / "launched"
    code, output = run_command([LMP, "-in", "inputs/kappa_T007.in", "-log", "none",
                                *(word for name, value in dict(TINY, out=by_hand).items()
                                  for word in ("-var", name, str(value)))])
    assert code == 0, output
    code, output = run_command([*CLI, "run", "T=0.07", f"out={launched}",
                                *(f"{name}={value}" for name, value in TINY.items())])
    assert code == 0, output
    metas = [json.loads((folder / "meta.json").read_text()) for folder in (by_hand, launched)]
    for meta, folder in zip(metas, (by_hand, launched)):
        assert meta["params"].pop("out") == str(folder)
        assert meta["params"]["dt"] == 0.02 and meta["derived"]["blocksteps"] == 500
        assert meta["segments"][0]["kernel"].startswith("2d one-type kernel ")
    assert metas[0]["params"] == metas[1]["params"]
    assert metas[0]["derived"] == metas[1]["derived"]
    assert metas[0]["segments"][0]["kernel"] == metas[1]["segments"][0]["kernel"]

