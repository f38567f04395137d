"""The code's style, as CI checks it: ruff on every Python file (its configuration in
pyproject.toml) and clang-format on the plugin's sources (src/.clang-format, LAMMPS's style);
both installed by the README's quick start (ruff in .venv, Debian's clang-format); no LAMMPS.

To see or apply the changes yourself, from the repository root:

    .venv/bin/ruff check .                 # --fix applies the safe fixes
    clang-format --dry-run src/*.cpp src/*.h src/*/*/*.h   # -i formats the files in place
"""

import shutil
import subprocess

import pytest
from conftest import ON_CURRENT, REPO_ROOT

# the same files and tools as the Debian suite's: on the current LAMMPS (its venv has neither
# tool) it would repeat that run exactly
pytestmark = pytest.mark.skipif(ON_CURRENT, reason="the same check as the Debian suite's run "
                                "of these tests (tests/test_lint.py)")

SOURCES = sorted(path for pattern in ("*.cpp", "*.h")
                 for path in (REPO_ROOT / "src").rglob(pattern))


def _tool(name, *places):
    """The first of places that exists, else name on PATH; a failure naming the README's
    quick start, which installs it, if there is none."""
    for place in places:
        if place.is_file():
            return str(place)
    found = shutil.which(name)
    if not found:
        pytest.fail(f"{name} is not installed: the README's quick start installs it")
    return found


def test_python_passes_ruff():
    ruff = _tool("ruff", REPO_ROOT / ".venv" / "bin" / "ruff")
    check = subprocess.run([ruff, "check", "--no-cache", "--output-format", "concise", "."],
                           cwd=REPO_ROOT, capture_output=True, text=True)
    assert check.returncode == 0, (
        "ruff check . (its configuration in pyproject.toml) finds:\n" + check.stdout + check.stderr)


def test_plugin_sources_pass_clang_format():
    """Every C++ file of src/ as clang-format writes it with src/.clang-format (the regions
    between // clang-format off and on left as they are); a .clang-format it cannot read
    fails the check too."""
    clang_format = _tool("clang-format")
    assert len(SOURCES) >= 20 and (REPO_ROOT / "src" / ".clang-format").is_file()
    check = subprocess.run([clang_format, "--dry-run", "--Werror",
                            *(str(path.relative_to(REPO_ROOT)) for path in SOURCES)],
                           cwd=REPO_ROOT, capture_output=True, text=True)
    assert check.returncode == 0, (
        "clang-format --dry-run --Werror finds (clang-format -i FILE formats it):\n"
        + check.stdout + check.stderr)
