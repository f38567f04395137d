"""The -var options of lmp's command line, as LAMMPS 29Sep2021 parses them, and the check
that refuses those the decks would not use (deck.prepare)."""

import os
from pathlib import Path

from .params import FILE_VARIABLES, KappaParams, ParameterError


def command_line_variables(argv=None):
    """(name, values) of each -var/-v option of lmp's command line, in order.

    Parsed as LAMMPS 29Sep2021 does (src/lammps.cpp): the name, one value, then
    more values up to the next word starting with '-'.  argv defaults to this
    process's command line if it is an lmp executable, else nothing is returned
    (an in-process LAMMPS under python has no -var of its own).
    """
    if argv is None:
        try:
            argv = Path("/proc/self/cmdline").read_bytes().decode(errors="replace").split("\0")
        except OSError:
            return []
        if not argv or not os.path.basename(argv[0]).startswith("lmp"):
            return []
        if argv[-1] == "":
            argv = argv[:-1]
    found = []
    i = 1
    while i < len(argv):
        if argv[i] in ("-var", "-v") and i + 2 < len(argv):
            name, j = argv[i + 1], i + 2
            values = argv[j:j + 1]
            j += 1
            while j < len(argv) and argv[j] and not argv[j].startswith("-"):
                values.append(argv[j])
                j += 1
            found.append((name, values))
            i = j
        else:
            i += 1
    return found


def check_command_line(variables, names=KappaParams.names()):
    """Refuse -var options LAMMPS would accept silently but the deck would not use.

    variables: list of (name, values) from command_line_variables().  LAMMPS
    quietly defines a mistyped name (-var temp 0.5 leaves T at its default),
    keeps only the first of a repeated -var, and makes -var N 6 9 an index
    variable of which the deck reads the first value.
    """
    known = tuple(names) + FILE_VARIABLES
    seen = {}
    for name, values in variables:
        if name not in known:
            raise ParameterError(
                f"unknown deck variable -var {name} (the deck's variables are "
                f"{', '.join(known)})")
        if name in seen:
            raise ParameterError(
                f"-var {name} is given twice ({' '.join(seen[name])} and {' '.join(values)}); "
                "LAMMPS would silently use the first")
        if len(values) != 1:
            raise ParameterError(
                f"-var {name} has {len(values)} values ({' '.join(values)}); the deck takes "
                "one value per variable")
        seen[name] = values
