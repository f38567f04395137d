"""studies/long_strips/campaign.py: a run folder survives a lost runs/ through its saved state.

A short real run (lmp) is saved, its folder deleted, restored from the archive and resumed
to a longer run: the resumed run continues from the saved restart file and its analysis
covers the whole production, as if runs/ had never been lost.
"""

import importlib.util
import json
import shutil
import tarfile

import pytest
from conftest import LMP, REPO_ROOT, run_command

from lucy_kappa import runfolder, runner


def load_campaign(tmp_path, monkeypatch):
    spec = importlib.util.spec_from_file_location(
        "campaign", REPO_ROOT / "studies" / "long_strips" / "campaign.py")
    campaign = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(campaign)
    monkeypatch.setattr(campaign, "STATE", tmp_path / "state")
    return campaign


@pytest.mark.slow
def test_saved_state_restores_a_lost_folder_and_the_run_resumes(tmp_path, monkeypatch):
    campaign = load_campaign(tmp_path, monkeypatch)
    folder = tmp_path / "runs" / "T0.07_G_N6_M6"
    variables = {"N": 6, "M": 6, "T": 0.07, "dt": 0.02, "equil": 20, "run": 100,
                 "block": 10, "restart_every": 10, "out": folder}
    code, output = run_command(runner.deck_command(variables, lmp=LMP), timeout=300)
    assert code == 0, output
    step = campaign.save(folder)
    assert step == runfolder.find_restart(folder)[0] == 6000
    with tarfile.open(campaign.state_file(folder)) as archive:
        names = archive.getnames()
    assert "meta.json" in names and f"restart.{step}" in names
    assert len([n for n in names if n.startswith("restart.")]) == 1  # only the newest
    shutil.rmtree(folder)

    assert campaign.restore(folder) and not campaign.restore(folder)  # once only
    code, output = run_command(runner.deck_command(dict(variables, run=200), lmp=LMP),
                               timeout=300)
    assert code == 0, output
    meta = json.loads((folder / "meta.json").read_text())
    assert [s["start_step"] for s in meta["segments"]] == [0, 6000]
    result = json.loads((folder / "kappa.json").read_text())
    assert result["production_time"] == pytest.approx(200.0)
    reached, core_hours = campaign.cost(folder)
    assert reached == pytest.approx(200.0) and core_hours > 0


def test_a_state_file_with_paths_is_refused(tmp_path, monkeypatch):
    campaign = load_campaign(tmp_path, monkeypatch)
    folder = tmp_path / "runs" / "point"
    campaign.STATE.mkdir()
    evil = tmp_path / "evil.txt"
    evil.write_text("x")
    with tarfile.open(campaign.state_file(folder), "w:xz") as archive:
        archive.add(evil, arcname="../evil.txt")
    with pytest.raises(SystemExit, match="not a state file"):
        campaign.restore(folder)
    assert not folder.exists()
