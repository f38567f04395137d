"""LAMMPS-style YAML references of pair_style lucy and fix reflect/internal.

force-styles/ holds them in the layout of LAMMPS's unittest/force-styles/tests, one YAML file
per style: the commands that set a small system up, what LAMMPS computed for it, and the
relative tolerance epsilon; and the system's input and data files.

    pair-lucy.yaml                      energies (init_vdwl, init_coul), the pair virial
                                        (init_stress: xx yy zz xy xz yz) and the forces after
                                        `run 0`, and the same (run_*) after 4 steps of fix nve
    pair-lucy-3d.yaml                   the same in 3d, one atom type (the 3d one-type
                                        kernels run the steps between)
    fix-timestep-reflect_internal.yaml  positions, velocities and the fix's global scalar (its
                                        reflections) after 25 steps of fix nve in the slab
    in.lucy, data.lucy                  32 atoms of 2 types in a periodic 2d box
    in.lucy3d, data.lucy3d              40 atoms of one type in a periodic 3d box

This module runs a reference's commands in an in-process LAMMPS (the one tested_lammps.py
selects) and compares results as LAMMPS's own tests do: the error of a number is its
difference from the reference relative to the smaller magnitude of the two (absolute where
one is 0).  As a script it rewrites the results, lammps_version and date_generated of the
YAML files (the commands and epsilon stay as written), or with --json FILE writes the results
to FILE instead:

    .venv/bin/python tests/force_styles.py                           # regenerate, Debian's LAMMPS
    LUCY_LAMMPS=current .venv/bin/python tests/force_styles.py --json current.json
"""

import argparse
import json
import time
from datetime import datetime
from pathlib import Path

import yaml

import tested_lammps

DIRECTORY = Path(__file__).resolve().parent / "force-styles"
REFERENCES = ("pair-lucy", "pair-lucy-3d", "fix-timestep-reflect_internal")
# steps of fix nve after `run 0`: 4 for the pair style, as LAMMPS's pair-style tests run;
# 25 for the fix (LAMMPS's fix tests run 8), so that atoms reach its walls
PAIR_RUN_STEPS, FIX_RUN_STEPS = 4, 25

COMMAND_FIELDS = ("prerequisites", "pre_commands", "post_commands", "input_file", "pair_style",
                  "pair_coeff", "extract")
STRESS_FIELDS = ("init_stress", "run_stress")
STRESS_COMPONENTS = ("xx", "yy", "zz", "xy", "xz", "yz")
PER_ATOM_FIELDS = ("init_forces", "run_forces", "run_pos", "run_vel")


def command_lines(text):
    """The lines of a multi-line command field (`! ""` is none)."""
    return text.splitlines() if text else []


def read(name, directory=DIRECTORY):
    """The fields of <directory>/<name>.yaml; stresses as 6 numbers, per-atom fields as
    rows [x, y, z] in the order of the atom IDs 1, 2, ..."""
    fields = yaml.safe_load((directory / f"{name}.yaml").read_text())
    fields["epsilon"] = float(fields["epsilon"])  # YAML 1.1 takes 5e-14 for a string
    for key in STRESS_FIELDS:
        if key in fields:
            fields[key] = [float(word) for word in fields[key].split()]
    for key in PER_ATOM_FIELDS:
        if key in fields:
            rows = sorted((int(words[0]), [float(w) for w in words[1:]])
                          for words in map(str.split, fields[key].splitlines()))
            assert [atom for atom, _ in rows] == list(range(1, len(rows) + 1)), key
            fields[key] = [row for _, row in rows]
    return fields


def setup_commands(reference, newton_pair):
    """The commands that set the reference's system up, in the order of LAMMPS's tests:
    pre_commands, the input file, pair_style and pair_coeff, post_commands."""
    commands = [f"variable newton_pair index {newton_pair}",
                f"variable input_dir index {DIRECTORY}",
                *command_lines(reference["pre_commands"]),
                f"include {DIRECTORY / reference['input_file']}"]
    if "pair_style" in reference:
        commands.append(f"pair_style {reference['pair_style']}")
        commands += [f"pair_coeff {line}" for line in command_lines(reference["pair_coeff"])]
    return commands + command_lines(reference["post_commands"])


def per_atom(lmp, name):
    """Rows [x, y, z] of the per-atom vector `name` (x, v, f) in the order of the atom IDs."""
    natoms = lmp.get_natoms()
    flat = lmp.gather_atoms(name, 1, 3)
    return [[flat[3 * i], flat[3 * i + 1], flat[3 * i + 2]] for i in range(natoms)]


def pair_state(lmp, stage):
    """The pair style's energies, virial and forces now, as the fields <stage>_vdwl ... ."""
    pressure = lmp.extract_compute("lucy_virial", 0, 1)  # global vector of compute pressure
    volume = lmp.get_thermo("vol")  # the area in 2d, as compute pressure takes it
    return {f"{stage}_vdwl": lmp.get_thermo("evdwl"),
            f"{stage}_coul": lmp.get_thermo("ecoul"),
            f"{stage}_stress": [pressure[k] * volume for k in range(6)],
            f"{stage}_forces": per_atom(lmp, "f")}


def run_pair_reference(lmp, reference, newton_pair):
    # thermo totals, not per atom as lj units have them by default: pair->eng_vdwl
    lmp.commands_list(setup_commands(reference, newton_pair)
                      + ["compute lucy_virial all pressure NULL pair", "thermo_modify norm no",
                         "run 0 post no"])
    results = {"natoms": lmp.get_natoms(), **pair_state(lmp, "init")}
    lmp.commands_list(["fix lucy_nve all nve", f"run {PAIR_RUN_STEPS} post no"])
    return {**results, **pair_state(lmp, "run")}


def run_fix_reference(lmp, reference, newton_pair):
    lmp.commands_list(setup_commands(reference, newton_pair)
                      + ["run 0 post no", f"run {FIX_RUN_STEPS} post no"])
    return {"natoms": lmp.get_natoms(),
            "global_scalar": lmp.extract_fix("test", 0, 0),
            "run_pos": per_atom(lmp, "x"),
            "run_vel": per_atom(lmp, "v")}


def results(lmp, name, newton_pair="on"):
    """What `lmp` (a fresh lammps instance with the plugin registered) computes for the
    reference `name`, field by field in the order of the YAML file."""
    reference = read(name)
    run = run_pair_reference if "pair_style" in reference else run_fix_reference
    return run(lmp, reference, newton_pair)


def numbers(fields):
    """(label, number) for every result in fields: 'init_vdwl', 'init_stress xy',
    'run_forces 17 y', ... (command fields and epsilon are left out)."""
    for key, value in fields.items():
        if key in STRESS_FIELDS:
            yield from ((f"{key} {c}", v) for c, v in zip(STRESS_COMPONENTS, value))
        elif key in PER_ATOM_FIELDS:
            for atom, row in enumerate(value, start=1):
                yield from ((f"{key} {atom} {c}", v) for c, v in zip("xyz", row))
        elif key == "natoms" or key.startswith(("init_", "run_", "global_")):
            yield key, value


def relative_error(value, expected):
    """As LAMMPS's EXPECT_FP_LE_WITH_EPS: |difference| / the smaller magnitude, or the
    |difference| where one of them is 0."""
    difference = abs(value - expected)
    smaller = min(abs(value), abs(expected))
    return difference if smaller == 0.0 else difference / smaller


def largest_deviation(computed, expected):
    """(error, label) of the number of computed farthest from its value in expected."""
    expected = dict(numbers(expected))
    return max((relative_error(value, expected[label]), label)
               for label, value in numbers(computed))


def command_field(key, value):
    """One command field of a YAML reference, as LAMMPS's generator writes it."""
    if key not in ("input_file", "pair_style"):
        lines = command_lines(value)
        return f"{key}: ! |\n" + "".join(f"  {line}\n" for line in lines) if lines else f'{key}: ! ""\n'
    return f"{key}: {value}\n"


def result_field(key, value):
    """One result field of a YAML reference, in LAMMPS's number formats."""
    if key in STRESS_FIELDS:
        return f"{key}: ! |2-\n  " + " ".join(f"{v:23.16e}" for v in value) + "\n"
    if key in PER_ATOM_FIELDS:
        return f"{key}: ! |2\n" + "".join(
            f"  {atom:3d} " + " ".join(f"{v:23.16e}" for v in row) + "\n"
            for atom, row in enumerate(value, start=1))
    return f"{key}: {value:.15g}\n" if isinstance(value, float) else f"{key}: {value}\n"


def lammps_date(version):
    """LAMMPS's version (YYYYMMDD) as it writes it: '29 Sep 2021'."""
    date = datetime.strptime(str(version), "%Y%m%d")
    return f"{date.day} {date:%b %Y}"


def yaml_text(reference, computed, version):
    """The YAML file of a reference with these results, computed on LAMMPS `version`."""
    text = (f"---\nlammps_version: {lammps_date(version)}\ndate_generated: {time.ctime()}\n"
            f"epsilon: {reference['epsilon']}\n")
    text += "".join(command_field(key, reference[key]) for key in COMMAND_FIELDS
                    if key in reference)
    return text + "".join(result_field(key, value) for key, value in computed.items()) + "...\n"


def compute_all():
    """(LAMMPS version, {reference name: results}) of the LAMMPS tested_lammps selects."""
    import lammps

    from lucy_kappa.plugin import register

    computed = {}
    for name in REFERENCES:
        lmp = register(lammps.lammps(cmdargs=["-log", "none", "-screen", "none"]),
                       tested_lammps.PLUGIN_SO)
        computed[name], version = results(lmp, name), lmp.version()
        lmp.close()
    return version, computed


def main(argv=None):
    parser = argparse.ArgumentParser(description="Regenerate the force-style references "
                                     "(tests/force-styles/*.yaml) on this LAMMPS.")
    parser.add_argument("--json", type=Path, metavar="FILE",
                        help="write the results to FILE instead of rewriting the YAML files")
    args = parser.parse_args(argv)
    version, computed = compute_all()
    if args.json:
        args.json.write_text(json.dumps({"lammps_version": version, "results": computed}))
        return
    for name, values in computed.items():
        (DIRECTORY / f"{name}.yaml").write_text(yaml_text(read(name), values, version))
        print(f"wrote {DIRECTORY / name}.yaml (LAMMPS {lammps_date(version)})")


if __name__ == "__main__":
    main()
