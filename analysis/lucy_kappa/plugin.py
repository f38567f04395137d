"""Register the LUCY plugin (pair_style lucy, fix reflect/internal) into LAMMPS.

Debian's LAMMPS has no PLUGIN package, so the plugin's plain C entry point
``lucy_register(void *lmp)`` inserts the styles into the style maps of a
running instance.  Decks do the same through ``include build/lucyplugin.lmp``.
"""

import ctypes
import os
from pathlib import Path



def find_repo(package_dir, environ, cwd):
    """The lucy-kappa checkout whose decks (inputs/) and build/ the package uses.

    $LUCY_KAPPA_REPO if set; else the checkout the package lies in (a source
    tree or an editable install); else cwd, for a package installed with
    `pip install .` and used from the repository root.
    """
    if environ.get("LUCY_KAPPA_REPO"):
        return Path(environ["LUCY_KAPPA_REPO"]).resolve()
    checkout = Path(package_dir).resolve().parents[1]
    if (checkout / "inputs" / "deck_python.in").is_file():
        return checkout
    return Path(cwd).resolve()


REPO_ROOT = find_repo(Path(__file__).parent, os.environ, Path.cwd())


def plugin_path():
    """Path of lucyplugin.so: $LUCY_PLUGIN if set, else <repo>/build/lucyplugin.so."""
    path = Path(os.environ.get("LUCY_PLUGIN", REPO_ROOT / "build" / "lucyplugin.so"))
    if not path.is_file():
        raise FileNotFoundError(
            f"LUCY plugin not found at {path}: build it with "
            "'cmake -B build && cmake --build build' or set LUCY_PLUGIN"
        )
    return path


def register(lmp, path=None):
    """Register the plugin's styles into ``lmp``, a ``lammps.lammps`` instance.

    Returns ``lmp`` so that ``lmp = register(lammps())`` reads naturally.
    """
    library = ctypes.CDLL(str(path or plugin_path()))
    library.lucy_register(lmp.lmp)
    return lmp
