"""Run inputs/kappa.in: single runs, runs to a target error, and sweeps.

Every run goes through the deck itself (lmp or mpirun), so a sweep, a run to
a target error and a hand-typed `lmp -in inputs/kappa_T007.in` produce the
same output folders.  The deck resumes from its restart files, so rerunning
an interrupted command continues where it stopped, and a longer `run`
extends a finished run.
"""

import csv
import json
import math
import os
import shlex
import subprocess
import sys
import threading
import time
from pathlib import Path

from . import params as deck_params
from .deck import parameter_conflicts, read_meta
from .plugin import REPO_ROOT

DECK = REPO_ROOT / "inputs" / "kappa.in"
MPI_ENV = {"OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1"}


class RunError(RuntimeError):
    """LAMMPS stopped with an error; the message holds its ERROR line."""


def deck_command(variables, ranks=1, lmp="lmp", mpirun="mpirun", deck=DECK):
    """Command line that runs a deck (default inputs/kappa.in) with -var NAME VALUE each."""
    command = [lmp, "-in", str(deck), "-log", "none"]
    for name, value in variables.items():
        command += ["-var", name, str(value)]
    if ranks > 1:
        command = [mpirun, "-np", str(ranks), "--oversubscribe"] + command
    return command


def say(line):
    """Print one whole line in a single write: lines of concurrent runs do not interleave."""
    sys.stdout.write(line + "\n")
    sys.stdout.flush()


def _progress_reporter(folder, nsteps, label, stop, every=15.0):
    """Print percent done from the newest record, every `every` seconds until stop is set."""
    from .records import latest_record_step
    while not stop.wait(every):
        try:
            step = latest_record_step(folder)
        except OSError:
            continue
        if step > 0:
            say(f"  {label}: {100.0 * step / nsteps:5.1f} % (step {step} of {nsteps})")


def run_deck(variables, ranks=1, label="", progress_every=15.0):
    """Run the deck once, to completion; return the folder's kappa.json as a dict.

    variables must include 'out'.  Raises RunError with LAMMPS's ERROR line.
    """
    folder = Path(variables["out"])
    p = dict(_defaults(), **variables)
    p["out"] = str(folder)
    nsteps = deck_params.derived(deck_params.parse(_params_text(p)))["nsteps"]
    stop = threading.Event()
    reporter = threading.Thread(target=_progress_reporter,
                                args=(folder, nsteps, label or str(folder), stop, progress_every),
                                daemon=True)
    reporter.start()
    try:
        command = deck_command(variables, ranks)
        result = subprocess.run(command, cwd=REPO_ROOT, capture_output=True, text=True,
                                env=dict(os.environ, **MPI_ENV))
    finally:
        stop.set()
    errors = [line for line in (result.stdout + result.stderr).splitlines() if "ERROR" in line]
    if result.returncode != 0 or errors:
        detail = errors[0] if errors else (result.stderr.strip().splitlines() or ["no output"])[-1]
        raise RunError(f"{shlex.join(command)} failed (exit {result.returncode}): {detail}")
    if not (folder / "kappa.json").is_file():
        warnings = [line for line in result.stdout.splitlines() if "WARNING: no kappa" in line]
        raise RunError(warnings[0] if warnings else f"{folder}: the run wrote no kappa.json")
    return json.loads((folder / "kappa.json").read_text())


def _defaults():
    return {name: default for name, (_, default) in deck_params.DEFAULTS.items()}


def _params_text(p):
    return " ".join(f"{name}={p[name]}" for name in deck_params.DEFAULTS)


def is_finished(folder, variables):
    """True if folder holds a finished run with these variables and its kappa.json."""
    meta = read_meta(folder)
    if not (Path(folder) / "kappa.json").is_file() or "finished_step" not in meta:
        return False
    p = dict(_defaults(), **variables)
    p["out"] = str(folder)
    p = deck_params.parse(_params_text(p))
    # a finished run of other parameters (e.g. another ratio, which point_folder does not
    # name) is not this point's: the deck then refuses the folder, loudly
    if parameter_conflicts(meta.get("params", {}), p):
        return False
    return meta["finished_step"] >= deck_params.derived(p)["nsteps"]


def run_to_target(variables, target, chunk, max_run, ranks=1, log=say):
    """Extend a run until kappa's relative standard error is at most target.

    Starts with variables['run'] time units of production (default of the
    deck if absent), then extends in steps of at least `chunk` time units,
    aiming at the length that the error's 1/sqrt(t) fall predicts, never
    beyond max_run.  Returns the final kappa.json dict with a 'cost' entry.
    """
    if not 0 < target < 1:
        raise ValueError(f"target relative error must be in (0, 1), got {target}")
    variables = dict(variables)
    run = float(variables.get("run", deck_params.DEFAULTS["run"][1]))
    started = time.time()
    while True:
        variables["run"] = run
        result = run_deck(variables, ranks, label=f"run {run:g}")
        relative = result["kappa_err"] / abs(result["kappa"]) if result["kappa"] else float("inf")
        log(f"run {run:g}: kappa = {result['kappa']:.4g} +/- {result['kappa_err']:.2g} "
            f"(relative {relative:.3f}, target {target})")
        if relative <= target or run >= max_run:
            break
        predicted = run * (relative / target) ** 2 * 1.1
        run = min(max_run, max(run + chunk, chunk * round(predicted / chunk + 0.5)))
    atoms = 4 * result["N"] * result["M"]
    steps = round((result["equil"] + result["run"]) / result["dt"])
    result["cost"] = {
        "reached": relative <= target,
        "relative_error": relative,
        "target": target,
        "run": result["run"],
        "steps": steps,
        "particle_steps": steps * atoms,
        "wall_seconds_this_call": round(time.time() - started, 1),
        "wall_seconds_total": result.get("wall_seconds"),
        "mpi_ranks": ranks,
    }
    Path(variables["out"], "kappa.json").write_text(json.dumps(result, indent=1) + "\n")
    return result


def read_state_points(path):
    """Rows of a CSV in the layout of shared/reference/table1_rows.csv ('#' lines are comments)."""
    with open(path, newline="") as handle:
        lines = [line for line in handle if line.strip() and not line.lstrip().startswith("#")]
    rows = list(csv.DictReader(lines))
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

    T, thermostat, N, M, dt and seed always appear; the others only when they differ from
    the deck's defaults, so that the usual folders keep short names.
    """
    p = dict(_defaults(), **variables)
    name = f"T{p['T']}_{p['thermostat']}_N{p['N']}_M{p['M']}_dt{p['dt']}_seed{p['seed']}"
    for key in NAMED_WHEN_CHANGED:
        default = deck_params.DEFAULTS[key][1]
        if str(p[key]) != str(default) and float(p[key]) != float(default):
            name += f"_{key}{p[key]}"
    return Path(root) / name


TABLE_COLUMNS = ("N", "M", "thermostat", "T", "run_length", "dt", "kappa", "kappa_err",
                 "kappa_flux", "kappa_flux_err", "kappa_reservoir", "kappa_reservoir_err",
                 "kappa_enskog", "kappa_paper", "potential_fraction", "potential_fraction_err",
                 "error_converged", "wall_seconds", "mpi_ranks", "folder")


def table_row(row, result, folder):
    """One results-table row from a state point's CSV row and its kappa.json."""
    out = {name: result.get(name) for name in TABLE_COLUMNS}
    out.update(run_length=result["run"], kappa_paper=row.get("kappa_paper", ""),
               potential_fraction=result["potential_fraction"]["value"],
               potential_fraction_err=result["potential_fraction"]["error"],
               mpi_ranks=" ".join(str(r) for r in result.get("mpi_ranks", [])),
               folder=str(folder))
    return out


def sweep(points_csv, root, ranks=1, jobs=1, run_scale=1.0, extra=None, target=None,
          max_run_scale=4.0, log=say):
    """Run every state point of points_csv, skipping finished ones; return table rows.

    ranks: MPI ranks per run; jobs: runs at the same time (jobs * ranks should
    not exceed the cores).  run_scale multiplies each row's run_length; with a
    target relative error, runs are extended up to max_run_scale times it.
    extra: further deck variables for every point (e.g. dt, equil).
    """
    rows = read_state_points(points_csv)
    todo = []
    for index, row in enumerate(rows, start=1):
        variables = dict(extra or {}, N=int(row["N"]), M=int(row["M"]),
                         thermostat=row["thermostat"], T=float(row["T"]),
                         run=float(row["run_length"]) * run_scale)
        variables["out"] = str(point_folder(root, variables))
        todo.append((index, row, variables))

    def one(index, row, variables):
        label = (f"[{index}/{len(rows)}] 4({variables['N']}x{variables['M']}) "
                 f"{variables['thermostat']} T={variables['T']:g} run {variables['run']:g}")
        folder = Path(variables["out"])
        if is_finished(folder, variables):
            log(f"{label}: finished before, skipped")
            return table_row(row, json.loads((folder / "kappa.json").read_text()), folder)
        resumed = " (resuming)" if read_meta(folder) else ""
        log(f"{label}: running{resumed} in {folder}")
        if target:
            result = run_to_target(variables, target, chunk=variables["run"] / 2,
                                   max_run=variables["run"] * max_run_scale, ranks=ranks,
                                   log=lambda message: log(f"{label}: {message}"))
        else:
            result = run_deck(variables, ranks, label=label)
        log(f"{label}: kappa = {result['kappa']:.4g} +/- {result['kappa_err']:.2g} "
            f"({result.get('wall_seconds', 0):.0f} s)")
        return table_row(row, result, folder)

    results = [None] * len(todo)
    failures = []

    def worker(pending):
        while True:
            try:
                k, item = pending.pop(0)
            except IndexError:
                return
            try:
                results[k] = one(*item)
            except (RunError, ValueError, OSError) as error:
                failures.append(f"state point {item[0]}: {error}")
                log(f"state point {item[0]} failed: {error}")

    pending = list(enumerate(todo))
    threads = [threading.Thread(target=worker, args=(pending,)) for _ in range(max(1, jobs))]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    if failures:
        print("\n".join(failures), file=sys.stderr)
    return [r for r in results if r is not None], failures


def write_table(rows, path):
    """Write results-table rows as CSV with TABLE_COLUMNS."""
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=TABLE_COLUMNS)
        writer.writeheader()
        for row in rows:
            writer.writerow({k: row.get(k, "") for k in TABLE_COLUMNS})
