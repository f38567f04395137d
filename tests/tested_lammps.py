"""The LAMMPS the tests run on, and the plugin, lmp and mpirun that go with it.

LUCY_LAMMPS=debian: Debian's LAMMPS of the quick start, build/.
LUCY_LAMMPS=current: the current LAMMPS of PyPI's lammps package in CURRENT_VENV,
build-lammps2025/; importing this module then makes `import lammps` give that LAMMPS's own
Python module.  CURRENT_VENV is $LUCY_CURRENT_LAMMPS, else the environment of the interpreter
running the tests if it holds PyPI's LAMMPS (README, "With pip only"), else .venv-lammps.
Without LUCY_LAMMPS the tests run on the current LAMMPS when the interpreter's environment
holds it, else on Debian's.  Used by conftest.py and by the force-style checker
force_styles.py.  Nothing here imports lammps unless the tests run on the current LAMMPS.
"""

import ctypes
import importlib.util
import os
import sys
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[1]


def own_lammps_environment():
    """sys.prefix if this interpreter runs in a virtual environment that holds PyPI's LAMMPS
    (its lmp and its lammps module), else None."""
    prefix = Path(sys.prefix)
    if prefix == Path(sys.base_prefix) or not (prefix / "bin" / "lmp").is_file():
        return None
    return prefix if sorted(prefix.glob("lib/python3*/site-packages/lammps/__init__.py")) else None


OWN_LAMMPS = own_lammps_environment()
# a current LAMMPS without PYTHON (PyPI's lammps, README section "With pip only") and the
# plugin built for it; the tests of it skip, saying why, where it is not installed
CURRENT_VENV = Path(os.environ.get("LUCY_CURRENT_LAMMPS") or OWN_LAMMPS
                    or REPO_ROOT / ".venv-lammps")
CURRENT_BUILD = REPO_ROOT / "build-lammps2025"

# the LAMMPS the tests run on: Debian's (the quick start's) or the current one
TESTED_LAMMPS = os.environ.get("LUCY_LAMMPS", "current" if OWN_LAMMPS else "debian")
if TESTED_LAMMPS not in ("debian", "current"):
    raise SystemExit(f"LUCY_LAMMPS must be 'debian' or 'current', got {TESTED_LAMMPS!r}")
ON_CURRENT = TESTED_LAMMPS == "current"

BUILD_DIR = CURRENT_BUILD if ON_CURRENT else REPO_ROOT / "build"
BUILD_OPTIONS = ["-D", f"LAMMPS_ROOT={CURRENT_VENV}"] if ON_CURRENT else []
PLUGIN_SO = BUILD_DIR / "lucyplugin.so"
PLUGIN_LMP = BUILD_DIR / "lucyplugin.lmp"
LMP = str(CURRENT_VENV / "bin" / "lmp") if ON_CURRENT else "lmp"
MPIRUN = str(CURRENT_VENV / "bin" / "mpirun") if ON_CURRENT else "mpirun"
# more ranks than cores: Open MPI needs to be told, MPICH's mpirun (hydra) knows no such option
OVERSUBSCRIBE = [] if ON_CURRENT else ["--oversubscribe"]


def current_module(venv):
    """The __init__.py of the Python module `lammps` of PyPI's package in venv."""
    found = sorted(venv.glob("lib/python3*/site-packages/lammps/__init__.py"))
    if not found:
        raise FileNotFoundError(f"no PyPI lammps package in {venv}")
    return found[0]


def import_current_lammps(venv):
    """Make `import lammps` give the current LAMMPS's module, imported from venv alone (no
    other package of venv), after the MPICH that its liblammps.so.0 needs (libmpi.so.12 in
    <venv>/lib, which that library's RPATH does not name): no LD_LIBRARY_PATH needed."""
    ctypes.CDLL(str(venv / "lib" / "libmpi.so.12"), mode=ctypes.RTLD_GLOBAL)
    init = current_module(venv)
    spec = importlib.util.spec_from_file_location("lammps", init,
                                                  submodule_search_locations=[str(init.parent)])
    module = importlib.util.module_from_spec(spec)
    sys.modules["lammps"] = module
    spec.loader.exec_module(module)


if ON_CURRENT:
    if not (CURRENT_VENV / "bin" / "lmp").is_file():
        raise SystemExit(f"LUCY_LAMMPS=current: no current LAMMPS in {CURRENT_VENV} (README "
                         "section 'With pip only'; LUCY_CURRENT_LAMMPS names another)")
    import_current_lammps(CURRENT_VENV)
