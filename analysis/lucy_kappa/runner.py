"""Run the decks (inputs/kappa.in, inputs/fluid.in): single runs, runs to a target error, sweeps.

Every run goes through the deck itself (lmp or mpirun), so a sweep, a run to
a target error and a hand-typed `lmp -in inputs/kappa_T007.in` produce the
same output folders.  The deck resumes from its restart files, so rerunning
an interrupted command continues where it stopped, and a longer `run`
extends a finished run.  The deck also locks its output folder
(runfolder.acquire_lock): a second run on a folder in use stops with an
ERROR line naming the holder.

This module is the one place that builds deck command lines (deck_command)
and their environment (deck_environment).  Every door (lucy-kappa run, run
--target, --replicas, sweep, sweep-fluid, the Slurm array, the campaigns)
describes what it runs as one Job: the deck, its variables, which LAMMPS (lmp,
default $LUCY_KAPPA_LMP, else PATH's lmp) and mpirun, ranks, replicas and
environment; check_job refuses a job whose decks, plugin or LAMMPS are missing
before anything starts.  Runs start from a snapshot of the decks and the package
(deck_snapshot): LAMMPS reads a deck line by line as it runs, so editing inputs/
or analysis/ under a running job would otherwise change the job midway.

A deck's embedded Python (Debian's LAMMPS, PYTHON package) gets the Python of
the process that starts it (deck_environment): that environment's bin/ first on
PATH, where an embedded Python finds its prefix and so its site-packages (numpy,
STACIE), and the package of the deck snapshot first on PYTHONPATH.

A LAMMPS without the PYTHON package (lammps_features) cannot run the decks'
Python side; run_deck then does its work itself before and after lmp
(deck.prepare_outside, deck.finish_outside), with the same folder and files.

SIGINT and SIGTERM stop the runs cleanly while stop_on_signals holds (every door's
command): each deck run gets a file of its snapshot as -var run_while, whose removal stops
it at the end of its current block with a restart file (inputs/deck_stopped.in); the
launcher then waits for its runs, leaves no snapshot behind, prints where each folder
stands and exits with 128 + the signal (Stopped).  docs/stability.md has the cases.
"""

import csv
import ctypes
import dataclasses
import math
import os
import re
import shlex
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from concurrent.futures import ThreadPoolExecutor, as_completed
from contextlib import contextmanager
from dataclasses import dataclass, field
from functools import lru_cache, partial
from pathlib import Path
from typing import Optional

from . import deck as deck_side
from . import params as deck_params
from .fluid_params import FluidParams
from .kappa import INTERIOR_COLUMNS, interior_columns
from .params import KappaParams
from .plugin import REPO_ROOT, REPO_VARIABLE
from .results import RunCost, read_result
from .runfolder import (DECK_FILES, RESULT_FILES, RecordError, find_restart,
                        latest_record_step, parameter_conflicts, read_meta, replica_folder,
                        replica_folders)
from .study import read_rows

INPUTS = REPO_ROOT / "inputs"
DECK = REPO_ROOT / DECK_FILES["kappa"]
PARAMETERS = {"kappa": KappaParams, "fluid": FluidParams}
# the environment variable naming the LAMMPS executable every door runs (README)
LMP_VARIABLE = "LUCY_KAPPA_LMP"
# the include files that load the plugin, one per build folder of the checkout (build/ is
# CMake's default, for Debian's LAMMPS); each names the LAMMPS version it was built for
PLUGIN_INCLUDES = "build*/lucyplugin.lmp"
_BUILT_FOR = re.compile(r"\$\{lucy_lammps_version\} != (\d+)")
# Open MPI refuses to run as root without these (CI containers run as root)
MPI_ENV = {"OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1"}
# variables of a running MPI job: a child mpirun that inherits them believes it runs inside
# that job and fails
_LAUNCHER_PREFIXES = ("OMPI_MCA_", "PMIX_", "OMPI_APP_", "OMPI_COMM_", "ORTE_")


# replica k of a state point runs with seed + SEED_STRIDE (k - 1): the deck seeds the four
# strips' velocities with seed ... seed + 3
SEED_STRIDE = 10


class RunError(RuntimeError):
    """LAMMPS stopped with an error; the message holds its ERROR line."""


# the signals that stop the runs of a launcher cleanly (stop_on_signals)
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)
# the exit status of an lmp that a stop request ended (inputs/deck_stopped.in's quit)
STOPPED_STATUS = 3
# the file of a deck snapshot that the deck's fix halt_on_stop watches (-var run_while)
RUN_WHILE = "run_while"


class Stopped(SystemExit):
    """SIGINT or SIGTERM stopped the launcher's runs (stop_on_signals); the exit status is
    128 + the signal's number, as a shell reports a process that the signal ended."""


@dataclass
class Stopping:
    """The stop of this process's deck runs on SIGINT or SIGTERM (stop_on_signals).

    Not frozen: the signal handler and the runs change it.  signal: the first of
    STOP_SIGNALS that came (None: none yet); runs: the run_while file of each deck run
    going on -> its lmp (or mpirun) process; folders: output folder -> total steps of each
    run started, for the closing lines (standing).
    """

    signal: Optional[int] = None
    runs: dict = field(default_factory=dict)
    folders: dict = field(default_factory=dict)

    def check(self):
        """Raise Stopped if a signal asked for a stop: no run starts after it."""
        if self.signal is not None:
            raise Stopped(128 + self.signal)


STOPPING = Stopping()


def _tell(line):
    """Write line to stderr unbuffered: safe in a signal handler."""
    os.write(sys.stderr.fileno(), (line + "\n").encode())


def _on_signal(signum, frame):
    """The handler of STOP_SIGNALS under stop_on_signals: the first stops every run at the
    end of its block (its run_while file removed), the second kills them (SIGTERM to each
    lmp's process group) and gives the signals back to their default (a third ends this
    process)."""
    name = signal.Signals(signum).name
    if STOPPING.signal is None:
        STOPPING.signal = signum
        for run_while in list(STOPPING.runs):
            run_while.unlink(missing_ok=True)
        _tell(f"lucy-kappa: {name}: stopping {len(STOPPING.runs)} run(s) at the end of their "
              "current block, each with a restart file (a second signal kills them at once)")
        return
    for process in list(STOPPING.runs.values()):
        try:
            os.killpg(process.pid, signal.SIGTERM)
        except ProcessLookupError:
            pass
    for number in STOP_SIGNALS:
        signal.signal(number, signal.SIG_DFL)
    _tell(f"lucy-kappa: {name} again: killing {len(STOPPING.runs)} run(s) at once; each loses "
          "its work since its newest restart file (a third signal ends lucy-kappa itself)")


def standing(folder, nsteps):
    """One line: where the run of nsteps steps in folder stands, and what the same command
    does next."""
    folder = Path(folder)
    if read_meta(folder).get("finished_step", -1) >= nsteps:
        return f"lucy-kappa: {folder}: finished (step {nsteps})"
    restart, reached = find_restart(folder), latest_record_step(folder)
    if restart is None:
        return (f"lucy-kappa: {folder}: at step {max(reached, 0)} of {nsteps}, no restart file "
                "yet: the same command starts it again")
    step, path = restart
    if reached <= step:
        return (f"lucy-kappa: {folder}: stopped at step {step} of {nsteps}, {path.name} "
                "written: the same command resumes from it")
    return (f"lucy-kappa: {folder}: killed at step {reached} of {nsteps}: the same command "
            f"resumes from {path.name} (step {step})")


@contextmanager
def stop_on_signals():
    """While the block runs, SIGINT and SIGTERM stop this process's deck runs cleanly.

    The first signal removes the run_while file of every deck run going on, so that
    its lmp stops at the end of its current block with a restart file (every rank
    together: inputs/deck_stopped.in), and no run starts after it; the runs' threads
    then see Stopped, and once they all have ended the block prints one line per
    folder run (standing) and lets Stopped through (exit status 128 + the signal).
    A second signal kills the runs at once (_on_signal).  Runs start in sessions of
    their own (a terminal's Ctrl-C reaches this process alone).  Main thread only.
    """
    STOPPING.signal = None
    STOPPING.folders.clear()
    previous = {number: signal.signal(number, _on_signal) for number in STOP_SIGNALS}
    try:
        yield
    except Stopped:
        for folder, nsteps in sorted(STOPPING.folders.items()):
            _tell(standing(folder, nsteps))
        raise
    finally:
        for number, handler in previous.items():
            signal.signal(number, handler)


def _first_on(path_list, entry):
    """The os.pathsep-separated path_list (None: empty) with entry first, and once."""
    rest = [item for item in (path_list or "").split(os.pathsep) if item and item != entry]
    return os.pathsep.join([entry, *rest])


def deck_environment(base=None, package_root=Path(__file__).resolve().parents[1]):
    """Environment of a deck subprocess: base (default os.environ) without MPI launcher
    variables, with MPI_ENV, one OpenMP thread per rank unless base sets another, and this
    process's Python for the deck's embedded one: the bin/ of sys.executable first on PATH
    and package_root (the folder lucy_kappa is imported from) first on PYTHONPATH.

    os.environ is Python's copy taken at start-up: an in-process LAMMPS that has
    since initialised MPI as a singleton (and setenv()ed OMPI_MCA_*/PMIX_* at the
    C level) does not leak into it, and what it inherited is removed here.
    """
    base = os.environ if base is None else base
    env = {k: v for k, v in base.items() if not k.startswith(_LAUNCHER_PREFIXES)}
    env.setdefault("OMP_NUM_THREADS", "1")
    env["PATH"] = _first_on(env.get("PATH"), str(Path(sys.executable).parent))
    env["PYTHONPATH"] = _first_on(env.get("PYTHONPATH"), str(package_root))
    return dict(env, **MPI_ENV)


def default_lmp(environ=None):
    """The LAMMPS executable of a job that names none: $LUCY_KAPPA_LMP, else PATH's lmp."""
    return (os.environ if environ is None else environ).get(LMP_VARIABLE) or "lmp"


@dataclass(frozen=True)
class Job:
    """What one door of the command line runs: a deck, its variables and the LAMMPS it runs on.

    kind: "kappa" (inputs/kappa.in) or "fluid" (inputs/fluid.in); variables: deck
    variables (out, the output folder, is required to run; plugin, the include file of the
    plugin built for this LAMMPS, defaults to build/lucyplugin.lmp); lmp: the LAMMPS
    executable (default_lmp); mpirun: the mpirun of its MPI (None: mpirun_of(lmp)); ranks:
    MPI ranks of each run; replicas: single-rank copies of a kappa state point run side by
    side (replica_variables); environment: variables added to the deck's environment
    (deck_environment).
    """

    kind: str = "kappa"
    variables: dict = field(default_factory=dict)
    lmp: str = field(default_factory=default_lmp)
    mpirun: Optional[str] = None
    ranks: int = 1
    replicas: int = 1
    environment: dict = field(default_factory=dict)

    @property
    def folder(self):
        return Path(self.variables["out"])

    def with_variables(self, **variables):
        """This job with these deck variables added or changed."""
        return dataclasses.replace(self, variables=dict(self.variables, **variables))

    def replica_jobs(self):
        """The single-rank jobs of this job's replicas (replica_variables)."""
        return [dataclasses.replace(self, variables=variables, ranks=1, replicas=1)
                for variables in replica_variables(self.variables, self.replicas)]

    def command(self, variables=None, deck=None):
        """The deck command line (deck_command) of variables (default this job's) on deck
        (default the job's deck in the repository)."""
        return deck_command(self.variables if variables is None else variables, self.ranks,
                            lmp=self.lmp, mpirun=self.mpirun,
                            deck=deck or REPO_ROOT / DECK_FILES[self.kind])

    def lucy_kappa_command(self):
        """The same job as a `lucy-kappa run` command line, run by this Python: the form the
        Slurm array runs (it stops cleanly on SIGTERM: stop_on_signals) and a LAMMPS without
        PYTHON needs (the command does the decks' Python side around lmp)."""
        command = [sys.executable, "-m", __package__, "run", "--deck", self.kind,
                   "--lmp", self.lmp, "--np", str(self.ranks)]
        if self.mpirun:
            command += ["--mpirun", self.mpirun]
        if self.replicas > 1:
            command += ["--replicas", str(self.replicas)]
        return command + [f"{name}={value}" for name, value in self.variables.items()]


def plugin_for(version, repo=REPO_ROOT):
    """The include file (PLUGIN_INCLUDES) of the checkout's plugin built for LAMMPS version
    (YYYYMMDD), build/ first; None if no build folder holds one."""
    found = sorted(Path(repo).glob(PLUGIN_INCLUDES), key=lambda path: path.parent.name != "build")
    for path in found:
        built_for = _BUILT_FOR.search(path.read_text(errors="replace"))
        if built_for and int(built_for.group(1)) == version:
            return path
    return None


def check_job(job, repo=REPO_ROOT):
    """Refuse, before anything starts, a job whose deck, parameters, LAMMPS or plugin is
    missing or wrong, in that order (a mistyped value needs no LAMMPS to be told).

    Raises RunError naming the path looked for and the fix, ParameterError naming the
    parameter (a job with an output folder: one run's).  Returns job, with plugin=, when
    the job names none, the checkout's build of the plugin for its LAMMPS (plugin_for).
    """
    deck = repo / DECK_FILES[job.kind]
    if not deck.is_file():
        raise RunError(f"no deck {deck}: lucy_kappa runs the decks of the checkout it is "
                       f"installed from (pip install -e . in the checkout), or of "
                       f"${REPO_VARIABLE}: set {REPO_VARIABLE}=<checkout>")
    if "out" in job.variables:
        check_parameters(job)
    if shutil.which(job.lmp) is None:
        raise RunError(f"no LAMMPS executable {job.lmp} (on PATH or as a path): give --lmp "
                       f"PATH or set {LMP_VARIABLE}")
    if "plugin" in job.variables:
        plugin = repo / job.variables["plugin"]
        if not plugin.is_file():
            raise RunError(f"no LUCY plugin {plugin} (plugin=): build one for this LAMMPS with  "
                           "cmake -B build-X -D LAMMPS_ROOT=<its install prefix> && cmake "
                           "--build build-X  and give plugin=build-X/lucyplugin.lmp")
        return job
    version = lammps_of(job.lmp)[0]
    plugin = plugin_for(version, repo)
    if plugin is None:
        raise RunError(f"no LUCY plugin for LAMMPS {version} ({job.lmp}) in {repo}/"
                       f"{PLUGIN_INCLUDES}: build it with  cmake -B build-{version} -D "
                       f"LAMMPS_ROOT=<its install prefix> && cmake --build build-{version}  "
                       "(Debian's LAMMPS: cmake -B build && cmake --build build), or give "
                       "plugin=<its build>/lucyplugin.lmp")
    return job.with_variables(plugin=str(plugin))


MONTHS = ("Jan", "Feb", "Mar", "Apr", "May", "Jun", "Jul", "Aug", "Sep", "Oct", "Nov", "Dec")


def lammps_features(help_text):
    """(version as YYYYMMDD, installed packages) from the output of `lmp -h`."""
    date = re.search(r"Simulator - (\d{1,2}) (\w{3}) (\d{4})", help_text)
    packages = re.search(r"Installed packages:\s*\n\s*\n(.*?)(\n\s*\n|\Z)", help_text, re.S)
    if not date or date.group(2) not in MONTHS or not packages:
        raise RunError("not the help text of a LAMMPS executable (no version or no "
                       "'Installed packages:')")
    day, month, year = int(date.group(1)), MONTHS.index(date.group(2)) + 1, int(date.group(3))
    return year * 10000 + month * 100 + day, frozenset(packages.group(1).split())


@lru_cache(maxsize=None)
def lammps_of(lmp):
    """(version, packages) of the lmp executable lmp (see lammps_features), asked once per
    process: a sweep or a run to a target error starts it many times."""
    try:
        result = subprocess.run([lmp, "-h"], capture_output=True, text=True, timeout=60,
                                env=deck_environment(), stdin=subprocess.DEVNULL)
    except OSError as error:
        raise RunError(f"cannot run {lmp}: {error}") from None
    try:
        return lammps_features(result.stdout)
    except RunError as error:
        raise RunError(f"{lmp} -h: {error}") from None


def mpirun_of(lmp):
    """The mpirun of the MPI that lmp was built with: the one in lmp's own folder (Debian's
    /usr/bin, or the virtual environment of PyPI's LAMMPS with its MPICH), else PATH's."""
    found = shutil.which(lmp)
    beside = Path(found).parent / "mpirun" if found else None
    return str(beside) if beside is not None and beside.is_file() else "mpirun"


@lru_cache(maxsize=None)
def oversubscribe_options(mpirun):
    """Open MPI refuses more ranks than cores unless told --oversubscribe; MPICH's mpirun
    (hydra) knows no such option and needs none."""
    try:
        version = subprocess.run([mpirun, "--version"], capture_output=True, text=True,
                                 timeout=60, stdin=subprocess.DEVNULL).stdout
    except (OSError, subprocess.SubprocessError):
        return ()
    return ("--oversubscribe",) if "Open MPI" in version or "OpenRTE" in version else ()


def deck_command(variables, ranks=1, lmp="lmp", mpirun=None, deck=DECK):
    """Command line that runs a deck (default inputs/kappa.in) with -var NAME VALUE each.

    With ranks > 1 it starts under mpirun (default: mpirun_of(lmp)).
    """
    command = [lmp, "-in", str(deck), "-log", "none"]
    for name, value in variables.items():
        command += ["-var", name, str(value)]
    if ranks > 1:
        mpirun = mpirun or mpirun_of(lmp)
        command = [mpirun, "-np", str(ranks), *oversubscribe_options(mpirun)] + command
    return command


@contextmanager
def deck_snapshot(inputs=INPUTS):
    """A temporary copy of the decks to run from; yields its root, to be given as -var repo.

    The root is the repository in miniature: inputs/*.in copied from inputs, the
    package copied to analysis/lucy_kappa (the deck imports its Python side from
    ${repo}/analysis, and imports some modules only at the end of the run: a package
    edited meanwhile would otherwise finish the run with other code than it began
    with), build/ linked to the repository's (the plugin is loaded once, at the
    start).  Removed when the block ends.
    """
    with tempfile.TemporaryDirectory(prefix="lucy-kappa-decks-") as root:
        root = Path(root)
        (root / "inputs").mkdir()
        for deck in Path(inputs).glob("*.in"):
            shutil.copy2(deck, root / "inputs" / deck.name)
        shutil.copytree(Path(__file__).parent, root / "analysis" / __package__,
                        ignore=shutil.ignore_patterns("__pycache__"))
        (root / "build").symlink_to(REPO_ROOT / "build")
        yield root


def snapshot_environment(snapshot, base=None):
    """deck_environment(base) for a deck run from the deck_snapshot at snapshot: the
    embedded Python imports the snapshot's package copy, which finds this checkout (its
    build/ and git commit) through $LUCY_KAPPA_REPO."""
    env = deck_environment(base, package_root=Path(snapshot) / "analysis")
    env.setdefault(REPO_VARIABLE, str(REPO_ROOT))
    return env


def say(line):
    """Print one whole line in a single write: lines of concurrent runs do not interleave."""
    sys.stdout.write(line + "\n")
    sys.stdout.flush()


def _progress_reporter(folder, nsteps, label, stop, every=15.0):
    """Print percent done from the newest record, every `every` seconds until stop is set."""
    while not stop.wait(every):
        try:
            step = latest_record_step(folder)
        except OSError:
            continue
        if step > 0:
            say(f"  {label}: {100.0 * step / nsteps:5.1f} % (step {step} of {nsteps})")


def run_deck(job, label="", progress_every=15.0, inputs=INPUTS):
    """Run the deck of a Job once, to completion, from a snapshot of inputs; return its result.

    job.variables: 'out' required (repo is set to the snapshot); job.kind: "kappa"
    (inputs/kappa.in, kappa.json) or "fluid" (inputs/fluid.in, transport.json); job.lmp
    without PYTHON needs variables['plugin'], a plugin built for it.  The job's own
    Segment (deck.prepare_outside) carries a LAMMPS without PYTHON from before lmp to
    after it, so runs side by side keep to their own folders.  Raises RunError with
    LAMMPS's ERROR line, Stopped if a signal asked for a stop (stop_on_signals) before
    the run finished.
    """
    variables, kind = job.variables, job.kind
    folder = Path(variables["out"])
    nsteps = _parameters(variables, kind).derived.nsteps
    version, packages = lammps_of(job.lmp)
    outside = "PYTHON" not in packages
    STOPPING.check()
    STOPPING.folders[folder] = nsteps
    stop = threading.Event()
    reporter = threading.Thread(target=_progress_reporter,
                                args=(folder, nsteps, label or str(folder), stop, progress_every),
                                daemon=True)
    reporter.start()
    try:
        with deck_snapshot(inputs) as snapshot:
            run_while = snapshot / RUN_WHILE
            run_while.touch()
            deck_variables = dict(variables, repo=snapshot, run_while=run_while)
            segment = None
            if outside:
                segment, deck_variables["lk_setup"] = _prepare_outside(
                    variables, kind, version, job.ranks, snapshot)
            command = job.command(deck_variables, deck=snapshot / DECK_FILES[kind])
            result = None
            try:
                result = _run_stoppable(command, dict(snapshot_environment(snapshot),
                                                      **job.environment), run_while)
            finally:
                errors = [line for line in (result.stdout + result.stderr).splitlines()
                          if "ERROR" in line] if result else ["interrupted"]
                stopped = result is not None and result.returncode == STOPPED_STATUS
                if outside and stopped and not errors:
                    failure = deck_side.stopped_outside(segment)
                    if failure:
                        raise RunError(f"ERROR: {failure}")
                elif outside and (result is None or result.returncode != 0 or errors):
                    deck_side.abandon_outside(segment)
                elif outside:
                    _, warnings, failure = deck_side.finish_outside(segment)
                    if failure:
                        raise RunError(f"ERROR: {failure}")
                    for message in warnings:
                        say(f"WARNING: {message}")
    finally:
        stop.set()
    if result.returncode != 0 or errors:
        STOPPING.check()  # a run stopped, killed or refused at its start by the stop asked for
        if stopped and not errors:
            raise RunError(f"{folder}: the run stopped at its last block because {run_while} "
                           "was removed, though lucy-kappa asked for no stop: the same command "
                           "resumes it")
        detail = errors[0] if errors else (result.stderr.strip().splitlines() or ["no output"])[-1]
        raise RunError(f"{shlex.join(command)} failed (exit {result.returncode}): {detail}")
    result_file = folder / RESULT_FILES[kind]
    if not result_file.is_file():
        warnings = [line for line in result.stdout.splitlines() if "WARNING: no result" in line]
        raise RunError(warnings[0] if warnings else f"{folder}: the run wrote no {result_file.name}")
    return read_result(folder, kind)


_LIBC = ctypes.CDLL(None, use_errno=True)
PR_SET_PDEATHSIG = 1  # <linux/prctl.h>


def _die_with_parent():
    """In a deck's child process before exec: SIGKILL it when the thread that started it
    ends (prctl PR_SET_PDEATHSIG), so that a launcher killed outright (kill -9, a lost
    node) leaves no lmp running without it."""
    _LIBC.prctl(PR_SET_PDEATHSIG, signal.SIGKILL)


def _run_stoppable(command, env, run_while):
    """subprocess.run of a deck command whose -var run_while is run_while, its output
    captured, known to STOPPING while it runs, and in a session of its own: a terminal's
    Ctrl-C reaches this process alone, which stops the run through run_while.  The run
    dies with this process (_die_with_parent)."""
    with subprocess.Popen(command, cwd=REPO_ROOT, stdout=subprocess.PIPE,
                          stderr=subprocess.PIPE, text=True, env=env, stdin=subprocess.DEVNULL,
                          start_new_session=True, preexec_fn=_die_with_parent) as process:
        STOPPING.runs[run_while] = process
        try:
            if STOPPING.signal is not None:  # the signal came before the run was known
                run_while.unlink(missing_ok=True)
            stdout, stderr = process.communicate()
        finally:
            STOPPING.runs.pop(run_while, None)
    return subprocess.CompletedProcess(command, process.returncode, stdout, stderr)


def finished_result(folder, kind):
    """The result of a finished run folder of deck kind ("kappa" or "fluid").

    Its result file; or, when that file is not one this version reads (written by an
    older one, with other entries), the folder's records analysed again and the file
    rewritten.
    """
    try:
        return read_result(folder, kind)
    except RecordError:
        return deck_side.analysis_of(kind).analyse_folder(folder, write=True)


def _parameters_text(variables, kind="kappa"):
    """The deck's lk_params text for these variables (the deck's defaults elsewhere)."""
    spec = PARAMETERS[kind]
    p = spec.defaults()
    p.update((name, value) for name, value in variables.items() if name in p)
    return " ".join(f"{name}={p[name]}" for name in spec.names())


def _parameters(variables, kind="kappa"):
    """The deck's parsed parameters for these variables (the deck's defaults elsewhere)."""
    return PARAMETERS[kind].parse(_parameters_text(variables, kind))


def check_parameters(job):
    """The parsed parameters of the run of a Job (its deck's defaults where it gives none);
    ParameterError names the first that is wrong."""
    return _parameters(job.variables, job.kind)


def _prepare_outside(variables, kind, version, ranks, snapshot):
    """The deck's Python side before lmp, for a LAMMPS without PYTHON; returns (its
    Segment, the -var lk_setup file)."""
    try:
        segment, commands = deck_side.prepare_outside(_parameters_text(variables, kind), kind,
                                                      version, ranks)
    except deck_params.ParameterError as error:
        raise RunError(f"ERROR: {error}") from None
    setup = snapshot / "lk_setup.in"
    setup.write_text(commands)
    return segment, setup


def is_finished(folder, variables, kind="kappa"):
    """True if folder holds a finished run with these variables and its result file."""
    meta = read_meta(folder)
    if not (Path(folder) / RESULT_FILES[kind]).is_file() or "finished_step" not in meta:
        return False
    p = _parameters(dict(variables, out=str(folder)), kind)
    spec = PARAMETERS[kind]
    # a finished run of other parameters (e.g. another ratio, which point_folder does not
    # name) is not this point's: the deck then refuses the folder, loudly
    if parameter_conflicts(spec.completed(meta.get("params", {})), p.as_dict(),
                           spec.RESUMABLE_CHANGES):
        return False
    return meta["finished_step"] >= p.derived.nsteps


def replica_variables(variables, replicas):
    """Deck variables of each of `replicas` independent copies of a state point.

    Replica k runs in <out>/replica<k> with seed + SEED_STRIDE (k - 1), so replica 1
    is the trajectory a single run with these variables would follow.
    """
    seed = int(variables.get("seed", KappaParams.defaults()["seed"]))
    return [dict(variables, out=str(replica_folder(variables["out"], k)),
                 seed=seed + SEED_STRIDE * (k - 1)) for k in range(1, replicas + 1)]


def run_point(job, label="", log=say):
    """Run the kappa state point of a Job; return its KappaResult.

    job.replicas = 1: one run of job.ranks MPI ranks in variables['out'] (run_deck).
    job.replicas > 1: that many single-rank replicas side by side (Job.replica_jobs),
    each resumable on its own, merged into <out>/kappa.json (kappa.analyse_folder).
    """
    if job.replicas == 1:
        return run_deck(job, label=label)
    from .kappa import analyse_folder
    folder = job.folder
    if job.ranks != 1:
        raise ValueError(f"replicas run on one rank each: got {job.ranks} ranks and "
                         f"{job.replicas} replicas")
    if read_meta(folder):
        raise ValueError(f"output folder {folder} holds a single run, not replicas: choose "
                         "another out")
    existing = len(replica_folders(folder))
    if existing > job.replicas:
        raise ValueError(f"output folder {folder} holds {existing} replicas: ask for at least "
                         f"{existing}")
    tasks = [(f"replica {k}", partial(run_deck, replica, label=f"{label or folder} replica {k}"))
             for k, replica in enumerate(job.replica_jobs(), start=1)]
    _, failures = run_all(tasks, jobs=job.replicas, log=log)
    if failures:
        raise RunError("; ".join(failures))
    return analyse_folder(folder, write=True)


GROWTH = 4.0  # run_to_target's largest extension, a multiple of the run so far

# automatic_replicas: measured on 2 cores only (docs/performance.md), so it uses at most these
AUTO_REPLICAS_MAX = 2


def automatic_replicas(target, ranks):
    """Replicas `lucy-kappa run` uses when not told how many.

    A run to a target error that names no MPI rank count runs one single-rank
    replica per core, up to AUTO_REPLICAS_MAX: on 2 cores two replicas reached
    5 % sooner than two ranks or one rank for every strip size measured
    (docs/performance.md).  Anything else is one run.
    """
    cores = len(os.sched_getaffinity(0))
    if target and ranks is None and cores >= 2:
        return min(cores, AUTO_REPLICAS_MAX)
    return 1


def point_is_finished(job):
    """True if the state point's run of a Job (or every one of its replicas) is finished."""
    if job.replicas == 1:
        return is_finished(job.folder, job.variables)
    return ((job.folder / RESULT_FILES["kappa"]).is_file()
            and all(is_finished(replica.folder, replica.variables)
                    for replica in job.replica_jobs()))


def run_to_target(job, target, chunk, max_run, log=say):
    """Extend the state point of a Job until kappa's relative standard error is at most target.

    Starts with variables['run'] time units of production (default of the
    deck if absent) in each replica, then extends every replica in steps of
    at least `chunk` time units, aiming at the length that the error's
    1/sqrt(t) fall predicts but at most GROWTH times the current length,
    never beyond max_run.  Returns the final KappaResult with its cost.
    """
    if not 0 < target < 1:
        raise ValueError(f"target relative error must be in (0, 1), got {target}")
    run = float(job.variables.get("run", KappaParams.defaults()["run"]))
    started = time.time()
    while True:
        job = job.with_variables(run=run)
        result = run_point(job, label=f"run {run:g}", log=log)
        relative = result.kappa.relative_error()
        log(f"run {run:g}: kappa = {result.kappa.value:.4g} +/- {result.kappa.error:.2g} "
            f"(relative {relative:.3f}, target {target})")
        if relative <= target or run >= max_run:
            break
        # an early error estimate is itself noisy: grow at most GROWTH-fold per extension,
        # so that one bad estimate cannot run far past the target.  The aim is the predicted
        # length itself, with no margin: an extension costs a LAMMPS start and an analysis,
        # about 2 s for 4(18x18), where a 10 % margin at 12 000 time units costs about 6 s
        predicted = min(run * (relative / target) ** 2, GROWTH * run)
        run = min(max_run, max(run + chunk, chunk * math.ceil(predicted / chunk)))
    atoms = 4 * result.N * result.M
    steps = round((result.equil + result.run) / result.dt)
    result = dataclasses.replace(result, cost=RunCost(
        reached=relative <= target, relative_error=relative, target=target, run=result.run,
        steps=steps, particle_steps=steps * atoms * job.replicas,
        wall_seconds_this_call=round(time.time() - started, 1),
        wall_seconds_total=result.wall_seconds, core_seconds_total=result.core_seconds,
        mpi_ranks=job.ranks, replicas=job.replicas))
    result.write(job.folder / RESULT_FILES["kappa"])
    return result


def read_state_points(path):
    """Rows of a CSV in the layout of studies/table1/points.csv ('#' lines are comments)."""
    rows = read_rows(path)
    required = {"N", "M", "thermostat", "T", "run_length"}
    if not rows or not required <= set(rows[0]):
        raise ValueError(f"{path}: needs a header with at least {', '.join(sorted(required))}")
    seen = {}
    for number, row in enumerate(rows, start=2):
        empty = [name for name in sorted(required) if not (row.get(name) or "").strip()]
        if empty:
            raise ValueError(f"{path}, row {number}: no value for {', '.join(empty)}")
        for name in ("N", "M"):
            if not row[name].strip().isdigit() or int(row[name]) < 1:
                raise ValueError(f"{path}, row {number}: {name} must be a positive integer, "
                                 f"got '{row[name]}'")
        for name in ("T", "run_length"):
            try:
                if not (math.isfinite(float(row[name])) and float(row[name]) > 0):
                    raise ValueError
            except ValueError:
                raise ValueError(f"{path}, row {number}: {name} must be a positive number, "
                                 f"got '{row[name]}'") from None
        if row["thermostat"] not in deck_params.THERMOSTATS:
            raise ValueError(f"{path}, row {number}: thermostat must be G or N, "
                             f"got '{row['thermostat']}'")
        # rows of one state point would share an output folder (point_folder)
        key = (int(row["N"]), int(row["M"]), row["thermostat"], float(row["T"]))
        if key in seen:
            raise ValueError(f"{path}, rows {seen[key]} and {number}: the same state point "
                             f"(N, M, thermostat, T) = {key} twice; they would share one "
                             "output folder")
        seen[key] = number
    return rows


# parameters that shape a trajectory but are named in a folder only when not at their default
NAMED_WHEN_CHANGED = ("ratio", "h", "tau_scale")


def point_folder(root, variables):
    """Output folder of a state point, named by every parameter that shapes its trajectory.

    T, thermostat, N, M, dt (dt = auto resolved) and seed always appear; the others only when
    they differ from the deck's defaults, so that the usual folders keep short names.
    """
    defaults = KappaParams.defaults()
    p = dict(defaults, **variables)
    dt = deck_params.automatic_timestep(float(p["T"])) if p["dt"] == "auto" else p["dt"]
    name = f"T{p['T']}_{p['thermostat']}_N{p['N']}_M{p['M']}_dt{dt}_seed{p['seed']}"
    for key in NAMED_WHEN_CHANGED:
        default = defaults[key]
        if str(p[key]) != str(default) and float(p[key]) != float(default):
            name += f"_{key}{p[key]}"
    return Path(root) / name


TABLE_COLUMNS = ("N", "M", "thermostat", "T", "run_length", "dt", "kappa", "kappa_err",
                 "kappa_flux", "kappa_flux_err", "kappa_reservoir", "kappa_reservoir_err",
                 "kappa_enskog", "kappa_paper", "potential_fraction", "potential_fraction_err",
                 "error_converged", *INTERIOR_COLUMNS, "wall_seconds", "mpi_ranks", "folder")


def table_row(row, result, folder):
    """One results-table row from a state point's CSV row and its KappaResult."""
    r = result
    fraction = r.potential_fraction
    return {"N": r.N, "M": r.M, "thermostat": r.thermostat, "T": r.T, "run_length": r.run,
            "dt": r.dt, "kappa": r.kappa.value, "kappa_err": r.kappa.error,
            "kappa_flux": r.kappa_flux.value, "kappa_flux_err": r.kappa_flux.error,
            "kappa_reservoir": r.kappa_reservoir.value,
            "kappa_reservoir_err": r.kappa_reservoir.error, "kappa_enskog": r.kappa_enskog,
            "kappa_paper": row.get("kappa_paper", ""),
            "potential_fraction": fraction.value if fraction else None,
            "potential_fraction_err": fraction.error if fraction else None,
            "error_converged": r.error_converged, **interior_columns(r.interior),
            "wall_seconds": r.wall_seconds,
            "mpi_ranks": " ".join(str(ranks) for ranks in r.mpi_ranks or ()),
            "folder": str(folder)}


def sweep_points(points_csv, root, job=None, run_scale=1.0):
    """(number, CSV row, Job) of every state point of points_csv: job (default Job()) with
    the point's variables added to its own, run_length times run_scale, and its folder in
    root (point_folder)."""
    job = job or Job()
    points = []
    for index, row in enumerate(read_state_points(points_csv), start=1):
        variables = dict(job.variables, N=int(row["N"]), M=int(row["M"]),
                         thermostat=row["thermostat"], T=float(row["T"]),
                         run=float(row["run_length"]) * run_scale)
        variables["out"] = str(point_folder(root, variables))
        points.append((index, row, dataclasses.replace(job, variables=variables)))
    return points


def sweep(points_csv, root, job=None, jobs=1, run_scale=1.0, target=None, max_run_scale=4.0,
          log=say):
    """Run every state point of points_csv, skipping finished ones; return table rows.

    job: what every point runs (Job: its LAMMPS, ranks and replicas per point, and deck
    variables for every point, e.g. dt, equil); jobs: state points at the same time (jobs *
    ranks * replicas should not exceed the cores).  run_scale multiplies each row's
    run_length; with a target relative error, runs are extended up to max_run_scale times
    it.  A point whose run stops with an ERROR line (a refused parameter, a full disk) is
    logged as failed with that line and the others go on (run_all); rerunning the sweep
    resumes it.
    """
    todo = sweep_points(points_csv, root, job, run_scale)

    def one(index, row, point):
        variables = point.variables
        label = (f"[{index}/{len(todo)}] 4({variables['N']}x{variables['M']}) "
                 f"{variables['thermostat']} T={variables['T']:g} run {variables['run']:g}")
        folder = point.folder
        if point_is_finished(point):
            log(f"{label}: finished before, skipped")
            return table_row(row, finished_result(folder, "kappa"), folder)
        resumed = " (resuming)" if read_meta(folder) or replica_folders(folder) else ""
        log(f"{label}: running{resumed} in {folder}")
        if target:
            result = run_to_target(point, target, chunk=variables["run"] / 2,
                                   max_run=variables["run"] * max_run_scale,
                                   log=lambda message: log(f"{label}: {message}"))
        else:
            result = run_point(point, label=label, log=log)
        log(f"{label}: kappa = {result.kappa.value:.4g} +/- {result.kappa.error:.2g} "
            f"({result.wall_seconds or 0:.0f} s)")
        return table_row(row, result, folder)

    tasks = [(f"state point {index}", partial(one, index, row, point))
             for index, row, point in todo]
    return run_all(tasks, jobs, log)


def run_all(tasks, jobs=1, log=say):
    """Run tasks, `jobs` at a time; return (their results in order, failure messages).

    tasks: (label, function of no arguments) pairs.  A task that raises
    RunError, ValueError or OSError is a failure, logged as it happens; the
    others go on.  After a stop asked for by a signal (stop_on_signals) no task
    starts, and Stopped comes out once the tasks going on have ended.
    """
    with ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
        futures = {pool.submit(_unless_stopped, task): label for label, task in tasks}
        failures = []
        for future in as_completed(futures):
            error = future.exception()
            if isinstance(error, (RunError, ValueError, OSError)):
                failures.append(f"{futures[future]}: {error}")
                log(f"{futures[future]} failed: {error}")
    results = [future.result() for future in futures
               if not isinstance(future.exception(), (RunError, ValueError, OSError))]
    if failures:
        print("\n".join(failures), file=sys.stderr)
    return results, failures


def _unless_stopped(task):
    """task(), unless a signal has asked for a stop (Stopped)."""
    STOPPING.check()
    return task()


# columns of an inputs/fluid.in points file; the optional ones (empty or absent: the deck's
# default) let a file keep the settings of runs made before the defaults changed
FLUID_POINT_COLUMNS = ("T", "L", "shear_rate", "run", "dt", "shear_dynamics")
FLUID_OPTIONAL_COLUMNS = ("Lx", "Ly", "sample", "average", "skin")


def fluid_point_variables(row):
    """Deck variables of one row of an inputs/fluid.in points file (a csv.DictReader row)."""
    missing = [name for name in FLUID_POINT_COLUMNS if not row.get(name)]
    if missing:
        raise ValueError(f"fluid point {row} has no {', '.join(missing)}")
    return {name: row[name] for name in FLUID_POINT_COLUMNS + FLUID_OPTIONAL_COLUMNS
            if row.get(name)}


def fluid_folder(root, row):
    """Output folder of an inputs/fluid.in point, named by its CSV values as written
    (L<Lx>x<Ly> for a box whose row gives the two sides)."""
    rate = row["shear_rate"]
    dynamics = "" if float(rate) == 0 else f"_{row['shear_dynamics']}"
    sides = f"{row['Lx']}x{row['Ly']}" if row.get("Lx") else row["L"]
    return Path(root) / f"T{row['T']}_L{sides}_rate{rate}{dynamics}_dt{row['dt']}"


def sweep_fluid(points_csv, root, job=None, jobs=1, log=say):
    """Run every inputs/fluid.in point of points_csv, skipping finished ones.

    points_csv: columns FLUID_POINT_COLUMNS and optionally FLUID_OPTIONAL_COLUMNS
    ('#' lines are comments), as studies/transport/points.csv; job: what every point runs
    (Job of kind "fluid": its LAMMPS, ranks, and deck variables for every point, e.g.
    plugin).  Returns (TransportResults, failures).
    """
    job = job or Job(kind="fluid")
    from .fluid import summary_line
    rows = read_rows(points_csv)

    def one(index, row):
        point = job.with_variables(**fluid_point_variables(row), out=str(fluid_folder(root, row)))
        variables = point.variables
        label = f"[{index}/{len(rows)}] {point.folder.name}"
        if is_finished(variables["out"], variables, "fluid"):
            log(f"{label}: finished before, skipped")
            return finished_result(variables["out"], "fluid")
        log(f"{label}: running in {variables['out']}")
        result = run_deck(point, label=label)
        log(f"{label}: {summary_line(result)}")
        return result

    tasks = [(f"point {index}", partial(one, index, row))
             for index, row in enumerate(rows, start=1)]
    return run_all(tasks, jobs, log)


def write_table(rows, path):
    """Write results-table rows as CSV with TABLE_COLUMNS."""
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=TABLE_COLUMNS)
        writer.writeheader()
        for row in rows:
            writer.writerow({k: row.get(k, "") for k in TABLE_COLUMNS})
