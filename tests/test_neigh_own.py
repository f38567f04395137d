"""pair_style lucy h neigh own: the style's own half neighbor list gives what LAMMPS's list gives.

The reference is the same system with `neigh lammps` (LAMMPS's NPairHalfBin* builds): forces,
energy, per-atom energy and virial and the global virial agree to round-off on random
configurations (2d and 3d, orthogonal and triclinic, newton_pair on and off, one and two atom
types, coincident atoms, boxes smaller than the cutoff); an NVE run in which atoms cross
periodic boundaries and processors follows the same trajectory on 1 and 2 ranks; the forces
are minus the gradient of the energy; every SIMD form runs on the own list.
"""

import ctypes
import re
from pathlib import Path

import numpy as np
import pytest

from conftest import INCLUDE_PLUGIN, parse_thermo, random_2d_deck, run_lmp

# every test here runs LAMMPS (in-process or lmp subprocesses), on any LAMMPS: the style layer
pytestmark = [pytest.mark.slow, pytest.mark.styles]

STYLE_GLOBAL, STYLE_ATOM = 0, 1
TYPE_SCALAR, TYPE_VECTOR, TYPE_ARRAY = 0, 1, 2

# name: dimension, region (box units), number of atoms, atom types, boundary
GEOMETRIES = {
    "2d": (2, "block 0 11 0 9 -0.5 0.5", 220, 1, "p p p"),
    "2d-triclinic": (2, "prism 0 11 0 9 -0.5 0.5 4.0 0 0", 220, 1, "p p p"),
    "2d-two-types": (2, "block 0 11 0 9 -0.5 0.5", 220, 2, "p p p"),
    "2d-triclinic-two-types": (2, "prism 0 11 0 9 -0.5 0.5 -3.5 0 0", 220, 2, "p p p"),
    # box sides below 2 (h + skin): several images of one atom within the cutoff
    "2d-small-box": (2, "prism 0 4.5 0 3.7 -0.5 0.5 1.5 0 0", 30, 1, "p p p"),
    "2d-shrink-wrapped": (2, "block 0 11 0 9 -0.5 0.5", 150, 1, "p s p"),
    "3d": (3, "block 0 8 0 7 0 7.5", 250, 1, "p p p"),
    "3d-triclinic": (3, "prism 0 8 0 7 0 7.5 2.5 -1.5 2.0", 250, 1, "p p p"),
    "3d-two-types": (3, "block 0 8 0 7 0 7.5", 250, 2, "p p p"),
}

COEFFS = {1: ["pair_coeff * *"], 2: ["pair_coeff 1 1 1.0 3.0", "pair_coeff 2 2 0.6 2.4"]}


def positions(rng, dim, region, n):
    """n random positions inside the region (box units; prism: through its tilt), with an
    exactly coincident pair (0, 1), a pair at 1e-12 (2, 3) and a pair (4, 5) at the same y
    (and z), so that the half-list rule meets its ties."""
    words = region.split()
    lo = np.array([float(words[1]), float(words[3]), float(words[5])])
    hi = np.array([float(words[2]), float(words[4]), float(words[6])])
    frac = rng.uniform(0.0, 1.0, (n, 3))
    if dim == 2:
        frac[:, 2] = 0.5
    x = lo + frac * (hi - lo)
    if words[0] == "prism":
        xy, xz, yz = (float(w) for w in words[7:10])
        x[:, 0] += frac[:, 1] * xy + frac[:, 2] * xz
        x[:, 1] += frac[:, 2] * yz
    if dim == 2:
        x[:, 2] = 0.0
    x[1] = x[0]
    x[3] = x[2]
    x[3, 0] += 1e-12
    x[5] = x[4]
    x[5, 0] += 0.9  # (create_atoms remaps it into the box)
    return x


def build(lmp, geometry, neigh, newton, x, skin=0.6, extra=()):
    dim, region, n, ntypes, boundary = GEOMETRIES[geometry]
    cmds = ["units lj", f"dimension {dim}", "atom_style atomic", "atom_modify map array",
            f"newton {newton}", f"boundary {boundary}", f"region box {region}",
            f"create_box {ntypes} box"]
    # repr of Python floats: LAMMPS reads them back exactly (numpy 2's repr names its type)
    cmds += [f"create_atoms {1 + (k % ntypes)} single {float(p[0])!r} {float(p[1])!r} "
             f"{float(p[2])!r} remap yes units box" for k, p in enumerate(x)]
    cmds += ["mass * 1.0", f"pair_style lucy 3.0 neigh {neigh}", *COEFFS[ntypes],
             f"neighbor {skin} bin", *extra]
    lmp.commands_list(cmds)


def by_id(lmp, values, n):
    ids = np.array(lmp.numpy.extract_atom("id")[:n])
    return np.asarray(values)[np.argsort(ids)]


def everything(lmp):
    """Forces, energy, per-atom energy and virial and the global virial, by atom ID."""
    lmp.commands_list(["compute peatom all pe/atom", "compute satom all stress/atom NULL virial",
                       "compute pvir all pressure NULL virial", "run 0 post no"])
    n = lmp.get_natoms()
    assert lmp.extract_setting("nlocal") == n
    return {
        "f": by_id(lmp, lmp.numpy.extract_atom("f")[:n], n),
        "pe": np.array([lmp.extract_compute("thermo_pe", STYLE_GLOBAL, TYPE_SCALAR)]),
        "peatom": by_id(lmp, lmp.numpy.extract_compute("peatom", STYLE_ATOM, TYPE_VECTOR)[:n], n),
        "satom": by_id(lmp, lmp.numpy.extract_compute("satom", STYLE_ATOM, TYPE_ARRAY)[:n], n),
        "virial": np.array(lmp.numpy.extract_compute("pvir", STYLE_GLOBAL, TYPE_VECTOR)[:6]),
    }


def largest_relative_difference(a, b):
    return {key: float(np.abs(a[key] - b[key]).max() / np.abs(a[key]).max()) for key in a}


@pytest.mark.parametrize("newton", ["on", "off"])
@pytest.mark.parametrize("geometry", list(GEOMETRIES))
def test_own_list_gives_what_the_lammps_list_gives(make_lammps, geometry, newton):
    """One rank, random configuration: every result of neigh own within 1e-12 of neigh lammps."""
    dim, region, n, _, _ = GEOMETRIES[geometry]
    x = positions(np.random.default_rng(list(GEOMETRIES).index(geometry)), dim, region, n)
    results = {}
    for neigh in ("lammps", "own"):
        lmp = make_lammps()
        build(lmp, geometry, neigh, newton, x)
        results[neigh] = everything(lmp)
    assert np.abs(results["lammps"]["f"]).max() > 0.1
    deviation = largest_relative_difference(results["lammps"], results["own"])
    print(f"\n[neigh own] {geometry}, newton {newton}: " +
          ", ".join(f"{key} {value:.1e}" for key, value in deviation.items()))
    assert max(deviation.values()) < 1e-12, deviation


@pytest.mark.parametrize("newton", ["on", "off"])
@pytest.mark.parametrize("geometry", ["2d", "2d-triclinic", "3d-triclinic"])
def test_own_list_on_two_ranks(geometry, newton, tmp_path):
    """Two ranks (ghost atoms from the other rank and from periodic images), random atoms:
    forces, per-atom energy and virial, energy and global virial within 1e-12 of neigh lammps."""
    dim, region, n, _, _ = GEOMETRIES[geometry]
    results = {}
    for neigh in ("lammps", "own"):
        deck = f"""{INCLUDE_PLUGIN}
units lj
dimension {dim}
atom_style atomic
newton {newton}
boundary p p p
region box {region}
create_box 1 box
create_atoms 1 random {n} 4711 NULL
mass 1 1.0
pair_style lucy 3.0 neigh {neigh}
pair_coeff * *
neighbor 0.6 bin
compute pea all pe/atom
compute sta all stress/atom NULL virial
compute pvir all pressure NULL virial
thermo_style custom step pe c_pvir[1] c_pvir[2] c_pvir[3] c_pvir[4] c_pvir[5] c_pvir[6]
thermo_modify norm no format float %20.15g
dump state all custom 1 {tmp_path}/state.{neigh}.dump id fx fy fz c_pea c_sta[1] c_sta[2] &
  c_sta[3] c_sta[4] c_sta[5] c_sta[6]
dump_modify state sort id format float %20.15g
run 0 post no
"""
        code, out = run_lmp([], deck, np=2, cwd=tmp_path)
        assert code == 0, out
        grid = re.search(r"(\d+) by (\d+) by (\d+) MPI processor grid", out)
        assert grid and np.prod([int(g) for g in grid.groups()]) == 2, out
        _, rows = parse_thermo(out)[-1]
        results[neigh] = {"per_atom": read_dump(tmp_path / f"state.{neigh}.dump")[:, 1:],
                          "thermo": np.array(rows[-1][1:])}
    a, b = results["lammps"], results["own"]
    virial = [1 + c for c in ([0, 1, 3] if dim == 2 else range(6))]
    deviation = {
        "per-atom": float(np.abs(a["per_atom"] - b["per_atom"]).max()
                          / np.abs(a["per_atom"]).max()),
        "energy": float(abs(a["thermo"][0] - b["thermo"][0]) / abs(a["thermo"][0])),
        "virial": float(np.abs(a["thermo"][virial] - b["thermo"][virial]).max()
                        / np.abs(a["thermo"][virial]).max()),
    }
    print(f"\n[neigh own, 2 ranks] {geometry}, newton {newton}: " +
          ", ".join(f"{key} {value:.1e}" for key, value in deviation.items()))
    assert max(deviation.values()) < 1e-12, deviation


def test_the_log_says_who_builds_the_list(make_lammps, tmp_path):
    """With neigh own the style requests no list from LAMMPS and says so in the log."""
    lmp = make_lammps()
    lmp.command(f"log {tmp_path / 'log.lammps'}")
    x = positions(np.random.default_rng(1), 2, GEOMETRIES["2d"][1], 50)
    build(lmp, "2d", "own", "on", x)
    lmp.commands_list(["run 0 post no", "log none"])
    log = (tmp_path / "log.lammps").read_text()
    assert "pair lucy: neigh own: the pair style builds its half neighbor list" in log
    assert lmp.find_pair_neighlist("lucy") == -1


def test_pair_style_again_restores_the_lammps_list(make_lammps):
    """Every pair_style command starts from the defaults: without the keyword, neigh lammps."""
    lmp = make_lammps()
    x = positions(np.random.default_rng(2), 2, GEOMETRIES["2d"][1], 50)
    build(lmp, "2d", "own", "on", x)
    lmp.command("run 0 post no")
    assert lmp.find_pair_neighlist("lucy") == -1
    f_own = np.array(lmp.numpy.extract_atom("f")[:50])
    lmp.commands_list(["pair_style lucy 3.0", "pair_coeff * *", "run 0 post no"])
    assert lmp.find_pair_neighlist("lucy") >= 0
    f_lammps = np.array(lmp.numpy.extract_atom("f")[:50])
    assert np.abs(f_own - f_lammps).max() < 1e-12 * np.abs(f_lammps).max()


# ---------------------------------------------------------------------------
# forces against finite differences of the energy


@pytest.mark.parametrize("geometry", ["2d-triclinic", "3d"])
def test_own_list_forces_are_minus_the_energy_gradient(make_lammps, geometry):
    """Central differences (step 1e-4) of the energy with the own list (rebuilt at each run 0)."""
    dim, region, _, _, _ = GEOMETRIES[geometry]
    n = 40
    x = positions(np.random.default_rng(11), dim, region, n)
    lmp = make_lammps()
    build(lmp, geometry, "own", "on", x)
    lmp.command("run 0 post no")
    f = np.array(lmp.gather_atoms("f", 1, 3)[:3 * n]).reshape(n, 3)
    x0 = np.array(lmp.gather_atoms("x", 1, 3)[:3 * n]).reshape(n, 3)
    step = 1e-4
    f_fd = np.zeros_like(f)
    for i in range(n):
        for k in range(dim):
            energies = []
            for sign in (1, -1):
                xs = x0.copy()
                xs[i, k] += sign * step
                flat = xs.ravel()
                lmp.scatter_atoms("x", 1, 3, (ctypes.c_double * len(flat))(*flat))
                lmp.command("run 0 post no")
                energies.append(lmp.extract_compute("thermo_pe", STYLE_GLOBAL, TYPE_SCALAR))
            f_fd[i, k] = -(energies[0] - energies[1]) / (2 * step)
    rel = np.abs(f - f_fd).max() / np.abs(f).max()
    print(f"\n[neigh own fd] {geometry}: max|F - F_fd| / max|F| = {rel:.2e}")
    assert np.abs(f).max() > 0.05
    assert rel < 1e-6


# ---------------------------------------------------------------------------
# runs: atoms cross periodic boundaries and processors; LAMMPS reneighbors, the list follows


def run_deck(neigh, dim, tmp_path):
    """NVE of a hot fluid in a box sheared by fix deform (2d triclinic) or a 3d box, thermo
    every 20 steps; between runs the atoms are displaced (pre yes; by a ramp: displace_atoms
    random seeds its generator with each atom's coordinates, so that round-off differences
    would become different displacements) and a run continues with pre no.  Dumps of the
    last step: id, processor, image flags, positions, velocities, per-atom energy and virial."""
    if dim == 2:
        box = ("dimension 2\nlattice sq 1.0\n"
               "region box prism 0 24 0 12 -0.5 0.5 2.0 0 0\n")
        shear = "fix shear all deform 1 xy erate 0.02 remap x\n"
        displace = "displace_atoms all ramp x 0.0 0.6 y 0.0 12.0 units box\n"
    else:
        box = "dimension 3\nlattice sc 1.0\nregion box block 0 10 0 8 0 6\n"
        shear = ""
        displace = "displace_atoms all ramp y 0.0 0.6 z 0.0 6.0 units box\n"
    return f"""{INCLUDE_PLUGIN}
units lj
atom_style atomic
atom_modify map array
boundary p p p
{box}create_box 1 box
create_atoms 1 box
displace_atoms all random 0.25 0.25 {0.25 if dim == 3 else 0.0} 8723
mass 1 1.0
pair_style lucy 3.0 neigh {neigh}
pair_coeff * *
velocity all create 1.0 4928459 loop geom dist gaussian
neighbor 0.4 bin
neigh_modify every 1 delay 0 check yes
timestep 0.01
fix nve all nve
{shear}compute pea all pe/atom
compute sta all stress/atom NULL virial
compute sums all reduce sum c_pea c_sta[1] c_sta[2] c_sta[4]
thermo 20
thermo_style custom step temp pe ke etotal press pxx pyy pxy c_sums[1] c_sums[2] c_sums[3] c_sums[4]
thermo_modify norm no format float %20.15g
dump start all custom 1000 {tmp_path}/start.{neigh}.dump id proc
dump_modify start sort id
run 200
undump start
{displace}run 100
run 100 pre no
write_dump all custom {tmp_path}/end.{neigh}.dump id proc ix iy iz x y z vx vy vz c_pea &
  c_sta[1] c_sta[2] c_sta[3] c_sta[4] c_sta[5] c_sta[6] modify sort id format float %20.15g
"""


def read_dump(path):
    lines = path.read_text().splitlines()
    start = next(k for k, line in enumerate(lines) if line.startswith("ITEM: ATOMS")) + 1
    return np.array([[float(v) for v in line.split()] for line in lines[start:]])


@pytest.mark.parametrize("dim", [2, 3])
def test_runs_follow_the_lammps_list_on_one_and_two_ranks(dim, tmp_path):
    """The thermo of every run and the final state agree with neigh lammps on 1 and 2 ranks;
    LAMMPS reneighbors as often, no dangerous builds; atoms crossed the periodic boundaries and
    changed processor."""
    outputs = {}
    for nprocs in (1, 2):
        for neigh in ("lammps", "own"):
            folder = tmp_path / f"np{nprocs}"
            folder.mkdir(exist_ok=True)
            code, out = run_lmp([], run_deck(neigh, dim, folder), np=nprocs, cwd=folder,
                                timeout=180)
            assert code == 0, out
            assert re.findall(r"Dangerous builds = (\d+)", out) == ["0"] * 3, out
            outputs[nprocs, neigh] = (out, read_dump(folder / f"end.{neigh}.dump"),
                                      read_dump(folder / f"start.{neigh}.dump"))

    # thermo against 1 rank's neigh lammps; per atom against neigh lammps on as many ranks
    # (create_atoms numbers the atoms processor by processor)
    reference_out = outputs[1, "lammps"][0]
    reference_thermo = [np.array(rows) for _, rows in parse_thermo(reference_out)]
    builds = re.findall(r"Neighbor list builds = (\d+)", reference_out)
    assert len(reference_thermo) == 3 and int(builds[0]) > 5
    for (nprocs, neigh), (out, end, start) in outputs.items():
        thermo = [np.array(rows) for _, rows in parse_thermo(out)]
        worst = 0.0
        for a, b in zip(reference_thermo, thermo):
            assert a.shape == b.shape
            worst = max(worst, (np.abs(a - b) / np.abs(a).max(axis=0)).max())
        assert worst < 1e-9, (nprocs, neigh, worst)
        assert re.findall(r"Neighbor list builds = (\d+)", out) == builds
        reference_end = outputs[nprocs, "lammps"][1]
        # the same image flags, positions and velocities, per-atom energy and virial at the end
        assert np.array_equal(end[:, 2:5], reference_end[:, 2:5])
        deviation = np.abs(end[:, 5:11] - reference_end[:, 5:11]).max()
        assert deviation < 1e-8, (nprocs, neigh)
        per_atom = np.abs(end[:, 11:] - reference_end[:, 11:]).max() / np.abs(end[:, 11:]).max()
        assert per_atom < 1e-8, (nprocs, neigh)
        assert np.any(end[:, 2:2 + dim] != 0), "no atom crossed a periodic boundary"
        if nprocs == 2:
            assert np.any(start[:, 1] != end[:, 1]), "no atom changed processor"
        print(f"\n[neigh own run] {dim}d, {nprocs} rank(s), {neigh}: thermo within {worst:.1e} "
              f"of 1 rank, neigh lammps; positions and velocities within {deviation:.1e}, per-atom "
              f"energy and virial within {per_atom:.1e} of neigh lammps; builds {builds}")
    assert reference_thermo[0][-1, 1] > 0.3  # really hot and moving


# ---------------------------------------------------------------------------
# the SIMD forms (LUCY_SIMD picks both the force kernel and the list scan)


@pytest.mark.parametrize("newton", ["on", "off"])
@pytest.mark.parametrize("kernel", ["avx512", "avx2", "generic"])
def test_every_kernel_on_the_own_list(monkeypatch, tmp_path, kernel, newton):
    """2 ranks, 2d one type: the forces of a step without energy (the vectorised path, on the
    own list) and of a step with energy and virial equal those of neigh lammps."""
    monkeypatch.setenv("LUCY_SIMD", kernel)
    frames = {}
    for neigh in ("lammps", "own"):
        deck = random_2d_deck(newton, "prism 0 12 0 9 -0.5 0.5 2.5 0 0",
                              f"lucy 3.0 neigh {neigh}") + f"""
dump forces all custom 1 {tmp_path}/forces.{neigh}.dump id fx fy
dump_modify forces sort id format float %.17g
thermo 2
run 2 post no
"""
        code, out = run_lmp([], deck, np=2, cwd=tmp_path)
        assert code == 0, out
        lines = (tmp_path / f"forces.{neigh}.dump").read_text().splitlines()
        frames[neigh] = {int(lines[k + 1]): np.loadtxt(lines[k + 9:k + 309])[:, 1:]
                         for k, line in enumerate(lines) if line.startswith("ITEM: TIMESTEP")}
    for step in (1, 2):  # 1: no energy (fast path), 2: thermo (general path)
        a, b = frames["lammps"][step], frames["own"][step]
        assert np.abs(a).max() > 0
        assert np.abs(a - b).max() / np.abs(a).max() < 1e-13, step


# ---------------------------------------------------------------------------
# neigh cluster: the cluster-pair list and kernel (2d, one type) against the own half list;
# in 3d neigh cluster is neigh own (docs/performance.md, the 3d one-type kernels)


def cluster_kernel_name(dim=2):
    """What `pair lucy: <dim>d one-type kernel ...` names with neigh cluster on this CPU (the
    cluster kernel needs AVX2 and FMA and 2d; elsewhere neigh cluster runs neigh own's
    kernels)."""
    from test_pair_lucy import cpu_flags, kernel_that_runs
    kernel = kernel_that_runs("avx512", cpu_flags())
    return "avx2-cluster" if dim == 2 and kernel in ("avx512", "avx2") else kernel


def cluster_deck(geometry, neigh, newton, x, dump):
    """The atoms x of a one-type geometry, no integrator: step 1 needs no energy (the
    cluster kernel with neigh cluster), steps 0 and 2 print thermo (energy and virial: its ev
    form); every step dumps forces, steps 0 and 2 per-atom energy and virial."""
    dim, region, n, ntypes, boundary = GEOMETRIES[geometry]
    assert ntypes == 1
    atoms = "\n".join(f"create_atoms 1 single {float(p[0])!r} {float(p[1])!r} {float(p[2])!r} "
                      "remap yes units box" for p in x)
    # the virial components of the dimension (LAMMPS's order xx yy zz xy xz yz)
    components = [1, 2, 4] if dim == 2 else [1, 2, 3, 4, 5, 6]
    forces = "fx fy" if dim == 2 else "fx fy fz"
    return f"""{INCLUDE_PLUGIN}
units lj
dimension {dim}
atom_style atomic
newton {newton}
boundary {boundary}
region box {region}
create_box 1 box
{atoms}
mass 1 1.0
pair_style lucy 3.0 neigh {neigh}
pair_coeff * *
neighbor 0.6 bin
compute pea all pe/atom
compute sta all stress/atom NULL virial
compute pvir all pressure NULL virial
thermo 2
thermo_style custom step pe {" ".join(f"c_pvir[{c}]" for c in components)}
thermo_modify norm no format float %20.15g
dump forces all custom 1 {dump}.forces id {forces}
dump_modify forces sort id format float %.17g
dump state all custom 2 {dump}.state id c_pea {" ".join(f"c_sta[{c}]" for c in components)}
dump_modify state sort id format float %.17g
run 2 post no
"""


def dump_frames(path, n):
    lines = path.read_text().splitlines()
    return {int(lines[k + 1]): np.loadtxt(lines[k + 9:k + 9 + n])[:, 1:]
            for k, line in enumerate(lines) if line.startswith("ITEM: TIMESTEP")}


@pytest.mark.parametrize("nprocs", [1, 2])
@pytest.mark.parametrize("newton", ["on", "off"])
@pytest.mark.parametrize("geometry", ["2d", "2d-triclinic", "2d-small-box", "2d-shrink-wrapped",
                                      "3d", "3d-triclinic"])
def test_cluster_kernel_gives_what_the_own_list_gives(geometry, newton, nprocs, tmp_path):
    """Random atoms (coincident, 1e-12 apart, equal y), 1 and 2 ranks: the forces of the
    cluster kernel's step within 1e-13 of neigh own's (its list kernel), and energy, virial,
    per-atom energy and virial of the other steps, the cluster kernel's ev form, within 1e-13
    of neigh own's general path.  The ev form ran: the forces of step 2 are those of step 1,
    without energy, to the bit (the half list sums them in another order).  In 3d, where
    neigh cluster is neigh own, the same deck shows that it is."""
    dim, region, n, _, _ = GEOMETRIES[geometry]
    x = positions(np.random.default_rng(100 + list(GEOMETRIES).index(geometry)), dim, region, n)
    frames, thermo = {}, {}
    for neigh in ("own", "cluster"):
        dump = tmp_path / f"state.{neigh}.dump"
        code, out = run_lmp([], cluster_deck(geometry, neigh, newton, x, dump), np=nprocs,
                            cwd=tmp_path)
        assert code == 0, out
        grid = re.search(r"(\d+) by (\d+) by (\d+) MPI processor grid", out)
        assert grid and np.prod([int(g) for g in grid.groups()]) == nprocs, out
        if neigh == "cluster":
            assert f"pair lucy: {dim}d one-type kernel {cluster_kernel_name(dim)}\n" in out, out
            if cluster_kernel_name(dim) == "avx2-cluster":
                assert "pair lucy: neigh cluster: the pair style builds its cluster-pair list, " \
                    "which serves every step, those with energy or virial included\n" in out
        frames[neigh] = (dump_frames(Path(f"{dump}.forces"), n),
                         dump_frames(Path(f"{dump}.state"), n))
        thermo[neigh] = np.array(parse_thermo(out)[-1][1])
    (own, own_state), (cluster, cluster_state) = frames["own"], frames["cluster"]
    forces = float(np.abs(own[1] - cluster[1]).max() / np.abs(own[1]).max())
    per_atom = max(float(np.abs(own[s] - cluster[s]).max() / np.abs(own[s]).max()) for s in (0, 2))
    per_atom = max(per_atom, max(float(np.abs(own_state[s] - cluster_state[s]).max()
                                       / np.abs(own_state[s]).max()) for s in (0, 2)))
    # energy against itself, the virial's components against the largest (pxy is a sum of
    # terms of both signs, whose round-off is that of the diagonal's size)
    difference = np.abs(thermo["own"] - thermo["cluster"])
    sums = max(float((difference[:, 1] / np.abs(thermo["own"][:, 1])).max()),
               float(difference[:, 2:].max() / np.abs(thermo["own"][:, 2:]).max()))
    print(f"\n[neigh cluster] {geometry}, newton {newton}, {nprocs} rank(s): forces of the "
          f"kernel's step {forces:.1e}, per-atom {per_atom:.1e}, energy and virial {sums:.1e}")
    assert np.abs(own[1]).max() > 0.1
    assert forces < 1e-13
    assert per_atom < 1e-13 and sums < 1e-13
    if cluster_kernel_name(dim) == "avx2-cluster":
        # (step 0's ghosts in a triclinic box come from borders() through lamda coordinates,
        # the others' from forward communication: not the same to the bit)
        assert np.array_equal(cluster[2], cluster[1])


@pytest.mark.parametrize("newton", ["on", "off"])
def test_cluster_kernel_pressure_without_energy(newton, tmp_path):
    """Thermo of the pressure alone: with newton_pair on LAMMPS asks for the virial from f dot
    r (evflag 0), with it off for the pairs' virial; both within 1e-13 of neigh own's, atoms at
    rest (the pressure is the virial's), on 2 ranks."""
    pressures = {}
    for neigh in ("own", "cluster"):
        deck = random_2d_deck(newton, "prism 0 12 0 9 -0.5 0.5 2.5 0 0",
                              f"lucy 3.0 neigh {neigh}") + """
thermo 1
thermo_style custom step pxx pyy pxy
thermo_modify format float %20.15g
run 2 post no
"""
        code, out = run_lmp([], deck, np=2, cwd=tmp_path)
        assert code == 0, out
        pressures[neigh] = np.array(parse_thermo(out)[-1][1])[:, 1:]
    own, cluster = pressures["own"], pressures["cluster"]
    assert own.shape == (3, 3) and np.abs(own).max() > 0.1
    deviation = float(np.abs(own - cluster).max() / np.abs(own).max())
    print(f"\n[neigh cluster, pressure only] newton {newton}: {deviation:.1e}")
    assert deviation < 1e-13


def walls_deck(neigh, newton, folder):
    """NVE of a hot 2d fluid in two strips behind fix reflect/internal walls (the decks'
    geometry), 400 steps: LAMMPS reneighbors, the cluster list prunes on many steps between."""
    return f"""{INCLUDE_PLUGIN}
units lj
dimension 2
atom_style atomic
atom_modify map array
newton {newton}
boundary p p p
lattice sq 1.0
region box block 0 24 0 12 -0.5 0.5
create_box 1 box
create_atoms 1 box
displace_atoms all random 0.25 0.25 0.0 8723
region left block 0 12 INF INF INF INF units box
group left region left
group right subtract all left
mass 1 1.0
pair_style lucy 3.0 neigh {neigh}
pair_coeff * *
velocity all create 1.0 4928459 loop geom dist gaussian
neighbor 0.4 bin
neigh_modify every 1 delay 0 check yes
timestep 0.01
fix nve all nve
fix wall_left left reflect/internal x 0 12 units box
fix wall_right right reflect/internal x 12 24 units box
compute pea all pe/atom
compute sta all stress/atom NULL virial
compute sums all reduce sum c_pea c_sta[1] c_sta[2] c_sta[4]
thermo 20
thermo_style custom step temp pe ke etotal press pxx pyy pxy f_wall_left f_wall_right &
  c_sums[1] c_sums[2] c_sums[3] c_sums[4]
thermo_modify norm no format float %20.15g
run 400
write_dump all custom {folder}/end.{neigh}.dump id x y vx vy c_pea c_sta[1] c_sta[2] c_sta[4] &
  modify sort id format float %20.15g
"""


@pytest.mark.parametrize("newton", ["on", "off"])
def test_cluster_runs_with_walls_follow_the_own_list(newton, tmp_path):
    """Behind walls, on 1 and 2 ranks: thermo (walls' momentum transfer included) within 1e-9
    of neigh own on 1 rank and the final positions, velocities, per-atom energy and virial
    within 1e-8 of neigh own on as many ranks; as many list builds, none dangerous."""
    outputs = {}
    for nprocs in (1, 2):
        folder = tmp_path / f"np{nprocs}"
        folder.mkdir()
        for neigh in ("own", "cluster"):
            code, out = run_lmp([], walls_deck(neigh, newton, folder), np=nprocs, cwd=folder,
                                timeout=180)
            assert code == 0, out
            assert re.findall(r"Dangerous builds = (\d+)", out) == ["0"], out
            outputs[nprocs, neigh] = (out, read_dump(folder / f"end.{neigh}.dump"))
    reference = np.array(parse_thermo(outputs[1, "own"][0])[-1][1])
    builds = re.findall(r"Neighbor list builds = (\d+)", outputs[1, "own"][0])
    assert int(builds[0]) > 10
    for (nprocs, neigh), (out, end) in outputs.items():
        thermo = np.array(parse_thermo(out)[-1][1])
        assert thermo.shape == reference.shape
        worst = float((np.abs(thermo - reference) / np.abs(reference).max(axis=0)).max())
        assert worst < 1e-9, (nprocs, neigh, worst)
        assert re.findall(r"Neighbor list builds = (\d+)", out) == builds
        own_end = outputs[nprocs, "own"][1]
        state = float(np.abs(end[:, 1:5] - own_end[:, 1:5]).max())
        per_atom = float(np.abs(end[:, 5:] - own_end[:, 5:]).max() / np.abs(own_end[:, 5:]).max())
        assert state < 1e-8 and per_atom < 1e-8, (nprocs, neigh, state, per_atom)
        print(f"\n[neigh cluster, walls] newton {newton}, {nprocs} rank(s), {neigh}: thermo "
              f"within {worst:.1e} of 1 rank, neigh own; positions and velocities within "
              f"{state:.1e}, per-atom energy and virial within {per_atom:.1e} of neigh own")
    assert reference[-1, 1] > 0.3  # hot and moving
    assert np.abs(reference[:, 9:11]).max() > 0  # the walls reflected atoms


def test_cluster_runs_in_a_sheared_box_follow_the_lammps_list(tmp_path):
    """The runs of test_runs_follow_the_lammps_list_on_one_and_two_ranks (2d: fix deform's
    shear with remap, displace_atoms between runs, a run with pre no) with neigh cluster: the
    same thermo within 1e-9 on 1 and 2 ranks and the same final state within 1e-8."""
    outputs = {}
    for nprocs in (1, 2):
        for neigh in ("lammps", "cluster"):
            folder = tmp_path / f"np{nprocs}"
            folder.mkdir(exist_ok=True)
            code, out = run_lmp([], run_deck(neigh, 2, folder), np=nprocs, cwd=folder,
                                timeout=180)
            assert code == 0, out
            assert re.findall(r"Dangerous builds = (\d+)", out) == ["0"] * 3, out
            outputs[nprocs, neigh] = (out, read_dump(folder / f"end.{neigh}.dump"))
    assert f"pair lucy: 2d one-type kernel {cluster_kernel_name()}\n" in outputs[1, "cluster"][0]
    reference = [np.array(rows) for _, rows in parse_thermo(outputs[1, "lammps"][0])]
    for (nprocs, neigh), (out, end) in outputs.items():
        thermo = [np.array(rows) for _, rows in parse_thermo(out)]
        worst = max(float((np.abs(a - b) / np.abs(a).max(axis=0)).max())
                    for a, b in zip(reference, thermo))
        assert worst < 1e-9, (nprocs, neigh, worst)
        lammps_end = outputs[nprocs, "lammps"][1]
        assert np.array_equal(end[:, 2:5], lammps_end[:, 2:5])
        state = float(np.abs(end[:, 5:11] - lammps_end[:, 5:11]).max())
        per_atom = float(np.abs(end[:, 11:] - lammps_end[:, 11:]).max()
                         / np.abs(lammps_end[:, 11:]).max())
        assert state < 1e-8 and per_atom < 1e-8, (nprocs, neigh, state, per_atom)
        print(f"\n[neigh cluster, sheared] {nprocs} rank(s), {neigh}: thermo within {worst:.1e} "
              f"of 1 rank, neigh lammps; state within {state:.1e}, per-atom {per_atom:.1e}")
