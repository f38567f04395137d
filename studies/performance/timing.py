"""The timing figures of a LAMMPS run's output (shared by the benchmarks of studies/performance/)."""

import re
import subprocess

from lucy_kappa.runner import deck_environment

SECTIONS = ("Pair", "Neigh", "Comm", "Output", "Modify", "Other")


def parse_timing(output):
    """Figures of the last run in a LAMMPS screen output or log.

    Returns a dict: loop_seconds, steps, loop_seconds_per_time_unit (from the
    'Performance: ... tau/day' line), list_builds, dangerous_builds, and the
    percentage of the loop time of every section of the timing breakdown
    (Pair_percent, Neigh_percent, ...).
    """
    seconds, steps = re.findall(r"Loop time of ([\d.e+-]+) on \d+ procs for (\d+) steps",
                                output)[-1]
    tau_per_day = float(re.findall(r"Performance: ([\d.e+-]+) tau/day", output)[-1])
    table = output[output.rindex("MPI task timing breakdown"):]
    timing = {"loop_seconds": float(seconds), "steps": int(steps),
              "loop_seconds_per_time_unit": 86400.0 / tau_per_day,
              "list_builds": int(re.findall(r"Neighbor list builds = (\d+)", output)[-1]),
              "dangerous_builds": int(re.findall(r"Dangerous builds = (\d+)", output)[-1])}
    for section in SECTIONS:
        match = re.search(rf"^{section}\s*\|.*\|\s*([\d.]+)\s*$", table, re.M)
        timing[section + "_percent"] = float(match.group(1)) if match else 0.0
    return timing


def run_side_by_side(commands, cwd):
    """Run deck commands at the same time from cwd; their standard outputs, in order.

    A command that fails raises CalledProcessError, as subprocess.run(check=True) does.
    """
    processes = [subprocess.Popen(command, cwd=cwd, env=deck_environment(),
                                  stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
                 for command in commands]
    outputs = [process.communicate()[0] for process in processes]
    for process, command in zip(processes, commands):
        if process.returncode != 0:
            raise subprocess.CalledProcessError(process.returncode, command)
    return outputs
