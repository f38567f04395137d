"""The Python package: `pip install .` into a virtual environment, the repository it uses, and
no sys.path insertions in scripts, studies or tests; the studies need nothing outside the
checkout; no LAMMPS."""

import re
import shutil
import subprocess
import sys

from conftest import REPO_ROOT

from lucy_kappa.plugin import find_repo
from lucy_kappa.runner import read_state_points


def test_find_repo_prefers_the_environment_then_the_checkout_then_cwd(tmp_path):
    checkout = tmp_path / "checkout"
    (checkout / "inputs").mkdir(parents=True)
    (checkout / "inputs" / "deck_python.in").write_text("")
    package = checkout / "analysis" / "lucy_kappa"
    installed = tmp_path / "venv" / "lib" / "site-packages" / "lucy_kappa"
    elsewhere = tmp_path / "elsewhere"
    assert find_repo(package, {}, elsewhere) == checkout
    assert find_repo(installed, {}, elsewhere) == elsewhere.resolve()
    assert find_repo(package, {"LUCY_KAPPA_REPO": str(elsewhere)}, tmp_path) == elsewhere.resolve()


def test_pip_install_into_a_system_site_packages_venv(tmp_path):
    """A plain (not editable) install, offline and with --no-deps as the README's (which
    installs STACIE beside it): Debian's setuptools builds it, Debian's numpy serves it; the
    console script runs and the package finds the decks of the directory it runs from."""
    source = tmp_path / "source"
    source.mkdir()
    for name in ("pyproject.toml", "README.md", "LICENSE"):
        shutil.copy2(REPO_ROOT / name, source / name)
    shutil.copytree(REPO_ROOT / "analysis" / "lucy_kappa", source / "analysis" / "lucy_kappa",
                    ignore=shutil.ignore_patterns("__pycache__"))
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--system-site-packages", str(venv)], check=True)
    install = subprocess.run([str(venv / "bin" / "pip"), "install", "-q", "--no-build-isolation",
                              "--no-index", "--no-deps", str(source)], capture_output=True, text=True)
    assert install.returncode == 0, install.stdout + install.stderr
    shutil.rmtree(source)  # nothing may still come from the source tree
    assert "usage: lucy-kappa" in subprocess.run([str(venv / "bin" / "lucy-kappa"), "--help"],
                                                 capture_output=True, text=True).stdout
    found = subprocess.run(
        [str(venv / "bin" / "python"), "-c",
         "import lucy_kappa.plugin as p, numpy; print(p.__file__); print(p.REPO_ROOT)"],
        cwd=REPO_ROOT, capture_output=True, text=True, check=True).stdout.split()
    assert found[0].startswith(str(venv)) and found[1] == str(REPO_ROOT)


def test_no_sys_path_insertions():
    scripts = [path for folder in ("reproduce", "studies", "tests", "analysis")
               for path in (REPO_ROOT / folder).rglob("*.py")]
    offenders = [str(path.relative_to(REPO_ROOT)) for path in scripts
                 if re.search(r"sys\.path\.(insert|append)", path.read_text())
                 and path.name != "test_package.py"]
    assert not offenders


def test_studies_need_nothing_outside_the_checkout():
    """Table I's state points are in studies/table1/points.csv, so a fresh clone reruns it; no
    script of a study (studies/<name>/) climbs more than two folders, out of the checkout."""
    points = REPO_ROOT / "studies" / "table1" / "points.csv"
    rows = read_state_points(points)
    assert len(rows) == 14 and sum(bool(row["kappa_paper"]) for row in rows) == 2
    assert "studies/table1/points.csv" in (REPO_ROOT / "studies" / "table1" / "run.sh").read_text()
    assert 'REPO / "studies" / "table1" / "points.csv"' in (
        REPO_ROOT / "studies" / "table1" / "report.py").read_text()
    scripts = [path for folder in ("reproduce", "studies")
               for path in (REPO_ROOT / folder).rglob("*") if path.suffix in (".py", ".sh")]
    outside = [str(path.relative_to(REPO_ROOT)) for path in scripts
               if re.search(r"\.\.(/\.\.){2}|REPO\.parent\b|parents\[[3-9]\]", path.read_text())]
    assert not outside
