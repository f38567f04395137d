"""Sweeps on a Slurm cluster: one job array for the state points that are not finished.

`lucy-kappa sweep POINTS --root ROOT --slurm` writes ROOT/sweep.slurm, a batch script whose
array task k runs the k-th unfinished state point's lammps_command.Job with its output folder as a
`lucy-kappa run` command (Job.lucy_kappa_command, which also does the decks' Python side
around lmp on a LAMMPS without PYTHON); `--submit` also hands it to sbatch.  The script asks
Slurm for SIGTERM to that command SIGNAL_MARGIN seconds before the time limit, which stops
the run cleanly at the end of its block with a restart file (stopping.stop_on_signals).  The
deck resumes from its newest restart file, so a task that Slurm stopped continues where it
was when the same command writes and submits the array again (finished points are left
out).  When every point is finished, the same command gathers the table as a local sweep
does.
"""

import shlex
import subprocess
import sys
from pathlib import Path

import dataclasses

from .lammps_command import MPI_ENV, RunError
from .sweeps import sweep_points
from .target import point_is_finished

# the folder this package is imported from: a task's Python (lucy-kappa run, a deck's
# embedded Python) imports it from there, as lammps_command.deck_environment gives it to a deck
PACKAGE_ROOT = Path(__file__).resolve().parents[1]

SCRIPT_NAME = "sweep.slurm"
LOG_FOLDER = "slurm"  # in the sweep's root: one output file per array task, <job>_<task>.out
# seconds before the time limit at which Slurm sends the task's command SIGTERM (B: to the batch
# shell, which exec's that command): a clean stop takes one block and lmp's exit (about a
# second; docs/stability.md), and Slurm may send the signal up to a minute early
SIGNAL_MARGIN = 120


def job_array_script(commands, workdir, logs, ranks=1, sbatch_options=()):
    """Text of a Slurm batch script whose array task k runs commands[k - 1] in workdir, with
    `ranks` tasks (MPI ranks) each, its output in logs, SIGTERM SIGNAL_MARGIN seconds before
    its time limit; sbatch_options become #SBATCH lines."""
    lines = ["#!/bin/bash",
             "#SBATCH --job-name=lucy-kappa-sweep",
             f"#SBATCH --array=1-{len(commands)}",
             f"#SBATCH --ntasks={ranks}",
             f"#SBATCH --chdir={workdir}",
             f"#SBATCH --output={logs}/%A_%a.out",
             f"#SBATCH --signal=B:TERM@{SIGNAL_MARGIN}",
             *(f"#SBATCH {option}" for option in sbatch_options),
             "# written by lucy-kappa sweep --slurm: one state point per array task, its deck",
             "# command with its output folder; SIGTERM before the time limit stops it with a",
             "# restart file, and a task stopped early resumes when the same sweep command",
             "# writes and submits the array again",
             *(f"export {name}={value}" for name, value in MPI_ENV.items()),
             "# the Python of the sweep, for lucy-kappa run and the decks' embedded Python",
             f'export PATH={shlex.quote(str(Path(sys.executable).parent))}:"$PATH"',
             f"export PYTHONPATH={shlex.quote(str(PACKAGE_ROOT))}"
             "${PYTHONPATH:+:$PYTHONPATH}",
             'case "$SLURM_ARRAY_TASK_ID" in']
    lines += [f"  {task}) exec {shlex.join(command)} ;;"
              for task, command in enumerate(commands, start=1)]
    lines += ["esac",
              'echo "lucy-kappa: no state point for array task $SLURM_ARRAY_TASK_ID" >&2',
              "exit 1"]
    return "\n".join(lines) + "\n"


def write_job_array(points_csv, root, job, run_scale=1.0, sbatch_options=()):
    """Write <root>/sweep.slurm for the state points of points_csv that are not finished.

    job: the lammps_command.Job every point runs (its LAMMPS, ranks and deck variables).  Returns
    (the script's path, or None when every point is finished; the number of unfinished
    points; the number of points).
    """
    points = sweep_points(points_csv, root, job, run_scale)
    unfinished = [point for _, _, point in points if not point_is_finished(point)]
    if not unfinished:
        return None, 0, len(points)
    logs = (Path(root) / LOG_FOLDER).resolve()
    logs.mkdir(parents=True, exist_ok=True)
    script = Path(root) / SCRIPT_NAME
    # a task runs on a compute node: the mpirun of its own PATH, not this node's, unless
    # the job names one
    commands = [dataclasses.replace(point, mpirun=point.mpirun or "mpirun").lucy_kappa_command()
                for point in unfinished]
    script.write_text(job_array_script(commands, Path.cwd(), logs, job.ranks, sbatch_options))
    return script, len(unfinished), len(points)


def submit(script):
    """Submit a batch script with sbatch; returns the job ID."""
    try:
        proc = subprocess.run(["sbatch", "--parsable", str(script)], capture_output=True,
                              text=True, stdin=subprocess.DEVNULL)
    except FileNotFoundError:
        raise RunError("--submit needs Slurm's sbatch, which is not on PATH; submit "
                       f"{script} on the cluster") from None
    if proc.returncode != 0:
        raise RunError(f"sbatch {script} failed: {proc.stderr.strip() or proc.stdout.strip()}")
    return proc.stdout.strip().split(";")[0]  # --parsable: <job ID>[;<cluster>]
