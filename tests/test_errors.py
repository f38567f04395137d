"""Malformed pair_style lucy / pair_coeff / fix reflect/internal commands end LAMMPS cleanly.

Each case runs `lmp` as a subprocess (Debian's LAMMPS has no C++ exceptions, so an error
ends the process): it must exit with a non-zero status, not by a signal, and print an ERROR
line containing the case's text, raised from the expected source file.  Where LAMMPS itself
checks a command (its numbers, its pair_coeff checks), a current LAMMPS words some messages
differently: CURRENT_LAMMPS_TEXTS.
"""

import re
from pathlib import Path

import pytest

from conftest import INCLUDE_PLUGIN, ON_CURRENT, error_lines, run_lmp

# every test here runs LAMMPS (in-process or lmp subprocesses), on any LAMMPS: the style layer
pytestmark = [pytest.mark.slow, pytest.mark.styles]

BOX_2D = """units lj
dimension 2
atom_style atomic
boundary {boundary}
region box block 0 10 0 10 -0.5 0.5
create_box 2 box
create_atoms 1 single 5.0 5.0 0.0 units box
create_atoms 2 single 6.0 5.0 0.0 units box
mass * 1.0
"""

MOLECULAR_2D = """units lj
dimension 2
atom_style bond
region box block 0 10 0 10 -0.5 0.5
create_box 2 box
create_atoms 1 single 5.0 5.0 0.0 units box
mass * 1.0
"""

TRICLINIC_2D = """units lj
dimension 2
atom_style atomic
region box prism 0 10 0 10 -0.5 0.5 1.0 0.0 0.0
create_box 2 box
create_atoms 1 single 5.0 5.0 0.0 units box
mass * 1.0
"""

PAIR = "pair_style lucy 3.0\npair_coeff * *\n"
PAIR_OWN = "pair_style lucy 3.0 neigh own\npair_coeff * *\n"
FIX_SRC = "fix_reflect_internal.cpp"
PAIR_SRC = "pair_lucy.cpp"
USAGE = "usage is fix ID group reflect/internal dim lo hi"

# id: (commands after the box, expected text in the ERROR line, source file named in it)
CASES = {
    # pair_style lucy h [neigh lammps|own|cluster]
    "pair_style-no-arg": ("pair_style lucy", "expected the kernel range h (pair_style lucy h "
                          "[neigh lammps|own|cluster]), got no arguments", PAIR_SRC),
    "pair_style-two-args": ("pair_style lucy 3.0 4.0", "unknown keyword 4.0 (pair_style lucy h "
                            "[neigh lammps|own|cluster])", PAIR_SRC),
    "pair_style-unknown-keyword": ("pair_style lucy 3.0 list own", "unknown keyword list "
                                   "(pair_style lucy h [neigh lammps|own|cluster])", PAIR_SRC),
    "pair_style-neigh-no-value": ("pair_style lucy 3.0 neigh", "keyword neigh needs a value, "
                                  "lammps, own or cluster (pair_style lucy h "
                                  "[neigh lammps|own|cluster])",
                                  PAIR_SRC),
    "pair_style-neigh-bad-value": ("pair_style lucy 3.0 neigh yes",
                                   "neigh must be lammps, own or cluster, got yes", PAIR_SRC),
    "pair_style-neigh-bad-value-after-own": ("pair_style lucy 3.0 neigh own neigh LAMMPS",
                                             "neigh must be lammps, own or cluster, got LAMMPS",
                                             PAIR_SRC),
    "pair_style-neigh-own-exclude": (PAIR_OWN + "neigh_modify exclude type 1 2\nrun 0",
                                     "pair_style lucy neigh own does not support neigh_modify "
                                     "exclude: use pair_style lucy h neigh lammps", PAIR_SRC),
    "pair_style-neigh-own-hybrid": ("pair_style hybrid lucy 3.0 neigh own soft 1.0\n"
                                    "pair_coeff * * lucy\npair_coeff 2 2 soft 1.0\nrun 0",
                                    "pair_style lucy neigh own cannot be a sub-style of "
                                    "pair_style hybrid", PAIR_SRC),
    "pair_style-neigh-own-molecular": (PAIR_OWN + "run 0", "pair_style lucy neigh own supports "
                                       "atomic systems only (no bonds, no special neighbors): "
                                       "use pair_style lucy h neigh lammps", PAIR_SRC),
    "pair_style-neigh-own-h-far-beyond-box": (PAIR_OWN.replace("3.0", "1e5") + "run 0",
                                              "pair_style lucy neigh own: cutoff + skin 100000 "
                                              "of types 1 1 is more than 200 box lengths (10 "
                                              "along x): too many ghost atoms", PAIR_SRC),
    "pair_style-not-number": ("pair_style lucy three",
                              "Expected floating point parameter instead of 'three'", PAIR_SRC),
    "pair_style-h-zero": ("pair_style lucy 0", "kernel range h must be > 0, got 0", PAIR_SRC),
    "pair_style-h-negative": ("pair_style lucy -1.5", "kernel range h must be > 0, got -1.5",
                              PAIR_SRC),
    "pair_style-h-nan": ("pair_style lucy nan", "Expected floating point parameter instead of 'nan'",
                         PAIR_SRC),
    "pair_style-h-inf": ("pair_style lucy inf", "Expected floating point parameter instead of 'inf'",
                         PAIR_SRC),
    "pair_style-h-overflow": ("pair_style lucy 1e400",
                              "kernel range h must be a finite number, got 1e400", PAIR_SRC),
    "pair_style-h-tiny": (PAIR.replace("3.0", "1e-200") + "run 0",
                          "Pair lucy: coefficients of types 1 1 overflow", PAIR_SRC),
    "pair_style-h-huge": (PAIR.replace("3.0", "1e300") + "run 0",
                          "Pair lucy: coefficients of types 1 1 overflow", PAIR_SRC),
    "pair_style-h-far-beyond-box": (PAIR.replace("3.0", "1e5") + "run 0",
                                    "Cannot use neighbor bins - box size << cutoff",
                                    "nbin_standard.cpp"),
    # pair_coeff I J [scale [h]]
    "pair_coeff-before-style": ("pair_coeff 1 1", "Pair_coeff command before pair_style is defined",
                                "input.cpp"),
    "pair_coeff-too-few": ("pair_style lucy 3.0\npair_coeff 1",
                           "Incorrect args for pair coefficients", "input.cpp"),
    "pair_coeff-too-many": ("pair_style lucy 3.0\npair_coeff 1 1 1.0 3.0 7",
                            "takes 2 to 4 arguments, got 5", PAIR_SRC),
    "pair_coeff-scale-not-number": ("pair_style lucy 3.0\npair_coeff 1 1 big",
                                    "Expected floating point parameter instead of 'big'", PAIR_SRC),
    "pair_coeff-h-not-number": ("pair_style lucy 3.0\npair_coeff 1 1 1.0 far",
                                "Expected floating point parameter instead of 'far'", PAIR_SRC),
    "pair_coeff-scale-negative": ("pair_style lucy 3.0\npair_coeff 1 1 -0.5",
                                  "lucy scale must be >= 0, got -0.5", PAIR_SRC),
    "pair_coeff-h-zero": ("pair_style lucy 3.0\npair_coeff 1 1 1.0 0",
                          "lucy range h must be > 0, got 0", PAIR_SRC),
    "pair_coeff-h-negative": ("pair_style lucy 3.0\npair_coeff 1 1 1.0 -3",
                              "lucy range h must be > 0, got -3", PAIR_SRC),
    "pair_coeff-scale-nan": ("pair_style lucy 3.0\npair_coeff 1 1 NaN",
                             "Expected floating point parameter instead of 'NaN'", PAIR_SRC),
    "pair_coeff-scale-overflow": ("pair_style lucy 3.0\npair_coeff 1 1 -1e999",
                                  "lucy scale must be a finite number, got -1e999", PAIR_SRC),
    "pair_coeff-h-overflow": ("pair_style lucy 3.0\npair_coeff 1 1 1.0 1e400",
                              "lucy range h must be a finite number, got 1e400", PAIR_SRC),
    "pair_coeff-scale-huge": ("pair_style lucy 3.0\npair_coeff * * 1e308\nrun 0",
                              "force prefactor 12 C(h)/h^2 = inf", PAIR_SRC),
    "pair_coeff-wrong-type-word": ("pair_style lucy 3.0\npair_coeff a 1", "Invalid range string: a",
                                   PAIR_SRC),
    "pair_coeff-type-too-large": ("pair_style lucy 3.0\npair_coeff 1 3",
                                  "Numeric index 3 is out of bounds (1-2)", PAIR_SRC),
    "pair_coeff-type-zero": ("pair_style lucy 3.0\npair_coeff 0 1", "Invalid range string: 0",
                             PAIR_SRC),
    "pair_coeff-missing-type": ("pair_style lucy 3.0\npair_coeff 1 1\nrun 0",
                                "All pair coeffs are not set", "pair.cpp"),
    # fix ID group reflect/internal dim lo hi [dim lo hi ...] [units lattice|box]
    "fix-no-args": ("fix w all reflect/internal", USAGE, FIX_SRC),
    "fix-no-dims": ("fix w all reflect/internal units box units lattice", USAGE, FIX_SRC),
    "fix-lo-equals-hi": ("fix w all reflect/internal x 5 5", "x slab needs lo < hi, got 5 5",
                         FIX_SRC),
    "fix-lo-above-hi": ("fix w all reflect/internal y 6 2 units box",
                        "y slab needs lo < hi, got 6 2", FIX_SRC),
    "fix-unknown-dim": ("fix w all reflect/internal w 0 1",
                        "unknown keyword or dimension w (expected x, y, z or units)", FIX_SRC),
    "fix-z-in-2d": ("fix w all reflect/internal z 0 0.2", "cannot confine z in a 2d simulation",
                    FIX_SRC),
    "fix-lo-not-number": ("fix w all reflect/internal x a 3",
                          "Expected floating point parameter instead of 'a'", FIX_SRC),
    "fix-lo-nan": ("fix w all reflect/internal x nan 3",
                   "Expected floating point parameter instead of 'nan'", FIX_SRC),
    "fix-hi-overflow": ("fix w all reflect/internal x 0 1e400",
                        "x slab walls must be finite numbers, got 0 1e400", FIX_SRC),
    "fix-lo-overflow": ("fix w all reflect/internal y -1e999 3 units box",
                        "y slab walls must be finite numbers, got -1e999 3", FIX_SRC),
    "fix-unknown-group": ("fix w nobody reflect/internal x 0 1", "Could not find fix group ID",
                          "modify.cpp"),
    "fix-missing-hi": ("fix w all reflect/internal y 0 1 x 2",
                       "(dimension x needs both lo and hi)", FIX_SRC),
    "fix-units-without-value": ("fix w all reflect/internal x 0 1 units", USAGE, FIX_SRC),
    "fix-repeated-dim": ("fix w all reflect/internal x 0 1 y 0 1 x 2 3",
                         "dimension x is given twice", FIX_SRC),
    "fix-bad-units": ("fix w all reflect/internal x 0 1 units metal",
                      "units must be lattice or box, got metal", FIX_SRC),
    "fix-slab-as-wide-as-box": (PAIR + "fix w all reflect/internal x 0 10 units box\nrun 0",
                                "is not narrower than the periodic box length", FIX_SRC),
    "fix-slab-wider-than-box": (PAIR + "fix w all reflect/internal y -1 12 units box\nrun 0",
                                "is not narrower than the periodic box length", FIX_SRC),
    "fix-slab-outside-nonperiodic-box": (
        PAIR + "fix w all reflect/internal x -1 6 units box\nrun 0",
        "lies outside the non-periodic box", FIX_SRC),
    "fix-atom-outside-at-setup": (PAIR + "fix w all reflect/internal x 5.5 9 units box\nrun 0",
                                  "1 atom(s) of group all are outside their slab at setup", FIX_SRC),
    "fix-triclinic": (PAIR + "fix w all reflect/internal x 1 9 units box\nrun 0",
                      "does not support triclinic boxes", FIX_SRC),
}

# the expected text on the current LAMMPS (LUCY_LAMMPS=current) where it differs: its
# utils::numeric() refuses out-of-range numbers itself, and its input.cpp words two checks anew
OUT_OF_RANGE = "Floating point number {} in input script or data file is out of range"
CURRENT_LAMMPS_TEXTS = {
    "pair_style-h-overflow": OUT_OF_RANGE.format("1e400"),
    "pair_coeff-scale-overflow": OUT_OF_RANGE.format("-1e999"),
    "pair_coeff-h-overflow": OUT_OF_RANGE.format("1e400"),
    "fix-hi-overflow": OUT_OF_RANGE.format("1e400"),
    "fix-lo-overflow": OUT_OF_RANGE.format("-1e999"),
    "pair_coeff-before-style": "Pair_coeff command without a pair style",
    "pair_coeff-too-few": "Illegal pair_coeff command: missing argument(s)",
}

# "(path/file.cpp:123)": where LAMMPS says an ERROR was raised
RAISED_AT = re.compile(r"\((\S+\.cpp):\d+\)")


def raised_from(output, line):
    """The source file named by the ERROR line of output: on that line, or (current LAMMPS,
    after a link to the error's explanation or a table of pair coefficients) further on."""
    found = RAISED_AT.search(output, output.index(line))
    return found and Path(found.group(1)).name


def deck_for(case):
    commands, _, _ = CASES[case]
    box = BOX_2D.format(boundary="f p p" if "nonperiodic" in case else "p p p")
    if case == "fix-triclinic":
        box = TRICLINIC_2D
    if "molecular" in case:
        box = MOLECULAR_2D
    return f"{INCLUDE_PLUGIN}\n{box}{commands}\n"


def test_there_are_enough_cases():
    assert len(CASES) >= 15


@pytest.mark.parametrize("case", list(CASES))
def test_malformed_command(case):
    _, expected, source = CASES[case]
    if ON_CURRENT:
        expected = CURRENT_LAMMPS_TEXTS.get(case, expected)
    rc, out = run_lmp([], deck_for(case), timeout=60)
    assert rc != 0, f"LAMMPS accepted it:\n{out}"
    assert rc > 0 and rc not in (134, 136, 139), f"LAMMPS died by a signal (rc {rc}):\n{out}"
    errors = error_lines(out)
    assert errors, f"no ERROR line:\n{out}"
    matching = [line for line in errors if expected in line]
    assert matching, f"expected {expected!r} in {errors}"
    assert raised_from(out, matching[0]) == source, out
    assert "Segmentation fault" not in out and "Signal" not in out
