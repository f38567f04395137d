"""The Python side of inputs/kappa.in and inputs/fluid.in, called through LAMMPS's python command.

Each deck names its kind ("kappa" or "fluid", see KINDS): the module that parses its
parameters and the module that analyses its output folder.

prepare()     validates the parameters (and the -var names of lmp's command
              line), finds a restart file to resume from, writes meta.json and
              hands step counts back to the deck;
warn()        prints the warnings prepare() found into the folder's log;
checkpoint()  runs with every restart file (fix python/invoke): keeps the two
              newest restart files and the wall time in meta.json current;
finish()      records the end of the segment, runs the analysis, writes
              kappa.json and hands the summary line back to the deck.

Every rank runs these functions (the deck needs the same answers on all of
them); only rank 0 writes files.
"""

import importlib
import json
import os
import re
import subprocess
import time
from pathlib import Path

from lammps import lammps

from . import fluid_params
from . import params as deck_params
from .records import RecordError, latest_record_step

# deck kind -> (parameter module, analysis module name, the result file finish() writes)
KINDS = {"kappa": (deck_params, "kappa", "kappa.json"),
         "fluid": (fluid_params, "fluid", "transport.json")}

RESTART_NAME = re.compile(r"^restart\.(\d+)$")
KEEP_RESTARTS = 2
# -var names the deck reads besides its parameters: files, not physics
FILE_VARIABLES = ("repo", "plugin")
_segment = {}  # state of the running segment: folder, start time, meta


def restart_files(folder):
    """(step, path) of the restart files in folder, oldest first."""
    found = []
    if Path(folder).is_dir():
        for path in Path(folder).iterdir():
            match = RESTART_NAME.match(path.name)
            if match:
                found.append((int(match.group(1)), path))
    return sorted(found)


def find_restart(folder):
    """Newest restart file known to be complete, as (step, path), or None.

    The newest file may have been cut short by a kill while it was written;
    it is trusted only if a record of a later step exists, or if it is the
    final restart of a finished run (meta.json says so).
    """
    candidates = restart_files(folder)
    if not candidates:
        return None
    latest = latest_record_step(folder)
    finished_at = read_meta(folder).get("finished_step")
    for step, path in reversed(candidates):
        if step < latest or step == finished_at:
            return step, path
    return None


def read_meta(folder):
    """meta.json of an output folder as a dict ({} if there is none).

    Raises RecordError naming the file if it is not a JSON object whose
    'params' (if present) is an object.
    """
    path = Path(folder) / "meta.json"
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


def check_command_line(variables, defaults=deck_params.DEFAULTS):
    """Refuse -var options LAMMPS would accept silently but the deck would not use.

    variables: list of (name, values) from command_line_variables().  LAMMPS
    quietly defines a mistyped name (-var temp 0.5 leaves T at its default),
    keeps only the first of a repeated -var, and makes -var N 6 9 an index
    variable of which the deck reads the first value.
    """
    known = tuple(defaults) + FILE_VARIABLES
    seen = {}
    for name, values in variables:
        if name not in known:
            raise deck_params.ParameterError(
                f"unknown deck variable -var {name} (the deck's variables are "
                f"{', '.join(known)})")
        if name in seen:
            raise deck_params.ParameterError(
                f"-var {name} is given twice ({' '.join(seen[name])} and {' '.join(values)}); "
                "LAMMPS would silently use the first")
        if len(values) != 1:
            raise deck_params.ParameterError(
                f"-var {name} has {len(values)} values ({' '.join(values)}); the deck takes "
                "one value per variable")
        seen[name] = values


def write_meta(folder, meta):
    """Write meta.json atomically, so that a reader never sees half a file."""
    path = Path(folder) / "meta.json"
    tmp = path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(meta, indent=1, sort_keys=True) + "\n")
    os.replace(tmp, path)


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


def parameter_conflicts(old, new, resumable=deck_params.RESUMABLE_CHANGES):
    """Names of parameters that differ between a folder's meta.json and this run."""
    return sorted(name for name in new if name not in resumable and old.get(name) != new[name])


def _set(lmp, **values):
    """Set the deck's lk_* string variables (each must be declared in the deck).

    Values go as strings: lammps.set_variable() silently skips a falsy value such as 0 or "".
    """
    for name, value in values.items():
        if lmp.set_variable("lk_" + name, str(value) if str(value) else " ") != 0:
            raise RuntimeError(f"the deck declares no string variable lk_{name}")


def prepare(lmp_capsule, params_text, kind="kappa"):
    """Validate, pick fresh start or resume, and set the deck's lk_* variables."""
    lmp = lammps(ptr=lmp_capsule)
    spec = KINDS[kind][0]
    try:
        check_command_line(command_line_variables(), spec.DEFAULTS)
        p = spec.parse(params_text)
        folder = Path(p["out"])
        if folder.exists() and not folder.is_dir():
            raise deck_params.ParameterError(f"out = {folder} exists and is not a folder")
        # every rank tries (the answer must be the same on all of them); exist_ok makes
        # the ranks' attempts harmless to each other
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError as error:
            raise deck_params.ParameterError(
                f"cannot create output folder {folder}: {error.strerror}") from None
        if not os.access(folder, os.W_OK | os.X_OK):
            raise deck_params.ParameterError(f"output folder {folder} is not writable")
        old = read_meta(folder).get("params")
        if old is not None:
            conflicts = parameter_conflicts(old, p, spec.RESUMABLE_CHANGES)
            if conflicts:
                raise deck_params.ParameterError(
                    f"output folder {folder} holds a run with different parameters "
                    f"({', '.join(f'{n}: {old.get(n)} vs {p[n]}' for n in conflicts)}); "
                    "choose another -var out")
        restart = find_restart(folder)
    except (deck_params.ParameterError, OSError, ValueError) as error:
        _set(lmp, ok=0, message=_printable(error))
        return

    d = spec.derived(p)
    start = restart[0] if restart else 0
    if restart and start > d["nsteps"]:
        _set(lmp, ok=0, message=f"{folder} is already at step {start}, beyond the "
                                f"{d['nsteps']} steps that equil + run ask for")
        return
    _set(lmp, ok=1, resume=int(bool(restart)), restart=str(restart[1]) if restart else "none",
         start=start, **spec.deck_variables(d))

    repo = Path(__file__).resolve().parents[2]
    meta = read_meta(folder)
    meta.update(deck=kind, params=p, derived=d, lammps_version=lmp.version(),
                git_commit=git_commit(repo))
    meta.pop("finished_step", None)
    meta.setdefault("segments", []).append({
        "start_step": start,
        "restart_file": str(restart[1]) if restart else None,
        "mpi_ranks": lmp.extract_setting("world_size"),
        "started": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        "wall_seconds": 0.0,
    })
    _segment.update(folder=folder, t0=time.time(), meta=meta, kind=kind,
                    rank=lmp.extract_setting("world_rank"),
                    warnings=spec.warnings(p))
    if _segment["rank"] == 0:
        write_meta(folder, meta)


def _printable(text):
    """text made safe inside a quoted LAMMPS command: no quotes, no $ substitution."""
    return str(text).replace("'", '"').replace('"""', '"').replace("$", "S")


def _print_warnings(lmp, messages):
    """Print messages as WARNING lines through LAMMPS (screen and the folder's log)."""
    for message in messages:
        lmp.command(f'print """WARNING: {_printable(message)}"""')


def warn(lmp_capsule):
    """Print the warnings of prepare()."""
    _print_warnings(lammps(ptr=lmp_capsule), _segment.get("warnings", []))


def _record_wall_time():
    meta = _segment["meta"]
    meta["segments"][-1]["wall_seconds"] = round(time.time() - _segment["t0"], 3)
    meta["wall_seconds"] = round(sum(s["wall_seconds"] for s in meta["segments"]), 3)


def checkpoint(lmp_capsule):
    """Prune old restart files and keep meta.json's wall time current (rank 0)."""
    if _segment.get("rank") != 0:
        return
    for _, path in restart_files(_segment["folder"])[:-KEEP_RESTARTS]:
        path.unlink(missing_ok=True)
    _record_wall_time()
    write_meta(_segment["folder"], _segment["meta"])


def finish(lmp_capsule):
    """Close the segment, analyse the whole run, set lk_summary for the deck."""
    lmp = lammps(ptr=lmp_capsule)
    if _segment.get("rank") != 0:
        _set(lmp, summary="")
        return
    folder = _segment["folder"]
    _segment["meta"]["finished_step"] = int(lmp.get_thermo("step"))
    checkpoint(lmp_capsule)  # prunes restarts, records the wall time, writes meta.json
    _, analysis_name, result_file = KINDS[_segment["kind"]]
    analysis = importlib.import_module(f"{__package__}.{analysis_name}")
    try:
        result = analysis.analyse_folder(folder, write=True)
    except ValueError as error:
        _set(lmp, summary=_printable(f"WARNING: no result for {folder}: {error}"))
        return
    _print_warnings(lmp, result["warnings"])
    _set(lmp, summary=_printable(analysis.summary_line(result) + f"  [{folder}/{result_file}]"))
