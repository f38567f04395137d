"""The output folder of a run of inputs/kappa.in or inputs/fluid.in, read without LAMMPS.

A folder holds meta.json (the run's parameters and its segments), files named by
the step at which the run segment that wrote them started,

    flux.<start>.dat  energy.<start>.dat  profile.<start>.dat  series.<start>.dat
    traj.<start>.lammpstrj  restart.<step>

and, while a run is active, the lock file of the process that writes it.

Merge rule: a run resumed from the restart file of step S supersedes every
record of earlier segments after step S (those came from a trajectory that was
interrupted and recomputed).  Segment k, starting at S_k, keeps the records with
S_k < step <= S_{k+1}; nothing is counted twice.

Replicas: independent copies of one state point (other seeds) live in
<folder>/replica1, <folder>/replica2, ..., each a run folder of its own; the
state point's result file sits in <folder> itself.

Lock: one process at a time writes a folder (acquire_lock); the lock of a
process that died (killed, or stopped by a LAMMPS ERROR) is gone with it.
"""

import fcntl
import json
import os
import re
import socket
import time
from pathlib import Path

import numpy as np

from .params import ParameterError

META = "meta.json"
LOCK = "lock"
# deck kind -> the result file its final analysis writes
RESULT_FILES = {"kappa": "kappa.json", "fluid": "transport.json"}
DECK_FILES = {"kappa": "inputs/kappa.in", "fluid": "inputs/fluid.in"}
# the files a run segment writes from its start step on (restart files are not segments)
RECORD_KINDS = ("flux", "energy", "profile", "series", "traj")
_SEGMENT_FILE = re.compile(r"^(?P<kind>[a-z]+)\.(?P<step>\d+)(\.dat|\.lammpstrj)?$")


REPLICA_PREFIX = "replica"


def replica_folder(folder, number):
    """The folder of replica `number` (1, 2, ...) of a state point."""
    return Path(folder) / f"{REPLICA_PREFIX}{number}"


def replica_folders(folder):
    """The replica folders of a state point, in order (empty for a plain run)."""
    found = [child for child in Path(folder).glob(REPLICA_PREFIX + "*")
             if child.is_dir() and child.name[len(REPLICA_PREFIX):].isdigit()]
    return sorted(found, key=lambda child: int(child.name[len(REPLICA_PREFIX):]))


class RecordError(ValueError):
    """A file of an output folder is missing, truncated, malformed or inconsistent."""


class FolderInUse(RuntimeError):
    """Another live process holds the lock of an output folder."""


# ---------------------------------------------------------------- meta.json

def read_meta(folder):
    """meta.json of an output folder as a dict ({} if there is none).

    Raises RecordError naming the file if it is not a JSON object whose
    'params' (if present) is an object.
    """
    path = Path(folder) / META
    if not path.is_file():
        return {}
    try:
        meta = json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as error:
        raise RecordError(f"{path}: not valid JSON ({error}); a damaged meta.json: "
                          "move the folder aside or choose another -var out") from None
    if not isinstance(meta, dict) or not isinstance(meta.get("params", {}), dict):
        raise RecordError(f"{path}: not the meta.json of a lucy-kappa deck (no 'params' object)")
    return meta


def write_meta(folder, meta):
    """Write meta.json atomically, so that a reader never sees half a file."""
    path = Path(folder) / META
    tmp = path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(meta, indent=1, sort_keys=True) + "\n")
    os.replace(tmp, path)


def read_params(folder, spec, kind="kappa"):
    """(params, meta) of an output folder: meta.json, its params validated by spec.parse.

    spec: the deck's parameter type (KappaParams or FluidParams); kind: the deck
    ("kappa" or "fluid") whose folder it must be (meta.json's 'deck'; folders of
    inputs/kappa.in from before inputs/fluid.in existed have none).  A missing, damaged
    or foreign meta.json, or parameters the deck would refuse, raise RecordError
    naming the file, so that they are reported here and not as a wrong number or
    a traceback later.
    """
    folder = Path(folder)
    path = folder / META
    deck_name = DECK_FILES[kind]
    meta = read_meta(folder)
    if not meta:
        raise RecordError(f"{folder}: no meta.json (not an output folder of {deck_name}?)")
    if "params" not in meta:
        raise RecordError(f"{path}: no 'params' object (not written by {deck_name}?)")
    if meta.get("deck", "kappa") != kind:
        raise RecordError(f"{folder}: not an output folder of {deck_name} (meta.json has no "
                          f"deck = {kind})")
    missing = [name for name in spec.names() if name not in meta["params"]]
    if missing:
        raise RecordError(f"{path}: params lack {', '.join(missing)}")
    try:
        params = spec.from_mapping(meta["params"])
    except ParameterError as error:
        raise RecordError(f"{path}: {error}") from None
    return params, meta


def parameter_conflicts(old, new, resumable):
    """Names of parameters that differ between a folder's meta.json and this run.

    old, new: parameter dicts; resumable: names that may change when a run is
    resumed (the deck's RESUMABLE_CHANGES).
    """
    return sorted(name for name in new if name not in resumable and old.get(name) != new[name])


# ---------------------------------------------------------------- segment files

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


def latest_record_step(folder):
    """Largest step in a complete line of any ave/time record file, or -1.

    Used to tell whether a restart file was written completely: LAMMPS
    writes the restart of step S after the records of step S, so a record
    of a later step proves the restart file finished.
    """
    latest = -1
    for kind in ("flux", "energy", "series"):
        for _, path in segment_files(folder, kind):
            text = path.read_text()
            for line in text[:text.rfind("\n") + 1].splitlines():
                tokens = line.split()
                if tokens and tokens[0].isdigit():
                    latest = max(latest, int(tokens[0]))
    return latest


def find_restart(folder):
    """Newest restart file known to be complete, as (step, path), or None.

    The newest file may have been cut short by a kill while it was written;
    it is trusted only if a record of a later step exists, or if it is the
    final restart of a finished run (meta.json says so).
    """
    candidates = segment_files(folder, "restart")
    if not candidates:
        return None
    latest = latest_record_step(folder)
    finished_at = read_meta(folder).get("finished_step")
    for step, path in reversed(candidates):
        if step < latest or step == finished_at:
            return step, path
    return None


# ---------------------------------------------------------------- lock

_held = {}  # folder -> open lock file of this process (the lock lives as long as it is open)


def acquire_lock(folder):
    """Make this process the only writer of folder, or raise FolderInUse.

    An advisory lock (flock) on folder/lock: the kernel drops it when its process
    ends, however it ends (kill -9 included), so a lock left by a dead run never
    blocks the resume.  The file names the holder for the error message of the
    next process that tries.  Raises FolderInUse naming the folder, the holder's
    pid and host.
    """
    path = Path(folder) / LOCK
    handle = open(path, "a+")
    try:
        fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        handle.seek(0)
        holder = handle.read().strip() or "a process that has not yet written its name"
        handle.close()
        raise FolderInUse(f"output folder {folder} is in use by {holder} (lock file {path}); "
                          "wait for that run to end or choose another -var out") from None
    handle.truncate(0)
    handle.write(f"pid {os.getpid()} on host {socket.gethostname()} since "
                 f"{time.strftime('%Y-%m-%dT%H:%M:%S%z')}\n")
    handle.flush()
    _held[str(folder)] = handle


def release_lock(folder):
    """Give up this process's lock of folder (the file stays, emptied: nobody holds it)."""
    handle = _held.pop(str(folder), None)
    if handle is not None:
        handle.truncate(0)
        handle.close()  # closing the file releases the flock
