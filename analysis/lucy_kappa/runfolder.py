"""The output folder of a run of inputs/kappa.in or inputs/fluid.in, read without LAMMPS.

A folder holds meta.json (the run's parameters and its segments), files named by
the step at which the run segment that wrote them started,

    flux.<start>.dat  energy.<start>.dat  profile.<start>.dat  series.<start>.dat
    traj.<start>.lammpstrj  restart.<step>

and, while a run is active, the lock file of the process that writes it, and the
deck's two verdict files continue.in and stop.in and its reserve file (deck.py).

Merge rule: a run resumed from the restart file of step S supersedes every
record of earlier segments after step S (those came from a trajectory that was
interrupted and recomputed).  Segment k, starting at S_k, keeps the records with
S_k < step <= S_{k+1}; nothing is counted twice.

Replicas: independent copies of one state point (other seeds) live in
<folder>/replica1, <folder>/replica2, ..., each a run folder of its own; the
state point's result file sits in <folder> itself.

Completeness: a kill, a full disk or an I/O error can cut any file short or leave
a gap in it (LAMMPS's fix ave/time and ave/chunk go on writing after a failed
write, and say nothing).  record_steps reads the records of a file up to the
first one that is cut short or malformed, records_reach the unbroken run of a
kind's records over the segments, restart_is_complete checks a restart file's
end marker; find_restart resumes only from a complete restart file whose step
every kind of record reaches.  The thermo lines of log.lammps are checked like the
records (record_steps of kind "log"), though nothing is resumed from them.

Integrity: LAMMPS's read_restart does not check what it reads (a restart file with
a few bytes changed made it spin for more than ten minutes), so meta.json records
the SHA-256 of each restart file once the deck has found it complete
(meta.json's restart_sha256, deck.py), and choose_restart resumes only from a
restart file whose bytes still match.  A meta.json without that record is of a
run from before checksums were recorded: its restart file is accepted by its end
marker and records alone, once (deck.py records its checksum then and warns).

Lock: one process at a time writes a folder (acquire_lock); the lock of a
process that died (killed, or stopped by a LAMMPS ERROR) is gone with it.
"""

import errno
import fcntl
import grp
import hashlib
import json
import os
import pwd
import re
import socket
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

import numpy as np

from .params import ParameterError

META = "meta.json"
LOCK = "lock"
LOG = "log.lammps"
# meta.json's record of the restart files: file name -> SHA-256 of its bytes (hex)
CHECKSUMS = "restart_sha256"
# deck kind -> the result file its final analysis writes
RESULT_FILES = {"kappa": "kappa.json", "fluid": "transport.json"}
DECK_FILES = {"kappa": "inputs/kappa.in", "fluid": "inputs/fluid.in"}
# the files a run segment writes from its start step on (restart files are not segments)
RECORD_KINDS = ("flux", "energy", "profile", "series", "traj")
_SEGMENT_FILE = re.compile(r"^(?P<kind>[a-z]+)\.(?P<step>\d+)(\.dat|\.lammpstrj)?$")
# how each kind of record file is laid out: fix ave/time (a line per record), fix ave/chunk
# (a line 'step nchunks total', then a row per bin) or dump custom (frames)
# (and log.lammps: thermo lines among LAMMPS's other output)
RECORD_LAYOUTS = {"flux": "time", "energy": "time", "series": "time", "profile": "chunk",
                  "traj": "dump", "log": "thermo"}
# write_restart (29Sep2021) begins and ends every restart file with this string
RESTART_MAGIC = b"LammpS RestartT\0"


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
    """Write meta.json atomically, so that a reader never sees half a file.

    A write that fails (full disk) leaves meta.json as it was and no temporary file.
    """
    path = Path(folder) / META
    tmp = path.with_suffix(".json.tmp")
    try:
        tmp.write_text(json.dumps(meta, indent=1, sort_keys=True) + "\n")
    except OSError:
        tmp.unlink(missing_ok=True)
        raise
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
    missing = [name for name in spec.names()
               if name not in meta["params"] and name not in spec.ADDED_PARAMETERS]
    if missing:
        raise RecordError(f"{path}: params lack {', '.join(missing)}")
    try:
        params = spec.from_mapping(meta["params"])
    except ParameterError as error:
        raise RecordError(f"{path}: {error}") from None
    return params, meta


def kernels(metas):
    """The force kernels that meta.json's segments of the runs metas recorded, each once in
    the order first seen (empty if none did: segments from before kernels were recorded)."""
    seen = [segment["kernel"] for meta in metas for segment in meta.get("segments", [])
            if segment.get("kernel")]
    return tuple(dict.fromkeys(seen))


def core_seconds(meta):
    """Core-seconds of a run's segments: rank 0's CPU time times the ranks.

    Segments written before CPU time was recorded count their wall time, which includes
    any time the run was stopped.
    """
    return sum(segment.get("cpu_seconds", segment.get("wall_seconds", 0.0))
               * segment.get("mpi_ranks", 1) for segment in meta.get("segments", []))


def parameter_conflicts(old, new, resumable):
    """Names of parameters that differ between a folder's meta.json and this run.

    old, new: parameter dicts (old completed with the deck's ADDED_PARAMETERS,
    DeckParameters.completed); resumable: names that may change when a run is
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

    How far a running deck has got (runner's progress lines).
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


# ---------------------------------------------------------------- completeness

def restart_is_complete(path):
    """True if a restart file begins and ends with write_restart's marker.

    A write cut short (kill, full disk, I/O error) lacks the marker at the end.
    """
    marker = len(RESTART_MAGIC)
    try:
        with open(path, "rb") as handle:
            head = handle.read(marker)
            handle.seek(0, os.SEEK_END)
            if handle.tell() < 2 * marker:
                return False
            handle.seek(-marker, os.SEEK_END)
            return head == RESTART_MAGIC and handle.read(marker) == RESTART_MAGIC
    except OSError:
        return False


def _is_number(token):
    try:
        float(token)
    except ValueError:
        return False
    return True


def _row_ok(line, width):
    tokens = line.split()
    return len(tokens) == width and all(_is_number(t) for t in tokens)


def _header_width(path, first):
    """Number of words of a file's comment line '# <first> ...' (its columns), or None."""
    with open(path, "rb") as handle:
        for line in handle:
            if not line.startswith(b"#"):
                return None
            words = line[1:].split()
            if words[:1] == [first.encode()]:
                return len(words)
    return None


def _ave_time_records(lines, width):
    """(step, lines) of each record of fix ave/time lines (comment lines: step None)."""
    for line in lines:
        if line.startswith(b"#"):
            yield None, 1
        elif _row_ok(line, width) and line.split()[0].isdigit():
            yield int(line.split()[0]), 1
        else:
            return


def _ave_chunk_records(lines, width):
    """(step, lines) of each block of fix ave/chunk lines (comment lines: step None)."""
    i = 0
    while i < len(lines):
        if lines[i].startswith(b"#"):
            yield None, 1
            i += 1
            continue
        # 'step nchunks total-count': LAMMPS 2025 prints the count as a float (1295.9999999999998)
        head = lines[i].split()
        if len(head) != 3 or not (head[0].isdigit() and head[1].isdigit()
                                  and _is_number(head[2])):
            return
        nchunks = int(head[1])
        rows = lines[i + 1:i + 1 + nchunks]
        if len(rows) < nchunks or not all(_row_ok(row, width) for row in rows):
            return
        yield int(head[0]), 1 + nchunks
        i += 1 + nchunks


def _dump_records(lines, width=None):
    """(step, lines) of each frame of dump custom lines (9 lines of items, then the atoms)."""
    i = 0
    while i + 9 <= len(lines):
        item = lines[i:i + 9]
        if not (item[0] == b"ITEM: TIMESTEP" and item[1].strip().isdigit()
                and item[2] == b"ITEM: NUMBER OF ATOMS" and item[3].strip().isdigit()
                and item[4].startswith(b"ITEM: BOX BOUNDS")
                and item[8].startswith(b"ITEM: ATOMS")):
            return
        natoms, columns = int(item[3]), len(item[8].split()) - 2
        rows = lines[i + 9:i + 9 + natoms]
        if len(rows) < natoms or not all(_row_ok(row, columns) for row in rows):
            return
        yield int(item[1]), 9 + natoms
        i += 9 + natoms


def _thermo_records(lines, width=None):
    """(step, lines) of each line of a LAMMPS log (step None for all but thermo lines).

    A thermo line is all numbers, two or more, the first a step; the run's header,
    warnings and summary are other lines, so a thermo line that was lost or cut short is
    seen as a gap in the steps (contiguous_reach), not as the end of the records.
    """
    for line in lines:
        tokens = line.split()
        thermo = len(tokens) >= 2 and tokens[0].isdigit() and all(_is_number(t) for t in tokens)
        yield (int(tokens[0]) if thermo else None), 1


_RECORD_READERS = {"time": (_ave_time_records, "TimeStep"),
                   "chunk": (_ave_chunk_records, "Chunk"), "dump": (_dump_records, None),
                   "thermo": (_thermo_records, None)}


def record_steps(path, kind, offset=0):
    """(steps, offset) of the complete records of a <kind> file, read from byte offset on.

    Reading stops before the first record that is cut short or malformed: a
    write that failed leaves one, and what follows it is not contiguous.
    offset comes back as the byte after the last complete record, for a later
    call to go on from.  steps is a list of ints.
    """
    reader, first = _RECORD_READERS[RECORD_LAYOUTS[kind]]
    width = _header_width(path, first) if first else None
    if first and width is None:
        return [], offset
    with open(path, "rb") as handle:
        handle.seek(offset)
        data = handle.read()
    lines = data[:data.rfind(b"\n") + 1].split(b"\n")[:-1]
    steps, i = [], 0
    for step, count in reader(lines, width):
        offset += sum(len(line) + 1 for line in lines[i:i + count])
        i += count
        if step is not None:
            steps.append(step)
    return steps, offset


def contiguous_reach(steps, interval, start):
    """Last step of the unbroken sequence of records that continues from step start.

    steps: record steps in order; records come at the multiples of interval, so
    the record after step s is due at the next multiple of interval above s.
    Steps up to start are passed over (a segment's record at its start step
    repeats the last record of the segment before).  Returns start if the
    first record after start is missing.
    """
    reach = start
    for step in steps:
        if step <= reach:
            continue
        if step != (reach // interval + 1) * interval:
            break
        reach = step
    return reach


def record_interval(meta, kind):
    """Steps between two <kind> records of the run meta.json describes (0: none written).

    kind "log": the thermo lines of log.lammps, one per block in both decks.
    """
    if kind == "series":  # runs from before recordsteps recorded every sample
        return int(meta["derived"].get("recordsteps", meta["params"]["sample"]))
    if kind == "traj":
        return int(meta["params"].get("dump_every", 0))
    return int(meta["derived"]["blocksteps"])


def records_reach(folder, kind, interval):
    """Last step up to which the <kind> records, merged over the segments, are unbroken."""
    pieces = segments(folder, kind)
    merged = []
    for path, start, end in pieces:
        steps = np.array(record_steps(path, kind)[0], dtype=np.int64)
        merged.extend(steps[kept(steps, start, end)].tolist())
    return contiguous_reach(merged, interval, pieces[0][1] if pieces else 0)


def file_sha256(path):
    """SHA-256 of a file's bytes, as 64 hex digits."""
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for chunk in iter(lambda: handle.read(1 << 20), b""):
            digest.update(chunk)
    return digest.hexdigest()


@dataclass(frozen=True)
class RestartChoice:
    """The restart file a run resumes from, and the newer ones that failed their checksum.

    restart: (step, path), or None (no restart file qualifies); damaged: paths of newer
    restart files whose bytes no longer match the checksum meta.json recorded for them,
    newest first; unverified: True if restart comes from a folder whose meta.json records
    no checksums (a run from before they were recorded), accepted without one.
    """

    restart: Optional[tuple] = None
    damaged: tuple = ()
    unverified: bool = False


def choose_restart(folder):
    """The newest restart file to resume from, as a RestartChoice.

    A restart file qualifies if it is complete (restart_is_complete), every kind
    of record of the folder is unbroken up to its step (records_reach: a kill or
    a full disk can cut either short) and its SHA-256 is the one meta.json
    recorded for it; a file with no recorded checksum (a kill came before the
    deck found it complete) is passed over, one whose bytes changed is passed over
    and named in damaged.  Records after the chosen step are superseded by the
    resumed segment (the merge rule).
    """
    candidates = segment_files(folder, "restart")
    if not candidates:
        return RestartChoice()
    meta = read_meta(folder)
    recorded = meta.get(CHECKSUMS)
    intervals = {kind: record_interval(meta, kind) for kind in RECORD_KINDS
                 if segment_files(folder, kind)}
    reach = {kind: records_reach(folder, kind, interval)
             for kind, interval in intervals.items() if interval > 0}
    damaged = []
    for step, path in reversed(candidates):
        if not (restart_is_complete(path) and all(
                r >= step - step % intervals[kind] for kind, r in reach.items())):
            continue
        if recorded is None:
            return RestartChoice((step, path), unverified=True)
        if path.name not in recorded:
            continue
        try:
            intact = file_sha256(path) == recorded[path.name]
        except OSError:  # gone meanwhile (a running deck prunes old restart files)
            continue
        if intact:
            return RestartChoice((step, path), tuple(damaged))
        damaged.append(path)
    return RestartChoice(damaged=tuple(damaged))


def find_restart(folder):
    """Newest restart file to resume from, as (step, path), or None (choose_restart)."""
    return choose_restart(folder).restart


PROBE_BYTES = 1 << 16


def write_error(folder, size=PROBE_BYTES):
    """Why a write of size bytes into folder fails now, as 'No space left on device
    (ENOSPC)', or None.

    A probe file of size bytes, removed again: LAMMPS does not report why its
    writes failed, so the cause is asked of the file system directly.  It sees
    what statvfs does not: a user's or group's quota (EDQUOT, named by quota_text).
    """
    probe = Path(folder) / ".write-probe"
    try:
        with open(probe, "wb") as handle:
            handle.write(b"\0" * size)
            handle.flush()
            os.fsync(handle.fileno())
    except OSError as error:
        return os_error_text(error) + (quota_text(folder) if error.errno == errno.EDQUOT else "")
    finally:
        try:
            probe.unlink()
        except OSError:
            pass
    return None


def quota_text(folder):
    """Which quota a write into folder runs into, as ': the disk quota of user NAME (uid N)
    or group ... on the file system mounted at M (quota -s shows it)'."""
    mount = Path(folder).resolve()
    while not os.path.ismount(mount):
        mount = mount.parent
    uid, gid = os.geteuid(), os.getegid()
    try:
        user = pwd.getpwuid(uid).pw_name
    except KeyError:
        user = str(uid)
    try:
        group = grp.getgrgid(gid).gr_name
    except KeyError:
        group = str(gid)
    return (f": the disk quota of user {user} (uid {uid}) or group {group} (gid {gid}) on "
            f"the file system mounted at {mount} (quota -s shows it)")


def os_error_text(error):
    """An OSError's cause as 'No space left on device (ENOSPC)'."""
    name = errno.errorcode.get(error.errno, str(error.errno))
    return f"{error.strerror or error} ({name})"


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
