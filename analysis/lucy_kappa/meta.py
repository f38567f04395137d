"""meta.json of a run folder: the run's parameters, its segments and its restart checksums
(and the commit it ran from, git_commit).

The deck writes it (deck.py) when a segment starts, at every checkpoint and at the end;
the readers check it here, so that a damaged or foreign file is named, not analysed.
"""

import json
import os
import subprocess
from pathlib import Path

from .lammps_output import RecordError
from .params import ParameterError

META = "meta.json"
# meta.json's record of the restart files: file name -> SHA-256 of its bytes (hex)
CHECKSUMS = "restart_sha256"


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
                          "move the folder aside or choose another output folder (out)") from None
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
    from .kinds import deck_kind
    folder = Path(folder)
    path = folder / META
    deck_name = deck_kind(kind).deck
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


def parameter_conflicts(old, new, resumable):
    """Names of parameters that differ between a folder's meta.json and this run.

    old, new: parameter dicts (old completed with the deck's ADDED_PARAMETERS,
    DeckParameters.completed); resumable: names that may change when a run is
    resumed (the deck's RESUMABLE_CHANGES).  out is where the folder is, not what it holds:
    a folder named another way (a relative or absolute path) or moved elsewhere resumes
    there, and meta.json records where it ran last.
    """
    return sorted(name for name in new if name not in resumable and name != "out"
                  and old.get(name) != new[name])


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


def run_cost(meta):
    """The run-cost fields every result type of the periodic fluid's decks carries, from
    meta.json: wall_seconds, core_seconds (core_seconds), mpi_ranks (each segment's, once)
    and kernels (None if none was recorded)."""
    return {"wall_seconds": meta.get("wall_seconds"),
            "core_seconds": round(core_seconds(meta), 3),
            "mpi_ranks": tuple(sorted({s["mpi_ranks"] for s in meta.get("segments", [])})),
            "kernels": kernels([meta]) or None}


def git_commit(repo):
    """Commit of the repository the deck runs from, or 'unknown'."""
    try:
        result = subprocess.run(["git", "-C", str(repo), "rev-parse", "HEAD"],
                                capture_output=True, text=True, timeout=10, check=True)
        dirty = subprocess.run(["git", "-C", str(repo), "status", "--porcelain", "-uno"],
                               capture_output=True, text=True, timeout=10).stdout.strip()
        return result.stdout.strip() + ("-dirty" if dirty else "")
    except (OSError, subprocess.SubprocessError):
        return "unknown"
