"""The launcher's public names, gathered from the modules that do its jobs:

lammps_command  which LAMMPS and plugin, deck command lines and environment, Job, check_job;
stopping        SIGINT and SIGTERM stop the runs cleanly (stop_on_signals), the pool (run_all);
deck_run        one deck run from a snapshot, with progress lines; replicas (run_point);
target          a state point run until kappa's error reaches a target;
sweeps          the points files' sweeps, their run folders' names and results tables.

Every run goes through the deck itself (lmp or mpirun), so a sweep, a run to a target
error and a hand-typed `lmp -in inputs/kappa_T007.in` produce the same output folders;
the deck resumes from its restart files and locks its output folder (runfolder).
"""

from .lammps_command import (INPUTS, DECK, LMP_VARIABLE, PLUGIN_INCLUDES, MPI_ENV,  # noqa: F401
                             SEED_STRIDE, RunError, deck_environment, default_lmp, Job,
                             replica_variables, plugin_for, check_job, check_parameters,
                             MONTHS, lammps_features, lammps_of, mpirun_of,
                             oversubscribe_options, deck_command)
from .stopping import (STOP_SIGNALS, STOPPED_STATUS, RUN_WHILE, Stopped, Stopping, STOPPING,  # noqa: F401
                       standing, stop_on_signals, say, run_all)
from .deck_run import (deck_snapshot, snapshot_environment, run_deck, PR_SET_PDEATHSIG,  # noqa: F401
                       finished_result, is_finished, run_point)
from .target import (GROWTH, AUTO_REPLICAS_MAX, automatic_replicas, point_is_finished,  # noqa: F401
                     run_to_target)
from .sweeps import (read_state_points, NAMED_WHEN_CHANGED, point_folder, TABLE_COLUMNS,  # noqa: F401
                     table_row, sweep_points, sweep, FLUID_POINT_COLUMNS,
                     FLUID_OPTIONAL_COLUMNS, fluid_point_variables, fluid_folder,
                     sweep_fluid, write_table)
