"""Bad input to every user-facing entry point ends with a clear message and a non-zero exit.

Two tables (the LAMMPS commands pair_style / pair_coeff / fix reflect/internal have theirs in
test_errors.py):

DECK_CASES  `lmp -in inputs/kappa.in -var ...` with wrong counts, wrong types, out-of-range
            and inconsistent values.  Each must exit non-zero (not by a signal) with an
            ERROR line holding the case's text, before any simulation: the output folder
            gets no record files.
CLI_CASES   bin/lucy-kappa analyse / figure / run / sweep / audit with bad arguments, bad
            CSV files and damaged output folders.  Each must exit 1 or 2 with a message
            naming the problem (and the file), never a Python traceback.

The damaged folders are made from a small synthetic but complete output folder (records in
the deck's layout), so no case needs a simulation.
"""

import json
import subprocess
from pathlib import Path

import numpy as np
import pytest

from conftest import CLI, LMP, PLUGIN_LMP, REPO_ROOT, error_lines, subprocess_env

from lucy_kappa.params import KappaParams
from lucy_kappa import cli, records
from synthetic import write_ave_chunk, write_ave_time

DECK = REPO_ROOT / "inputs" / "kappa.in"
SIGNALS = (128 + 6, 128 + 9, 128 + 11, 134, 137, 139)

# ---------------------------------------------------------------------------
# deck -var cases: id -> (extra command-line words, expected text of the ERROR line)
# The folder {out} is a fresh temporary folder; {file} is an existing plain file there.

DECK_CASES = {
    # wrong counts: missing, repeated, several values, unknown names
    "var-without-value": (["-var", "N"], "Invalid command-line argument"),
    "var-given-twice": (["-var", "N", "6", "-var", "N", "9"], "-var N is given twice (6 and 9)"),
    "var-two-values": (["-var", "N", "6", "9"], "-var N has 2 values (6 9)"),
    "var-unknown-name": (["-var", "temp", "0.54"], "unknown deck variable -var temp"),
    "var-wrong-case": (["-var", "t", "0.54"], "unknown deck variable -var t"),
    # N, M: integers >= 1, and not so many atoms that the memory runs out
    "N-zero": (["-var", "N", "0"], "N (strip length) must be >= 1, got 0"),
    "N-negative": (["-var", "N", "-4"], "N (strip length) must be >= 1, got -4"),
    "N-fraction": (["-var", "N", "1.5"], "parameter N must be an integer, got \"1.5\""),
    "N-exponent": (["-var", "N", "1e1"], "parameter N must be an integer, got \"1e1\""),
    "N-word": (["-var", "N", "ten"], "parameter N must be an integer, got \"ten\""),
    "N-nan": (["-var", "N", "nan"], "parameter N must be an integer, got \"nan\""),
    "N-empty": (["-var", "N", ""], "parameter N must be an integer, got \"\""),
    "N-huge": (["-var", "N", "100000000"], "would need about"),
    "M-zero": (["-var", "M", "0"], "M (strip height) must be >= 1, got 0"),
    "M-negative": (["-var", "M", "-18"], "M (strip height) must be >= 1, got -18"),
    "M-inf": (["-var", "M", "inf"], "parameter M must be an integer, got \"inf\""),
    "M-huge": (["-var", "M", "1000000000"], "the limit is 16 GiB"),
    "one-particle-strips": (["-var", "N", "1", "-var", "M", "1"],
                            "N x M = 1 x 1 puts one particle in each strip"),
    # thermostat
    "thermostat-unknown": (["-var", "thermostat", "X"], "thermostat must be G (Gaussian) or N"),
    "thermostat-lowercase": (["-var", "thermostat", "g"], "got \"g\""),
    "thermostat-long-name": (["-var", "thermostat", "Gaussian"], "got \"Gaussian\""),
    # T: finite, > 0, in a form LAMMPS reads too
    "T-zero": (["-var", "T", "0"], "T (mean temperature) must be > 0, got 0.0"),
    "T-minus-zero": (["-var", "T", "-0"], "T (mean temperature) must be > 0"),
    "T-negative": (["-var", "T", "-0.07"], "T (mean temperature) must be > 0, got -0.07"),
    "T-nan": (["-var", "T", "nan"], "parameter T must be a finite number, got \"nan\""),
    "T-inf": (["-var", "T", "inf"], "parameter T must be a finite number, got \"inf\""),
    "T-overflow": (["-var", "T", "1e400"], "parameter T must be a finite number, got \"1e400\""),
    "T-underscore": (["-var", "T", "0_07"], "parameter T must be a finite number, got \"0_07\""),
    "T-comma": (["-var", "T", "0,07"], "parameter T must be a finite number, got \"0,07\""),
    "T-crosses-strip-per-step": (["-var", "T", "1e6"], "more than the strip length N = 18"),
    "dt-crosses-strip-per-step": (["-var", "N", "1", "-var", "dt", "0.5", "-var", "T", "0.54"],
                                  "more than the strip length N = 1"),
    # ratio
    "ratio-zero": (["-var", "ratio", "0"], "ratio (T_hot/T_cold) must be > 0, got 0.0"),
    "ratio-negative": (["-var", "ratio", "-3"], "ratio (T_hot/T_cold) must be > 0, got -3.0"),
    "ratio-nan": (["-var", "ratio", "NaN"], "parameter ratio must be a finite number"),
    # h
    "h-zero": (["-var", "h", "0"], "h (kernel range) must be > 0, got 0.0"),
    "h-negative": (["-var", "h", "-3"], "h (kernel range) must be > 0, got -3.0"),
    "h-inf": (["-var", "h", "inf"], "parameter h must be a finite number"),
    "h-huge": (["-var", "h", "1e6"], "ghost atoms within h + skin of the box"),
    # dt
    "dt-zero": (["-var", "dt", "0"], "dt must be > 0, got 0.0"),
    "dt-negative": (["-var", "dt", "-0.01"], "dt must be > 0, got -0.01"),
    "dt-not-dividing-block": (["-var", "dt", "0.03"],
                              "block (10.0) must be a positive whole number of timesteps"),
    "dt-longer-than-block": (["-var", "dt", "20"], "must be a positive whole number of timesteps"),
    "dt-tiny": (["-var", "dt", "1e-9"], "steps is more than LAMMPS's largest step interval"),
    # equil, run
    "equil-negative": (["-var", "equil", "-1"], "equil must be >= 0, got -1.0"),
    "equil-nan": (["-var", "equil", "nan"], "parameter equil must be a finite number"),
    "run-zero": (["-var", "run", "0"], "run must be > 0, got 0.0"),
    "run-negative": (["-var", "run", "-100"], "run must be > 0, got -100.0"),
    "run-inf": (["-var", "run", "inf"], "parameter run must be a finite number"),
    "run-too-many-steps": (["-var", "run", "1e17"], "equil + run is too many steps"),
    # seed
    "seed-zero": (["-var", "seed", "0"], "seed must be an integer in [1, 2^31), got 0"),
    "seed-negative": (["-var", "seed", "-5"], "seed must be an integer in [1, 2^31), got -5"),
    "seed-too-large": (["-var", "seed", "2147483648"], "seed must be an integer in [1, 2^31)"),
    "seed-exponent": (["-var", "seed", "1e3"], "parameter seed must be an integer, got \"1e3\""),
    # block, sample
    "block-zero": (["-var", "block", "0"], "block (0.0) must be a positive whole number"),
    "block-negative": (["-var", "block", "-10"], "must be a positive whole number of timesteps"),
    "block-below-dt": (["-var", "block", "0.001"], "must be a positive whole number of timesteps"),
    "sample-zero": (["-var", "sample", "0"], "sample must be >= 1 step, got 0"),
    "sample-fraction": (["-var", "sample", "2.5"], "parameter sample must be an integer"),
    # (blocks of 10 time units at T = 0.07's dt = auto, 0.02: 500 steps)
    "sample-not-dividing": (["-var", "sample", "3"], "sample (3) must divide the 500 steps"),
    "sample-longer-than-block": (["-var", "sample", "2000"], "must divide the 500 steps"),
    # binwidth, exclude
    "binwidth-zero": (["-var", "binwidth", "0"], "binwidth must be in (0, 1], got 0.0"),
    "binwidth-above-one": (["-var", "binwidth", "2"], "binwidth must be in (0, 1], got 2.0"),
    "binwidth-not-dividing-N": (["-var", "binwidth", "0.7"],
                                "binwidth 0.7 must divide the strip length N = 18"),
    "exclude-word": (["-var", "exclude", "AUTO"], "must be a finite number or \"auto\""),
    "exclude-negative": (["-var", "exclude", "-1"], "exclude must be \"auto\" or >= 0, got -1"),
    "exclude-whole-strip": (["-var", "exclude", "9"], "exclude 9 leaves 0 bin(s)"),
    "exclude-one-bin-left": (["-var", "N", "3", "-var", "binwidth", "1", "-var", "exclude", "0.5"],
                             "exclude 0.5 leaves 1 bin(s) of width 1.0"),
    # tau_scale
    "tau_scale-zero": (["-var", "tau_scale", "0"], "tau_scale must be > 0, got 0.0"),
    "tau_scale-negative": (["-var", "tau_scale", "-1"], "tau_scale must be > 0, got -1.0"),
    "tau_scale-inf": (["-var", "tau_scale", "inf"], "parameter tau_scale must be a finite number"),
    "tau-below-half-a-step": (["-var", "thermostat", "N", "-var", "tau_scale", "0.01"],
                              "is 0.086 timesteps: below 0.5 steps the thermostat is unstable"),
    # restart_every, dump_every
    "restart_every-below-block": (["-var", "restart_every", "5"],
                                  "restart_every (5.0) must be at least one block (10.0)"),
    "restart_every-negative": (["-var", "restart_every", "-100"], "must be at least one block"),
    "restart_every-too-many-steps": (["-var", "restart_every", "6e7"],
                                     "steps is more than LAMMPS's largest step interval"),
    "dump_every-negative": (["-var", "dump_every", "-1"], "dump_every must be >= 0, got -1"),
    "dump_every-too-large": (["-var", "dump_every", "3000000000"],
                             "dump_every must be at most 2147483647 steps"),
    "dump_every-fraction": (["-var", "dump_every", "0.5"], "parameter dump_every must be an integer"),
    # out: whitespace, a plain file, an uncreatable path, damaged or foreign meta.json
    "out-with-space": (["-var", "out", "{out}/a b"], "parameter out must be one word"),
    "out-is-a-file": (["-var", "out", "{file}"], "exists and is not a folder"),
    "out-cannot-be-created": (["-var", "out", "/proc/lucy-kappa/out"], "cannot create output folder"),
    "out-damaged-meta": (["-var", "out", "{out}/damaged"], "meta.json: not valid JSON"),
    "out-foreign-meta": (["-var", "out", "{out}/foreign"], "meta.json: not the meta.json of"),
    "out-other-parameters": (["-var", "out", "{out}/other", "-var", "dt", "0.01"],
                             "holds a run with different parameters (dt: 0.02 vs 0.01)"),
    "out-other-thermostat": (["-var", "out", "{out}/other", "-var", "thermostat", "N"],
                             "holds a run with different parameters (thermostat: G vs N)"),
    # repo: the analysis package cannot be found
    "repo-wrong": (["-var", "repo", "/nonexistent"], "repo = /nonexistent is not the lucy-kappa repository"),
}


def _folder_fixtures(tmp):
    """Files the 'out' cases point at."""
    (tmp / "file").write_text("not a folder\n")
    (tmp / "damaged").mkdir()
    (tmp / "damaged" / "meta.json").write_text('{"params": {"N": 18,')  # cut short
    (tmp / "foreign").mkdir()
    (tmp / "foreign" / "meta.json").write_text('["a list, not an object"]\n')
    (tmp / "other").mkdir()
    p = KappaParams(out=str(tmp / "other"))
    (tmp / "other" / "meta.json").write_text(json.dumps({"params": p.as_dict()}) + "\n")


def test_deck_case_count():
    assert len(DECK_CASES) >= 70


@pytest.mark.slow
@pytest.mark.parametrize("case", list(DECK_CASES))
def test_bad_deck_variable(case, tmp_path):
    words, expected = DECK_CASES[case]
    _folder_fixtures(tmp_path)
    words = [w.format(out=tmp_path, file=tmp_path / "file") for w in words]
    command = [LMP, "-in", str(DECK), "-log", "none"]
    if "repo" in words:
        command += ["-var", "plugin", str(PLUGIN_LMP)]
    if "out" not in words:
        command += ["-var", "out", str(tmp_path / "run")]
    proc = subprocess.run(command + words, cwd=REPO_ROOT, capture_output=True, text=True,
                          timeout=60, env=subprocess_env(), stdin=subprocess.DEVNULL)
    output = proc.stdout + proc.stderr
    assert proc.returncode > 0 and proc.returncode not in SIGNALS, (proc.returncode, output)
    errors = error_lines(output)
    assert errors, output
    assert any(expected.replace("'", '"') in line for line in errors), (expected, errors)
    assert "Traceback" not in output, output
    # refused before the simulation: no record of any step was written
    assert not list(tmp_path.rglob("flux.*.dat")), list(tmp_path.rglob("*"))
    assert "Setting up Verlet run" not in output


# ---------------------------------------------------------------------------
# a small complete output folder, in the deck's layout, for the analysis cases

N, M, BLOCKS = 4, 4, 20


def write_folder(folder, nblocks=BLOCKS):
    """A synthetic 4(4x4) output folder: meta.json and flux/energy/profile records."""
    folder.mkdir(parents=True, exist_ok=True)
    p = KappaParams(N=N, M=M, dt=0.01, equil=0.0, run=nblocks * 10.0, out=str(folder))
    (folder / "meta.json").write_text(json.dumps({"params": p.as_dict(),
                                                  "derived": p.derived.as_dict(),
                                                  "segments": []}) + "\n")
    rng = np.random.default_rng(5)
    steps = np.arange(0, nblocks + 1) * 1000
    x = np.arange(0.25, 4 * N, 0.5)
    T = np.where(x < N, 0.035, np.where(x < 2 * N, 0.035 + 0.0175 * (x - N),
                 np.where(x < 3 * N, 0.105, 0.105 - 0.0175 * (x - 3 * N))))
    flux = []
    for s in steps[1:]:
        j = 0.02 * N * M * (1 + 0.3 * rng.normal())
        flux.append([s, -j, -0.9 * j, -0.8 * j, j, 0.9 * j, 0.8 * j, 0.035, 0.07, 0.105, 0.07])
    write_ave_time(folder / "flux.0.dat", records.FLUX_COLUMNS, flux)
    energy = []
    for k, s in enumerate(steps):
        heat = 0.02 * 2 * M * 10 * k
        reflections = [round(np.sqrt(t / (2 * np.pi)) * 2 * M * 10 * k)
                       for t in (0.035, 0.07, 0.105, 0.07)]
        energy.append([s, 1.0, heat * (1 + 0.01 * rng.normal()), -heat] + reflections)
    write_ave_time(folder / "energy.0.dat", records.ENERGY_COLUMNS, energy)
    profile = [np.column_stack([np.ones(x.size), T + 0.002 * rng.normal(size=x.size)])
               for _ in steps[1:]]
    write_ave_chunk(folder / "profile.0.dat", steps[1:], x, profile, count=2)
    return folder


def _replace_line(path, number, text):
    lines = Path(path).read_text().splitlines(keepends=True)
    lines[number] = text
    Path(path).write_text("".join(lines))


def _edit_meta(folder, change):
    meta = json.loads((folder / "meta.json").read_text())
    change(meta)
    (folder / "meta.json").write_text(json.dumps(meta))


def _csv(tmp, text):
    path = tmp / "points.csv"
    path.write_text(text)
    return path


HEADER = "N,M,thermostat,T,run_length,kappa_enskog,kappa_paper\n"


def _damage(kind):
    """Set-up function: make a synthetic folder {tmp}/run, then damage it."""
    def setup(tmp):
        folder = write_folder(tmp / "run")
        kind(folder)
        return folder
    return setup


def _no_change(folder):
    pass


# id -> (set-up(tmp) -> None, argv with {tmp}/{run}, exit codes allowed, expected stderr text)
CLI_CASES = {
    # argument errors (argparse: exit 2)
    "no-command": (None, [], (2,), "the following arguments are required: command"),
    "unknown-command": (None, ["simulate"], (2,), "invalid choice: 'simulate'"),
    "analyse-no-folder": (None, ["analyse"], (2,), "the following arguments are required: folder"),
    "analyse-missing-folder": (None, ["analyse", "{tmp}/nowhere"], (2,),
                               "no such output folder: {tmp}/nowhere"),
    "analyse-exclude-word": (_damage(_no_change), ["analyse", "{run}", "--exclude", "wide"], (2,),
                             "expected a width >= 0, got 'wide'"),
    "analyse-exclude-negative": (_damage(_no_change), ["analyse", "{run}", "--exclude", "-1"], (2,),
                                 "expected a width >= 0, got '-1'"),
    "analyse-exclude-nan": (_damage(_no_change), ["analyse", "{run}", "--exclude", "nan"], (2,),
                            "expected a width >= 0, got 'nan'"),
    "analyse-exclude-whole-strip": (_damage(_no_change), ["analyse", "{run}", "--exclude", "2"],
                                    (2,), "fewer than 2 bins left after excluding 2.0"),
    # damaged output folders: meta.json
    "meta-missing": (_damage(lambda f: (f / "meta.json").unlink()), ["analyse", "{run}"], (2,),
                     "{run}: no meta.json"),
    "meta-truncated": (_damage(lambda f: (f / "meta.json").write_text('{"params": {')),
                       ["analyse", "{run}"], (2,), "{run}/meta.json: not valid JSON"),
    "meta-empty": (_damage(lambda f: (f / "meta.json").write_text("")), ["analyse", "{run}"], (2,),
                   "{run}/meta.json: not valid JSON"),
    "meta-no-params": (_damage(lambda f: _edit_meta(f, lambda m: m.pop("params"))),
                       ["analyse", "{run}"], (2,), "{run}/meta.json: no 'params' object"),
    "meta-param-missing": (_damage(lambda f: _edit_meta(f, lambda m: m["params"].pop("dt"))),
                           ["analyse", "{run}"], (2,), "{run}/meta.json: params lack dt"),
    "meta-param-wrong-type": (_damage(lambda f: _edit_meta(f, lambda m: m["params"].update(N="abc"))),
                              ["analyse", "{run}"], (2,),
                              "{run}/meta.json: parameter N must be an integer, got 'abc'"),
    "meta-param-out-of-range": (_damage(lambda f: _edit_meta(f, lambda m: m["params"].update(dt=-1))),
                                ["analyse", "{run}"], (2,), "{run}/meta.json: dt must be > 0"),
    # damaged records
    "flux-missing": (_damage(lambda f: (f / "flux.0.dat").unlink()), ["analyse", "{run}"], (2,),
                     "{run}: no flux.<step>.dat files"),
    "flux-empty": (_damage(lambda f: (f / "flux.0.dat").write_text("")), ["analyse", "{run}"], (2,),
                   "flux.0.dat: no header line '# TimeStep ...'"),
    # a deck whose fix ave/time or ave/chunk arguments changed: named by file and column
    "flux-header-column": (_damage(lambda f: _replace_line(
        f / "flux.0.dat", 1, (f / "flux.0.dat").read_text().splitlines()[1].replace(
            "c_flux_newt1[4]", "c_flux_newt1[3]") + "\n")), ["analyse", "{run}"], (2,),
        "flux.0.dat: no column c_flux_newt1[4] (Jconv_newt1) in its header"),
    "flux-truncated-line": (_damage(lambda f: (f / "flux.0.dat").write_text(
        (f / "flux.0.dat").read_text()[:-7])), ["analyse", "{run}"], (2,),
        "flux.0.dat: last line is incomplete"),
    "flux-nan": (_damage(lambda f: _replace_line(f / "flux.0.dat", 5,
                                                 "4000 nan 1 1 1 1 1 0.035 0.07 0.105 0.07\n")),
                 ["analyse", "{run}"], (2,), "flux.0.dat, line 6: NaN or infinite value"),
    "flux-inf": (_damage(lambda f: _replace_line(f / "flux.0.dat", 5,
                                                 "4000 1 inf 1 1 1 1 0.035 0.07 0.105 0.07\n")),
                 ["analyse", "{run}"], (2,), "flux.0.dat, line 6: NaN or infinite value"),
    "flux-word": (_damage(lambda f: _replace_line(f / "flux.0.dat", 5,
                                                  "4000 x 1 1 1 1 1 0.035 0.07 0.105 0.07\n")),
                  ["analyse", "{run}"], (2,), "flux.0.dat, line 6: not a number"),
    "flux-columns": (_damage(lambda f: _replace_line(f / "flux.0.dat", 5, "4000 1 2 3\n")),
                     ["analyse", "{run}"], (2,), "flux.0.dat, line 6: expected 11 columns, found 4"),
    "flux-gap": (_damage(lambda f: _replace_line(f / "flux.0.dat", 5, "")), ["analyse", "{run}"],
                 (2,), "flux records are not contiguous blocks of 1000 steps after step 3000"),
    "energy-nan": (_damage(lambda f: _replace_line(f / "energy.0.dat", 4, "2000 nan 1 1 1 1 1 1\n")),
                   ["analyse", "{run}"], (2,), "energy.0.dat, line 5: NaN or infinite value"),
    "energy-short": (_damage(lambda f: (f / "energy.0.dat").write_text(
        "".join((f / "energy.0.dat").read_text().splitlines(keepends=True)[:-3]))),
        ["analyse", "{run}"], (2,), "records cover different blocks (flux 20 blocks to step 20000, "
                                    "energy 17 blocks"),
    "profile-header-word": (_damage(lambda f: _replace_line(f / "profile.0.dat", 3, "1000 x 64\n")),
                            ["analyse", "{run}"], (2,),
                            "profile.0.dat, line 4: expected a block header"),
    "profile-no-bins": (_damage(lambda f: _replace_line(f / "profile.0.dat", 3, "1000 0 64\n")),
                        ["analyse", "{run}"], (2,), "profile.0.dat, line 4: block of step 1000 has no bins"),
    "profile-ragged-row": (_damage(lambda f: _replace_line(f / "profile.0.dat", 5, "  2 0.75 2\n")),
                           ["analyse", "{run}"], (2,), "profile.0.dat, line 6: expected 5 columns"),
    "profile-missing-bins": (_damage(lambda f: (f / "profile.0.dat").write_text(
        "".join((f / "profile.0.dat").read_text().splitlines(keepends=True)[:-5]))),
        ["analyse", "{run}"], (2,), "block of step 20000 has 27 of 32 bins"),
    "profile-values": (_damage(lambda f: (f / "profile.0.dat").write_text(
        "\n".join(line + (" 7" if len(line.split()) == 5 else "")
                  for line in (f / "profile.0.dat").read_text().splitlines()) + "\n")),
        ["analyse", "{run}"], (2,), "profile.0.dat, line 5: expected 5 columns"),
    "profile-header-column": (_damage(lambda f: _replace_line(
        f / "profile.0.dat", 2, "# Chunk Coord1 Ncount density/number v_tkin v_extra\n")),
        ["analyse", "{run}"], (2,), "profile.0.dat: unexpected column v_extra in its header"),
    "too-few-blocks": (lambda tmp: write_folder(tmp / "run", nblocks=5), ["analyse", "{run}"], (2,),
                       "only 5 production blocks"),
    "figure-missing-folder": (None, ["figure", "{tmp}/nowhere"], (2,), "no such output folder"),
    "figure-damaged": (_damage(lambda f: (f / "profile.0.dat").unlink()), ["figure", "{run}"], (2,),
                       "{run}: no profile.<step>.dat files"),
    "figure-output-folder-missing": (_damage(_no_change),
                                     ["figure", "{run}", "-o", "{tmp}/no/such/dir/p.png"], (2,),
                                     "No such file or directory"),
    "audit-no-dump": (_damage(_no_change), ["audit", "{run}"], (2,),
                      "{run}: no traj.<step>.lammpstrj files"),
    # run
    "run-no-variables": (None, ["run"], (2,), "the following arguments are required: NAME=VALUE"),
    "run-without-out": (None, ["run", "N=6"], (2,), "run needs out=FOLDER"),
    "run-unknown-variable": (None, ["run", "out={tmp}/r", "temp=0.5"], (2,),
                             "expected NAME=VALUE with NAME one of"),
    "run-no-equals": (None, ["run", "out={tmp}/r", "N"], (2,), "expected NAME=VALUE"),
    "run-bad-value": (None, ["run", "out={tmp}/r", "N=six"], (2,),
                      "parameter N must be an integer, got 'six'"),
    "run-out-of-range": (None, ["run", "out={tmp}/r", "ratio=-1"], (2,),
                         "ratio (T_hot/T_cold) must be > 0"),
    "run-np-zero": (None, ["run", "out={tmp}/r", "--np", "0"], (2,), "expected a positive integer"),
    "run-target-above-one": (None, ["run", "out={tmp}/r", "--target", "1.5"], (2,),
                             "expected a relative error in (0, 1)"),
    "run-target-nan": (None, ["run", "out={tmp}/r", "--target", "nan"], (2,),
                       "expected a positive number, got 'nan'"),
    "run-chunk-negative": (None, ["run", "out={tmp}/r", "--chunk", "-5"], (2,),
                           "expected a positive number, got '-5'"),
    "run-max-run-inf": (None, ["run", "out={tmp}/r", "--max-run", "inf"], (2,),
                        "expected a positive number, got 'inf'"),
    "run-foreign-folder": (lambda tmp: write_folder(tmp / "run"), ["run", "out={run}", "N=6"], (2,),
                           "holds a run with different parameters"),
    # sweep
    "sweep-missing-csv": (None, ["sweep", "{tmp}/none.csv"], (2,), "No such file or directory"),
    "sweep-empty-csv": (lambda tmp: _csv(tmp, ""), ["sweep", "{tmp}/points.csv"], (2,),
                        "points.csv: needs a header"),
    "sweep-missing-column": (lambda tmp: _csv(tmp, "N,M,T,run_length\n6,6,0.07,100\n"),
                             ["sweep", "{tmp}/points.csv"], (2,), "needs a header with at least"),
    "sweep-short-row": (lambda tmp: _csv(tmp, HEADER + "6,6,G\n"), ["sweep", "{tmp}/points.csv"],
                        (2,), "points.csv, row 2: no value for T, run_length"),
    "sweep-N-zero": (lambda tmp: _csv(tmp, HEADER + "0,6,G,0.07,100,,\n"),
                     ["sweep", "{tmp}/points.csv"], (2,), "row 2: N must be a positive integer"),
    "sweep-M-fraction": (lambda tmp: _csv(tmp, HEADER + "6,6.5,G,0.07,100,,\n"),
                         ["sweep", "{tmp}/points.csv"], (2,), "row 2: M must be a positive integer"),
    "sweep-T-negative": (lambda tmp: _csv(tmp, HEADER + "6,6,G,-0.07,100,,\n"),
                         ["sweep", "{tmp}/points.csv"], (2,), "row 2: T must be a positive number"),
    "sweep-T-inf": (lambda tmp: _csv(tmp, HEADER + "6,6,G,inf,100,,\n"),
                    ["sweep", "{tmp}/points.csv"], (2,), "row 2: T must be a positive number"),
    "sweep-run-nan": (lambda tmp: _csv(tmp, HEADER + "6,6,G,0.07,nan,,\n"),
                      ["sweep", "{tmp}/points.csv"], (2,), "row 2: run_length must be a positive"),
    "sweep-thermostat": (lambda tmp: _csv(tmp, HEADER + "6,6,NH,0.07,100,,\n"),
                         ["sweep", "{tmp}/points.csv"], (2,), "row 2: thermostat must be G or N"),
    "sweep-duplicate-point": (lambda tmp: _csv(tmp, HEADER + "6,6,G,0.07,100,,\n"
                                                        "6,6,G,0.070,200,,\n"),
                              ["sweep", "{tmp}/points.csv"], (2,),
                              "rows 2 and 3: the same state point"),
    "sweep-jobs-zero": (lambda tmp: _csv(tmp, HEADER + "6,6,G,0.07,100,,\n"),
                        ["sweep", "{tmp}/points.csv", "--jobs", "0"], (2,), "expected a positive integer"),
    "sweep-run-scale-negative": (lambda tmp: _csv(tmp, HEADER + "6,6,G,0.07,100,,\n"),
                                 ["sweep", "{tmp}/points.csv", "--run-scale", "-1"], (2,),
                                 "expected a positive number"),
    "sweep-bad-var": (lambda tmp: _csv(tmp, HEADER + "6,6,G,0.07,100,,\n"),
                      ["sweep", "{tmp}/points.csv", "--var", "dt"], (2,), "expected NAME=VALUE"),
    "sweep-var-out-of-range": (lambda tmp: _csv(tmp, HEADER + "6,6,G,0.07,100,,\n"),
                               ["sweep", "{tmp}/points.csv", "--root", "{tmp}/sweep",
                                "--var", "dt=-0.01"], (2,), "dt must be > 0"),
}


def test_cli_case_count():
    assert len(CLI_CASES) >= 50


def test_synthetic_folder_is_analysed(tmp_path):
    """The undamaged folder the CLI cases start from is a valid one."""
    folder = write_folder(tmp_path / "run")
    proc = subprocess.run(CLI + ["analyse", str(folder), "--no-write"], capture_output=True,
                          text=True, timeout=60, env=subprocess_env())
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith("kappa = ")


# the cases that start lmp (the deck refuses the folder) belong to the slow deck layer
DECK_RUNNING_CLI_CASES = ("run-foreign-folder",)


@pytest.mark.parametrize("case", [pytest.param(case, marks=pytest.mark.slow)
                                  if case in DECK_RUNNING_CLI_CASES else case
                                  for case in CLI_CASES])
def test_bad_cli_input(case, tmp_path, monkeypatch, capsys):
    """In-process (cli.main, as bin/lucy-kappa runs it): a traceback would fail the test."""
    setup, argv, codes, expected = CLI_CASES[case]
    if setup:
        setup(tmp_path)
    fill = dict(tmp=tmp_path, run=tmp_path / "run")
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as stop:
        cli.main([a.format(**fill) for a in argv])
    stderr = capsys.readouterr().err
    assert stop.value.code in codes, (stop.value.code, stderr)
    assert expected.format(**fill) in stderr, stderr
