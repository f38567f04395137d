"""Run a kappa state point until kappa's relative standard error reaches a target."""

import dataclasses
import math
import os
import time

from .deck_run import is_finished, run_point
from .kinds import deck_kind
from .params import KappaParams
from .results import RunCost
from .stopping import say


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
    return ((job.folder / deck_kind("kappa").result_file).is_file()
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
    result.write(job.folder / deck_kind("kappa").result_file)
    return result
