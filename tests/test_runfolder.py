"""The run-folder module and the runner's pure parts: no LAMMPS."""

import json

import pytest

from lucy_kappa import runfolder, runner
from lucy_kappa.params import KappaParams


def touch(folder, *names):
    for name in names:
        (folder / name).write_text("")


def test_segment_files_are_listed_by_step_and_kind(tmp_path):
    touch(tmp_path, "flux.0.dat", "flux.50000.dat", "flux.5000.dat", "energy.0.dat",
          "traj.5000.lammpstrj", "restart.3000", "restart.12000", "flux.x.dat", "meta.json")
    assert [s for s, _ in runfolder.segment_files(tmp_path, "flux")] == [0, 5000, 50000]
    assert runfolder.segment_files(tmp_path, "restart")[-1] == (12000, tmp_path / "restart.12000")
    assert runfolder.segment_starts(tmp_path) == [0, 5000, 50000]
    assert runfolder.segment_files(tmp_path / "absent", "flux") == []


def test_a_segment_ends_where_the_next_one_of_any_kind_starts(tmp_path):
    touch(tmp_path, "traj.0.lammpstrj", "flux.0.dat", "flux.4000.dat", "traj.9000.lammpstrj")
    assert [(s, e) for _, s, e in runfolder.segments(tmp_path, "traj")] == [(0, 4000), (9000, None)]
    mask = runfolder.kept([0, 1000, 4000, 5000], 0, 4000)
    assert mask.tolist() == [False, True, True, False]
    assert runfolder.kept([4000, 5000], 4000, None).tolist() == [False, True]


def test_meta_json_is_read_and_checked_in_one_place(tmp_path):
    assert runfolder.read_meta(tmp_path) == {}
    with pytest.raises(runfolder.RecordError, match="no meta.json"):
        runfolder.read_params(tmp_path, KappaParams)
    runfolder.write_meta(tmp_path, {"deck": "fluid", "params": {}})
    with pytest.raises(runfolder.RecordError, match="not an output folder of inputs/kappa.in"):
        runfolder.read_params(tmp_path, KappaParams)
    (tmp_path / "meta.json").write_text("{")
    with pytest.raises(runfolder.RecordError, match="meta.json: not valid JSON"):
        runfolder.read_meta(tmp_path)
    (tmp_path / "meta.json").write_text(json.dumps({"params": []}))
    with pytest.raises(runfolder.RecordError, match="no 'params' object"):
        runfolder.read_meta(tmp_path)


def test_fluid_folders_keep_the_names_of_reproduce_transport_sh():
    row = {"T": "0.07", "L": "72", "shear_rate": "0", "run": "40000", "dt": "0.02",
           "shear_dynamics": "newton"}
    assert runner.fluid_folder("r", row).name == "T0.07_L72_rate0_dt0.02"
    assert runner.fluid_folder("r", dict(row, shear_rate="0.01")).name == \
        "T0.07_L72_rate0.01_newton_dt0.02"


def test_run_all_keeps_the_order_and_reports_failures_without_stopping():
    def fail():
        raise runner.RunError("ERROR: no")
    logged = []
    results, failures = runner.run_all([("a", lambda: 1), ("b", fail), ("c", lambda: 3)],
                                       jobs=2, log=logged.append)
    assert results == [1, 3]
    assert failures == ["b: ERROR: no"] and logged == ["b failed: ERROR: no"]


def test_deck_command_is_built_in_one_place():
    command = runner.deck_command({"N": 6, "out": "x"}, ranks=2, mpirun="mpirun")
    assert command[:3] == ["mpirun", "-np", "2"]
    assert command[-11:] == ["lmp", "-in", str(runner.DECK), "-log", "none", "-var", "N", "6",
                             "-var", "out", "x"]


def test_mpirun_is_the_one_beside_lmp_and_only_open_mpi_oversubscribes(tmp_path):
    from lucy_kappa import runner
    for name, version in (("openmpi", "mpirun (Open MPI) 4.1.4"),
                          ("mpich", "HYDRA build details:\n    Version: 4.1.2")):
        folder = tmp_path / name
        folder.mkdir()
        for tool, text in (("lmp", ""), ("mpirun", version)):
            script = folder / tool
            script.write_text(f"#!/bin/sh\necho '{text}'\n")
            script.chmod(0o755)
        command = runner.deck_command({"out": "x"}, ranks=2, lmp=str(folder / "lmp"))
        expected = ["--oversubscribe"] if name == "openmpi" else []
        assert command[:3 + len(expected)] == [str(folder / "mpirun"), "-np", "2", *expected]
        assert command[3 + len(expected)] == str(folder / "lmp")


@pytest.mark.parametrize("target, ranks, cores, expected", [
    (0.05, None, 2, 2),    # a run to a target on 2 cores: two replicas
    (0.05, None, 8, 2),    # more cores were not measured: still two
    (0.05, None, 1, 1),    # one core: one run
    (0.05, 2, 2, 1),       # ranks asked for: one run on them
    (None, None, 2, 1),    # no target: one run of the length asked for
])
def test_automatic_replicas(monkeypatch, target, ranks, cores, expected):
    from lucy_kappa import runner
    monkeypatch.setattr(runner.os, "sched_getaffinity", lambda pid: set(range(cores)))
    assert runner.automatic_replicas(target, ranks) == expected


def test_replica_variables_name_folders_and_seeds():
    from lucy_kappa.runner import replica_variables
    replicas = replica_variables({"out": "runs/p", "seed": 7, "N": 6}, 3)
    assert [r["out"] for r in replicas] == ["runs/p/replica1", "runs/p/replica2",
                                            "runs/p/replica3"]
    assert [r["seed"] for r in replicas] == [7, 17, 27]
    assert all(r["N"] == 6 for r in replicas)


def test_core_seconds_count_cpu_time_and_wall_time_of_older_segments():
    meta = {"segments": [
        {"wall_seconds": 100.0, "mpi_ranks": 2},                         # before CPU time
        {"wall_seconds": 900.0, "cpu_seconds": 300.0, "mpi_ranks": 1},   # stopped 600 s
        {"wall_seconds": 10.0, "cpu_seconds": 9.5}]}
    assert runfolder.core_seconds(meta) == 2 * 100.0 + 300.0 + 9.5
    assert runfolder.core_seconds({}) == 0


def test_kernels_are_listed_once_each_in_the_order_they_ran():
    metas = [{"segments": [{"kernel": "2d one-type kernel avx2"}, {"cpu_seconds": 1.0},
                           {"kernel": "2d one-type kernel generic"}]},
             {"segments": [{"kernel": "2d one-type kernel avx2"}]}, {}]
    assert runfolder.kernels(metas) == ("2d one-type kernel avx2", "2d one-type kernel generic")
    assert runfolder.kernels([{}]) == ()
