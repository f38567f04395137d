"""The LAMMPS-style YAML references of force-styles/ (force_styles.py): the LAMMPS under test
reproduces them within their epsilon with newton_pair on and off, the extract names of
pair lucy work, and Debian's and the current LAMMPS agree; each test prints its largest
deviation."""

import copy
import json
import subprocess
import sys

import pytest
from conftest import INCLUDE_PLUGIN, REPO_ROOT, run_lmp, subprocess_env

import force_styles



def test_a_written_reference_reads_back_unchanged(tmp_path):
    reference = force_styles.read("pair-lucy")
    computed = {key: reference[key] for key in ("natoms", "init_vdwl", "init_coul", "init_stress",
                                                "init_forces", "run_vdwl", "run_forces")}
    text = force_styles.yaml_text(reference, computed, 20250722)
    (tmp_path / "pair-lucy.yaml").write_text(text)
    again = force_styles.read("pair-lucy", tmp_path)
    assert again["lammps_version"] == "22 Jul 2025"
    assert {key: again[key] for key in computed} == computed
    assert all(again[key] == reference[key] for key in force_styles.COMMAND_FIELDS)
    assert again["epsilon"] == reference["epsilon"] and "run_stress" not in again


def test_the_deviation_is_lammps_relative_error_at_the_number_farthest_off():
    reference = force_styles.read("pair-lucy")
    moved = copy.deepcopy(reference)
    moved["run_forces"][16][1] *= 1 + 3e-13
    moved["init_stress"][3] *= 1 + 1e-14
    error, label = force_styles.largest_deviation(moved, reference)
    assert label == "run_forces 17 y" and error == pytest.approx(3e-13, rel=1e-3)
    assert force_styles.relative_error(-2e-20, 0.0) == 2e-20  # absolute where one is 0
    assert force_styles.relative_error(1.0, 1.0 + 2e-16) == pytest.approx(2e-16, rel=0.2)


def deviation_line(what, error, label):
    where = f"{label}" if error else "every number identical"
    return f"\n[force-styles] {what}: largest relative deviation {error:.2g} ({where})"


@pytest.mark.slow
@pytest.mark.styles
@pytest.mark.parametrize("newton_pair", ["on", "off"])
@pytest.mark.parametrize("name", force_styles.REFERENCES)
def test_the_lammps_under_test_reproduces_the_reference(make_lammps, name, newton_pair):
    reference = force_styles.read(name)
    lmp = make_lammps()
    computed = force_styles.results(lmp, name, newton_pair)
    assert computed.keys() <= reference.keys()
    assert computed["natoms"] == reference["natoms"]
    error, label = force_styles.largest_deviation(computed, reference)
    print(deviation_line(f"{name}, LAMMPS {lmp.version()}, newton_pair {newton_pair}, against "
                         f"the reference of {reference['lammps_version']}", error, label))
    assert error <= reference["epsilon"], label


@pytest.mark.slow
@pytest.mark.styles
@pytest.mark.parametrize("newton_pair", ["on", "off"])
@pytest.mark.parametrize("neigh", ["own", "cluster"])
@pytest.mark.parametrize("name", ["pair-lucy", "pair-lucy-3d"])
def test_the_own_neighbor_list_reproduces_the_pair_reference(make_lammps, name, neigh,
                                                             newton_pair):
    """pair_style lucy 3.0 neigh own (the style's own half list) and neigh cluster against
    the references made with LAMMPS's list: energies, virial and forces, at the start and
    after the run (whose reneighborings the own list follows).  Its neighbors come in another
    order, so the sums round differently: epsilon is relaxed 5-fold, as LAMMPS's force-style
    tests relax it for the OPENMP variants of a style (a force component of 5e-5 left by the
    cancellation of pair forces of 0.2 differs by 1.4e-17, 2.6e-13 relative)."""
    reference = force_styles.read(name)
    own = dict(reference, pair_style=reference["pair_style"] + f" neigh {neigh}")
    lmp = make_lammps()
    computed = force_styles.run_pair_reference(lmp, own, newton_pair)
    assert lmp.find_pair_neighlist("lucy") == -1  # LAMMPS built no list for it
    error, label = force_styles.largest_deviation(computed, reference)
    print(deviation_line(f"{name} with neigh {neigh}, LAMMPS {lmp.version()}, newton_pair "
                         f"{newton_pair}", error, label))
    assert error <= 5 * reference["epsilon"], label


@pytest.mark.slow
@pytest.mark.styles
def test_every_extract_name_of_the_pair_reference_is_adaptable():
    """pair lucy's extract() gives each listed name with its dimension: fix adapt, which
    needs a per-type-pair array (dimension 2) for `* *`, accepts it."""
    reference = force_styles.read("pair-lucy")
    entries = [line.split() for line in force_styles.command_lines(reference["extract"])]
    assert entries and all(dim == "2" for _, dim in entries)
    adapt = [f"fix adapt_{name} all adapt 1 pair lucy {name} * * v_half" for name, _ in entries]
    deck = "\n".join([INCLUDE_PLUGIN, *force_styles.setup_commands(reference, "on"),
                      "variable half equal 0.5", *adapt, "run 0 post no"]) + "\n"
    code, output = run_lmp([], deck)
    assert code == 0, output


@pytest.mark.slow
def test_debian_and_the_current_lammps_agree(make_lammps, current_lammps, tmp_path):
    """The current LAMMPS's results (its own Python module, in a subprocess) against Debian's
    (in-process): the largest deviation between the versions, within each epsilon."""
    current_json = tmp_path / "current.json"
    command = [sys.executable, str(REPO_ROOT / "tests" / "force_styles.py"), "--json",
               str(current_json)]
    env = dict(subprocess_env(), LUCY_LAMMPS="current", PYTHONPATH=str(REPO_ROOT / "analysis"))
    proc = subprocess.run(command, cwd=REPO_ROOT, env=env, capture_output=True, text=True,
                          timeout=120, stdin=subprocess.DEVNULL)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    current = json.loads(current_json.read_text())
    for name in force_styles.REFERENCES:
        lmp = make_lammps()
        debian = force_styles.results(lmp, name)
        error, label = force_styles.largest_deviation(current["results"][name], debian)
        print(deviation_line(f"{name}, LAMMPS {current['lammps_version']} against "
                             f"{lmp.version()}", error, label))
        assert error <= force_styles.read(name)["epsilon"], label
