"""The files of a run folder named by the step at which the run segment that wrote them
started, and the rule that merges the segments.

    flux.<start>.dat  energy.<start>.dat  profile.<start>.dat  series.<start>.dat
    modes.<start>.dat  traj.<start>.lammpstrj  restart.<step>

Merge rule: a run resumed from the restart file of step S supersedes every record of
earlier segments after step S (those came from a trajectory that was interrupted and
recomputed).  Segment k, starting at S_k, keeps the records with S_k < step <= S_{k+1};
nothing is counted twice.
"""

import re
from pathlib import Path

import numpy as np

from .lammps_output import AveChunkFile, AveTimeFile, DumpFile, ThermoLog

# the files a run segment writes from its start step on (restart files are not segments)
RECORD_KINDS = ("flux", "energy", "profile", "series", "modes", "traj")
# the LAMMPS output format of each kind of file (and log.lammps's thermo lines: "log")
FORMATS = {"flux": AveTimeFile, "energy": AveTimeFile, "series": AveTimeFile,
           "modes": AveTimeFile, "profile": AveChunkFile, "traj": DumpFile, "log": ThermoLog}
_SEGMENT_FILE = re.compile(r"^(?P<kind>[a-z]+)\.(?P<step>\d+)(\.dat|\.lammpstrj)?$")


def parser(kind, path):
    """The parser (lammps_output) of a <kind> file at path."""
    return FORMATS[kind](path)


def segment_files(folder, kind):
    """Sorted (step, path) of the files <kind>.<step>[.dat|.lammpstrj] in folder.

    kind: one of RECORD_KINDS, or "restart".  An absent folder has none.
    """
    found = []
    if Path(folder).is_dir():
        for path in Path(folder).iterdir():
            match = _SEGMENT_FILE.match(path.name)
            if match and match["kind"] == kind:
                found.append((int(match["step"]), path))
    return sorted(found)


def segment_starts(folder):
    """Sorted start steps of every run segment, whatever records it wrote."""
    return sorted({step for kind in RECORD_KINDS for step, _ in segment_files(folder, kind)})


def segments(folder, kind):
    """(path, start, end) of each <kind> file: end is the next segment's start, or None.

    The next segment may be one that wrote no file of this kind (e.g. no dump).
    """
    starts = segment_starts(folder)
    pieces = []
    for start, path in segment_files(folder, kind):
        later = [s for s in starts if s > start]
        pieces.append((path, start, later[0] if later else None))
    return pieces


def kept(steps, start, end):
    """Boolean mask of the steps a segment (start, end) contributes: start < step <= end.

    steps: (n,) integer array; end None means the newest segment (no upper bound).
    """
    steps = np.asarray(steps)
    mask = steps > start
    if end is not None:
        mask &= steps <= end
    return mask
