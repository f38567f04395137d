"""Tests of fix reflect/internal: confinement in hot runs (serial and 2 ranks), single
reflections, the reflection count (and its restart), and the setup check."""

import ctypes

import numpy as np
import pytest

from conftest import INCLUDE_PLUGIN, error_lines, parse_thermo, run_lmp

# every test here runs LAMMPS (in-process or lmp subprocesses), on any LAMMPS: the style layer
pytestmark = [pytest.mark.slow, pytest.mark.styles]

STYLE_GLOBAL, TYPE_SCALAR = 0, 0


def min_image_offset(coord, lo, hi, length):
    """Offset of coord from the slab centre, minimum image in a periodic box of this length."""
    u = coord - 0.5 * (lo + hi)
    return u - length * np.round(u / length)


# ---------------------------------------------------------------------------
# hot runs in multi-slab geometries


# name: box (Lx, Ly), list of slabs per group: [(dim, lo, hi), ...]
GEOMETRIES = {
    # the 4(N x M) geometry with N = M = 6: strips touching x = 0 and x = Lx
    "strips": ((24.0, 6.0), [[("x", 0.0, 6.0)], [("x", 6.0, 12.0)],
                             [("x", 12.0, 18.0)], [("x", 18.0, 24.0)]]),
    # the same shifted by 3: strip 0 straddles the periodic boundary (x in [-3, 3])
    "shifted": ((24.0, 6.0), [[("x", -3.0, 3.0)], [("x", 3.0, 9.0)],
                              [("x", 9.0, 15.0)], [("x", 15.0, 21.0)]]),
    # 2 x 2 blocks confined in x and y, straddling both periodic boundaries
    "blocks": ((12.0, 12.0), [[("x", -3.0, 3.0), ("y", -3.0, 3.0)],
                              [("x", 3.0, 9.0), ("y", -3.0, 3.0)],
                              [("x", -3.0, 3.0), ("y", 3.0, 9.0)],
                              [("x", 3.0, 9.0), ("y", 3.0, 9.0)]]),
}


def group_of(pos, slabs_per_group, box):
    """Index of the group whose slabs contain the lattice site pos (x, y)."""
    for g, slabs in enumerate(slabs_per_group):
        if all(abs(min_image_offset(pos["xy".index(d)], lo, hi, box["xy".index(d)]))
               < 0.5 * (hi - lo) for d, lo, hi in slabs):
            return g
    raise AssertionError(f"site {pos} in no slab")


def hot_deck(geometry, temperature=5.0, seed=87287):
    """Deck text: 2D Lucy fluid at density 1 with one reflect/internal fix per group.

    Atoms sit on a square lattice offset by half a spacing, so none starts on a wall.  Every
    step, the per-atom variable out flags each atom farther from its slab centre (minimum
    image) than half the slab width; fix ave/time keeps the running mean of their number,
    f_outside, which must stay exactly 0.
    """
    (lx, ly), slabs_per_group = GEOMETRIES[geometry]
    nx, ny = int(lx), int(ly)
    groups = [[] for _ in slabs_per_group]
    atom_id = 0
    # create_atoms box loops over the lattice in this order (y outer, x inner) in serial;
    # groups are made by id only after checking membership from the positions below
    sites = [(i + 0.5, j + 0.5) for j in range(ny) for i in range(nx)]
    lines = [
        INCLUDE_PLUGIN,
        "units lj", "dimension 2", "atom_style atomic", "atom_modify map array",
        "boundary p p p",
        "lattice sq 1.0 origin 0.5 0.5 0.0",
        f"region box block 0 {lx} 0 {ly} -0.5 0.5",
        "create_box 1 box",
    ]
    for x, y in sites:
        atom_id += 1
        groups[group_of((x, y), slabs_per_group, (lx, ly))].append(atom_id)
        lines.append(f"create_atoms 1 single {x} {y} 0.0 units box")
    flags = []
    for g, (ids, slabs) in enumerate(zip(groups, slabs_per_group)):
        lines.append(f"group g{g} id " + " ".join(map(str, ids)))
        spec = " ".join(f"{d} {lo} {hi}" for d, lo, hi in slabs)
        lines.append(f"fix wall{g} g{g} reflect/internal {spec} units box")
        for k, (d, lo, hi) in enumerate(slabs):
            length = "lx" if d == "x" else "ly"
            centre, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
            lines.append(f'variable u{g}{k} atom "{d} - {centre}"')
            lines.append(
                f'variable o{g}{k} atom "gmask(g{g}) * '
                f'(abs(v_u{g}{k} - {length}*round(v_u{g}{k}/{length})) > {half} + 1e-9)"'
            )
            flags.append(f"v_o{g}{k}")
    lines += [
        f'variable out atom "{" + ".join(flags)}"',
        "compute nout all reduce sum v_out",
        "fix outside all ave/time 1 1 1 c_nout ave running",
        "mass 1 1.0",
        "pair_style lucy 3.0",
        "pair_coeff * *",
        f"velocity all create {temperature} {seed} loop geom dist gaussian",
        "neighbor 0.3 bin",
        "neigh_modify every 1 delay 0 check yes",
        "timestep 0.01",
        "fix nve all nve",
        "thermo_style custom step temp pe etotal c_nout f_outside "
        + " ".join(f"f_wall{g}" for g in range(len(groups))),
        "thermo_modify norm no format float %20.15g",
    ]
    return "\n".join(lines) + "\n", groups


def check_inside(lmp, groups, geometry, tol=1e-9):
    """Largest excursion beyond its slab of any atom (<= 0 when all are inside)."""
    (lx, ly), slabs_per_group = GEOMETRIES[geometry]
    n = lmp.get_natoms()
    x = np.array(lmp.gather_atoms("x", 1, 3)[: 3 * n]).reshape(n, 3)
    worst = -np.inf
    for ids, slabs in zip(groups, slabs_per_group):
        idx = np.array(ids) - 1
        for d, lo, hi in slabs:
            k = "xy".index(d)
            u = min_image_offset(x[idx, k], lo, hi, (lx, ly)[k])
            worst = max(worst, float(np.abs(u).max() - 0.5 * (hi - lo)))
    return worst


@pytest.mark.slow
@pytest.mark.parametrize("geometry", list(GEOMETRIES))
def test_hot_run_keeps_every_atom_in_its_slab(make_lammps, geometry):
    """T = 5, dt = 0.01, 20 000 steps: no atom outside its slab at any step."""
    deck, groups = hot_deck(geometry)
    lmp = make_lammps()
    lmp.commands_string(deck)
    lmp.command("thermo 0")
    lmp.command("run 0")
    nchunks, chunk = 200, 100
    worst = -np.inf
    for _ in range(nchunks):
        lmp.command(f"run {chunk} pre no post no")
        worst = max(worst, check_inside(lmp, groups, geometry))
        assert worst <= 1e-9, f"an atom is {worst} outside its slab at step {lmp.get_thermo('step')}"
    assert lmp.get_thermo("step") == nchunks * chunk
    # the per-step check inside the deck (running mean of the number outside)
    assert lmp.extract_fix("outside", STYLE_GLOBAL, TYPE_SCALAR) == 0.0
    counts = [lmp.extract_fix(f"wall{g}", STYLE_GLOBAL, TYPE_SCALAR) for g in range(len(groups))]
    print(f"\n[reflect] {geometry}: reflections per group {counts}, "
          f"closest approach to a wall {-worst:.2e}, T_end = {lmp.get_thermo('temp'):.2f}")
    # hot atoms hit the walls a lot: thousands of reflections per group
    assert min(counts) > 1000
    assert lmp.get_natoms() == sum(len(g) for g in groups)


@pytest.mark.slow
@pytest.mark.parametrize("geometry", ["strips", "blocks"])
def test_hot_run_two_ranks(geometry):
    """The same hot run on 2 MPI ranks, the deck checking itself every step."""
    deck, groups = hot_deck(geometry)
    deck += "thermo 1000\nrun 20000\n"
    deck += 'print "OUTSIDE_MEAN $(f_outside:%.17g)"\n'
    rc, out = run_lmp([], deck, np=2, timeout=180)
    assert rc == 0, out
    assert "by 1 MPI processor grid" in out and ("2 by 1" in out or "1 by 2" in out), out
    assert "OUTSIDE_MEAN 0\n" in out, out
    header, rows = parse_thermo(out)[-1]
    last = dict(zip(header, rows[-1]))
    assert last["Step"] == 20000
    counts = [last[f"f_wall{g}"] for g in range(len(groups))]
    print(f"\n[reflect] {geometry}, 2 ranks: reflections per group {counts}")
    assert min(counts) > 1000
    assert all(row[header.index("c_nout")] == 0 for row in rows)


def test_one_vs_two_ranks_same_reflections():
    """With walls, 1 and 2 ranks give the same thermo and the same reflection counts."""
    deck, groups = hot_deck("shifted", temperature=1.0)
    deck += "thermo 20\nrun 200\n"
    results = {}
    for np_ in (1, 2):
        rc, out = run_lmp([], deck, np=np_, timeout=120)
        assert rc == 0, out
        header, rows = parse_thermo(out)[-1]
        results[np_] = np.array(rows)
    a, b = results[1], results[2]
    walls = [header.index(f"f_wall{g}") for g in range(len(groups))]
    assert np.array_equal(a[:, walls], b[:, walls])
    assert a[-1, walls].min() > 0
    cols = [header.index(c) for c in ("Temp", "PotEng", "TotEng")]
    assert np.abs(a[:, cols] - b[:, cols]).max() / np.abs(a[:, cols]).max() < 1e-9


# ---------------------------------------------------------------------------
# single reflections, exactly


def one_atom(lmp, dim, box, pos, vel, fix_args, dt=0.1, extra=()):
    zlo, zhi = (-0.5, 0.5) if dim == 2 else (0.0, box[2])
    lmp.commands_list([
        "units lj", f"dimension {dim}", "atom_style atomic", "atom_modify map array",
        "boundary p p p",
        f"region box block 0 {box[0]} 0 {box[1]} {zlo} {zhi}",
        "create_box 1 box", *extra,
        f"create_atoms 1 single {float(pos[0])!r} {float(pos[1])!r} {float(pos[2])!r} units box",
        "mass 1 1.0",
        "pair_style lucy 3.0", "pair_coeff * * 0.0",
        f"velocity all set {float(vel[0])!r} {float(vel[1])!r} {float(vel[2])!r}",
        f"fix wall all reflect/internal {fix_args}",
        "fix nve all nve",
        f"timestep {float(dt)!r}",
        "run 0",
    ])


def atom_state(lmp):
    x = np.array(lmp.gather_atoms("x", 1, 3)[:3])
    v = np.array(lmp.gather_atoms("v", 1, 3)[:3])
    return x, v


# dim, box, position, velocity, fix arguments, reflected dimension, wall position (box units)
SINGLE_CASES = {
    "x-hi": (2, (20, 20), (9.95, 3.0, 0.0), (1.0, 0.3, 0.0), "x 5 10 units box", 0, 10.0),
    "x-lo": (2, (20, 20), (5.02, 3.0, 0.0), (-0.5, -0.7, 0.0), "x 5 10 units box", 0, 5.0),
    "y-hi": (2, (20, 20), (7.0, 3.98, 0.0), (0.2, 0.4, 0.0), "x 5 10 y 2 4 units box", 1, 4.0),
    "z-lo-3d": (3, (20, 20, 20), (7.0, 3.0, 1.01), (0.2, 0.4, -0.3), "z 1 2 units box", 2, 1.0),
    "touching-0": (2, (20, 20), (0.03, 3.0, 0.0), (-0.5, 0.1, 0.0), "x 0 5 units box", 0, 0.0),
    "touching-Lx": (2, (20, 20), (19.97, 3.0, 0.0), (0.5, 0.1, 0.0), "x 15 20 units box", 0, 20.0),
    "straddle-hi": (2, (20, 20), (2.95, 3.0, 0.0), (1.0, 0.0, 0.0), "x -3 3 units box", 0, 3.0),
    "straddle-lo": (2, (20, 20), (17.05, 3.0, 0.0), (-1.0, 0.0, 0.0), "x -3 3 units box", 0, 17.0),
    # default units lattice: lattice spacing 2 => the slab x 2.5 5 is [5, 10] in box units
    "lattice-units": (2, (20, 20), (9.95, 3.0, 0.0), (1.0, 0.3, 0.0), "x 2.5 5", 0, 10.0),
    # a slab nearly as wide as the box: the gap to its periodic image is 0.1 and the atom
    # crosses the upper wall by 0.09 > gap/2, so the minimum image alone would put it beyond
    # the lower wall; the reflection must still be off the upper wall
    "narrow-gap": (2, (10, 10), (9.94, 3.0, 0.0), (1.0, 0.0, 0.0), "x 0.05 9.95 units box", 0, 9.95),
}


@pytest.mark.parametrize("case", list(SINGLE_CASES))
def test_single_reflection(make_lammps, case):
    """Position mirrored in the wall, normal velocity reversed, tangential kept, KE kept, count 1."""
    dim, box, pos, vel, fix_args, d, wall = SINGLE_CASES[case]
    if dim == 2:
        box = (*box, 1.0)
    lmp = make_lammps()
    extra = ("lattice sq 0.25",) if case == "lattice-units" else ()
    one_atom(lmp, dim, box, pos, vel, fix_args, extra=extra)
    x0, v0 = atom_state(lmp)
    assert lmp.extract_fix("wall", STYLE_GLOBAL, TYPE_SCALAR) == 0.0
    ke0 = lmp.get_thermo("ke")
    lmp.command("run 1")
    x1, v1 = atom_state(lmp)
    trial = x0 + 0.1 * v0  # where fix nve put it (no force: scale 0)
    assert (trial[d] - wall) * (x0[d] - wall) < 0, "the case must cross the wall"
    expected = trial.copy()
    expected[d] = 2.0 * wall - trial[d]
    # compare in the periodic sense (the atom may sit outside [0, L) until reneighboring)
    dx = x1 - expected
    dx[:dim] -= np.asarray(box[:dim]) * np.round(dx[:dim] / np.asarray(box[:dim]))
    assert np.abs(dx).max() < 1e-12, (x1, expected)
    assert v1[d] == -v0[d]
    others = [k for k in range(3) if k != d]
    assert np.array_equal(v1[others], v0[others])
    assert lmp.get_thermo("ke") == ke0
    assert lmp.extract_fix("wall", STYLE_GLOBAL, TYPE_SCALAR) == 1.0
    # and the next step is free flight away from the wall: no second reflection
    lmp.command("run 1")
    x2, v2 = atom_state(lmp)
    assert np.array_equal(v2, v1)
    assert lmp.extract_fix("wall", STYLE_GLOBAL, TYPE_SCALAR) == 1.0


# ---------------------------------------------------------------------------
# the count


def emulate(x, v, slabs, box, dt, nsteps):
    """Free flight + the fix's reflection rule (non-periodic-crossing slabs), in numpy."""
    x = x.copy()
    v = v.copy()
    count = 0
    for _ in range(nsteps):
        x += dt * v
        for d, lo, hi in slabs:
            half = 0.5 * (hi - lo)
            u = x[:, d] - 0.5 * (lo + hi)
            above, below = u > half, u < -half
            x[above, d] += (2.0 * half - u[above]) - u[above]
            x[below, d] += (-2.0 * half - u[below]) - u[below]
            v[above | below, d] *= -1.0
            count += int(above.sum() + below.sum())
    return x, v, count


def test_scalar_counts_reflections(make_lammps):
    """200 free atoms in an x-y slab for 1000 steps: count and trajectories match an emulation."""
    rng = np.random.default_rng(11)
    n, box, dt, nsteps = 200, (10.0, 10.0), 0.01, 1000
    slabs = [(0, 2.0, 8.0), (1, 1.0, 6.0)]
    x = np.zeros((n, 3))
    x[:, 0] = rng.uniform(2.0, 8.0, n)
    x[:, 1] = rng.uniform(1.0, 6.0, n)
    v = np.zeros((n, 3))
    v[:, :2] = rng.normal(0.0, 2.0, (n, 2))
    lmp = make_lammps()
    lmp.commands_list([
        "units lj", "dimension 2", "atom_style atomic", "atom_modify map array",
        "boundary p p p", f"region box block 0 {box[0]} 0 {box[1]} -0.5 0.5", "create_box 1 box",
        *[f"create_atoms 1 single {float(p[0])!r} {float(p[1])!r} 0.0 units box" for p in x],
        "mass 1 1.0", "pair_style lucy 3.0", "pair_coeff * * 0.0",
        "fix wall all reflect/internal x 2 8 y 1 6 units box",
        "fix nve all nve", f"timestep {dt}", "run 0",
    ])
    flat = v.ravel()
    lmp.scatter_atoms("v", 1, 3, (ctypes.c_double * len(flat))(*flat))
    lmp.command("run 0")
    ke0 = lmp.get_thermo("ke")
    lmp.command(f"run {nsteps}")
    x_ref, v_ref, count_ref = emulate(x, v, slabs, box, dt, nsteps)
    count = lmp.extract_fix("wall", STYLE_GLOBAL, TYPE_SCALAR)
    print(f"\n[reflect] {n} free atoms, {nsteps} steps: {count:.0f} reflections (emulation {count_ref})")
    assert count_ref > 1000
    assert count == count_ref
    xl, vl = (np.array(lmp.gather_atoms(k, 1, 3)[: 3 * n]).reshape(n, 3) for k in ("x", "v"))
    assert np.abs(xl - x_ref).max() < 1e-10
    assert np.array_equal(np.abs(vl), np.abs(v_ref)) and np.array_equal(vl, v_ref)
    # elastic walls: kinetic energy is exactly that of the start
    assert lmp.get_thermo("ke") == pytest.approx(ke0, rel=1e-15)


def test_count_survives_restart(make_lammps, tmp_path):
    """The cumulative count is in the restart file and continues after read_restart."""
    deck, groups = hot_deck("strips", temperature=2.0)
    lmp = make_lammps()
    lmp.commands_string(deck)
    lmp.command("thermo 0")
    lmp.command("run 300")
    counts = [lmp.extract_fix(f"wall{g}", STYLE_GLOBAL, TYPE_SCALAR) for g in range(4)]
    assert min(counts) > 0
    restart = tmp_path / "walls.restart"
    lmp.command(f"write_restart {restart}")

    lmp2 = make_lammps()
    lmp2.command(f"read_restart {restart}")  # the plugin is registered by make_lammps
    (lx, ly), slabs_per_group = GEOMETRIES["strips"]
    for g, slabs in enumerate(slabs_per_group):
        spec = " ".join(f"{d} {lo} {hi}" for d, lo, hi in slabs)
        lmp2.command(f"fix wall{g} g{g} reflect/internal {spec} units box")
    lmp2.commands_list(["fix nve all nve", "neighbor 0.3 bin", "run 0"])
    restored = [lmp2.extract_fix(f"wall{g}", STYLE_GLOBAL, TYPE_SCALAR) for g in range(4)]
    assert restored == counts
    lmp2.command("run 100")
    after = [lmp2.extract_fix(f"wall{g}", STYLE_GLOBAL, TYPE_SCALAR) for g in range(4)]
    assert all(a >= c for a, c in zip(after, counts)) and sum(after) > sum(counts)


# ---------------------------------------------------------------------------
# setup check and the too-large-step check (these end LAMMPS: subprocesses)


def outside_deck(n_outside):
    lines = [
        INCLUDE_PLUGIN, "units lj", "dimension 2", "atom_style atomic", "boundary p p p",
        "region box block 0 20 0 20 -0.5 0.5", "create_box 1 box",
        "create_atoms 1 single 5.0 5.0 0.0 units box",   # on the wall: inside
        "create_atoms 1 single 7.5 5.0 0.0 units box",
        "create_atoms 1 single 10.0 5.0 0.0 units box",  # on the wall: inside
    ]
    for k in range(n_outside):  # spread over both halves of the box (both ranks)
        lines.append(f"create_atoms 1 single {2.0 + 15.0 * (k % 2) + 0.1 * k} 12.0 0.0 units box")
    lines += ["mass 1 1.0", "pair_style lucy 3.0", "pair_coeff * * 0.0",
              "fix wall all reflect/internal x 5 10 units box", "fix nve all nve", "run 10"]
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize("nprocs", [1, 2])
def test_atoms_outside_at_setup_is_an_error(nprocs):
    rc, out = run_lmp([], outside_deck(3), np=nprocs)
    assert rc != 0 and rc > 0, out
    errors = error_lines(out)
    assert errors and any("3 atom(s) of group all are outside their slab at setup" in e
                          for e in errors), out


def test_atoms_on_the_walls_are_inside():
    rc, out = run_lmp([], outside_deck(0))
    assert rc == 0, out
    assert not error_lines(out)


def test_step_longer_than_slab_is_an_error():
    deck = f"""{INCLUDE_PLUGIN}
units lj
dimension 2
atom_style atomic
boundary p p p
region box block 0 10 0 10 -0.5 0.5
create_box 1 box
create_atoms 1 single 4.5 5.0 0.0 units box
mass 1 1.0
pair_style lucy 3.0
pair_coeff * * 0.0
velocity all set 20.0 0.0 0.0
fix wall all reflect/internal x 4 5 units box
fix nve all nve
timestep 0.1
run 2
"""
    rc, out = run_lmp([], deck)
    assert rc > 0, out
    assert any("atom 1 moved farther than the x slab width in one step at step 1" in e
               for e in error_lines(out)), out
