"""Tests of compute fourier/modes: its vector against numpy's sums over the atoms (2d and 3d,
a group, atoms outside the box between reneighborings; in-process and with 1 and 2 MPI
ranks), the order of its wave vectors, and its refusals."""

import numpy as np
import pytest

from conftest import INCLUDE_PLUGIN, error_lines, run_lmp

# every test here runs LAMMPS (in-process or lmp subprocesses), on any LAMMPS: the style layer
pytestmark = [pytest.mark.slow, pytest.mark.styles]

STYLE_GLOBAL, TYPE_VECTOR, SIZE_VECTOR = 0, 1, 3


def wave_vectors(nmax, dim):
    """The documented order: integer n with 0 < |n|^2 <= nmax^2 whose first nonzero component
    is positive, sorted by |n|^2, then nx, then ny, then nz; as an (nk, 3) int array."""
    span = range(-nmax, nmax + 1)
    found = [(nx * nx + ny * ny + nz * nz, nx, ny, nz) for nx in span for ny in span
             for nz in (span if dim == 3 else [0])]
    kept = [row for row in found
            if 0 < row[0] <= nmax * nmax and (row[1], row[2], row[3]) > (0, 0, 0)]
    return np.array([row[1:] for row in sorted(kept)], dtype=int)


def numpy_modes(x, v, lengths, nmax, dim):
    """The compute's vector from positions x and velocities v ((n, 3) arrays): per wave
    vector Re, Im of rho_k, j_L,k and (2d) j_T,k."""
    out = []
    for n in wave_vectors(nmax, dim):
        k = 2 * np.pi * n[:dim] / np.asarray(lengths[:dim])
        khat = k / np.linalg.norm(k)
        phase = np.exp(1j * (x[:, :dim] @ k))
        sums = [phase.sum(), ((v[:, :dim] @ khat) * phase).sum()]
        if dim == 2:
            that = np.array([-khat[1], khat[0]])
            sums.append(((v[:, :2] @ that) * phase).sum())
        for s in sums:
            out += [s.real, s.imag]
    return np.array(out)


def random_deck(dim, lengths, natoms=300, seed=58213, nmax=3, group="all", steps=0):
    """A periodic box of the given lengths with natoms at random, Gaussian velocities,
    pair lucy (so that the atoms move and cross the box between reneighborings) and the
    compute fm of nmax over group; `steps` steps of NVE."""
    lz = lengths[2] if dim == 3 else 1.0
    zlo, zhi = (0.0, lz) if dim == 3 else (-0.5, 0.5)
    return f"""units lj
dimension {dim}
atom_style atomic
atom_modify map array
boundary p p p
region box block 0 {lengths[0]} 0 {lengths[1]} {zlo} {zhi}
create_box 1 box
create_atoms 1 random {natoms} {seed} NULL
mass 1 1.0
pair_style lucy 2.0
pair_coeff * *
neighbor 1.0 bin
neigh_modify every 20 delay 0 check no
velocity all create 1.0 {seed + 1} dist gaussian
region left block 0 {0.5 * lengths[0]} INF INF INF INF
group left region left
compute fm {group} fourier/modes {nmax}
timestep 0.01
fix nve all nve
thermo 0
run {steps}
"""


def lammps_state(lmp, group_ids=None):
    n = lmp.get_natoms()
    x = np.array(lmp.gather_atoms("x", 1, 3)[: 3 * n]).reshape(n, 3)
    v = np.array(lmp.gather_atoms("v", 1, 3)[: 3 * n]).reshape(n, 3)
    return x, v


def compute_vector(lmp, name="fm"):
    size = lmp.extract_compute(name, STYLE_GLOBAL, SIZE_VECTOR)
    values = lmp.extract_compute(name, STYLE_GLOBAL, TYPE_VECTOR)
    return np.array([values[i] for i in range(size)])


@pytest.mark.parametrize("dim, lengths, nmax", [(2, (13.0, 9.0), 3), (2, (10.0, 10.0), 4),
                                                (3, (7.0, 6.0, 5.0), 2)])
def test_vector_is_numpys_sums_over_the_atoms(make_lammps, dim, lengths, nmax):
    """A random configuration after 37 steps (atoms outside the box, not rewrapped since the
    last reneighboring at step 20): every value to round-off."""
    lmp = make_lammps()
    lmp.commands_string(random_deck(dim, lengths, nmax=nmax))
    lmp.command("run 37 post no")
    x, v = lammps_state(lmp)
    lo, hi = np.zeros(dim), np.asarray(lengths[:dim])
    outside = ((x[:, :dim] < lo) | (x[:, :dim] >= hi)).any(axis=1).sum()
    assert outside > 0  # the periodicity of the phases is tested too
    got = compute_vector(lmp)
    expected = numpy_modes(x, v, lengths, nmax, dim)
    assert got.size == expected.size == len(wave_vectors(nmax, dim)) * (6 if dim == 2 else 4)
    scale = np.abs(expected).max()
    print(f"\n[fourier/modes] {dim}d {lengths} nmax {nmax}: {got.size} values, {outside} atoms "
          f"outside the box, max |difference| {np.abs(got - expected).max():.2e} of {scale:.3g}")
    assert np.abs(got - expected).max() < 1e-12 * scale * np.sqrt(len(x))


def test_a_group_sums_its_atoms_only(make_lammps):
    lmp = make_lammps()
    lmp.commands_string(random_deck(2, (12.0, 8.0), group="left"))
    x, v = lammps_state(lmp)
    mask = x[:, 0] < 6.0
    assert 0 < mask.sum() < len(x)
    expected = numpy_modes(x[mask], v[mask], (12.0, 8.0), 3, 2)
    got = compute_vector(lmp)
    assert np.abs(got - expected).max() < 1e-12 * np.abs(expected).max() * np.sqrt(len(x))


def test_wave_vector_order_and_one_atoms_phases(make_lammps):
    """nmax = 2 in 2d: (0,1) (1,0) (1,-1) (1,1) (0,2) (2,0); one atom at r with velocity v
    gives rho_k = exp(i k.r), j_L = (k_hat.v) rho_k, j_T = (z x k_hat).v rho_k."""
    assert wave_vectors(2, 2)[:, :2].tolist() == [[0, 1], [1, 0], [1, -1], [1, 1], [0, 2], [2, 0]]
    assert len(wave_vectors(4, 2)) == 24  # the 9 shells of a square box up to |n| = 4
    assert wave_vectors(1, 3).tolist() == [[0, 0, 1], [0, 1, 0], [1, 0, 0]]
    lengths, r, vel = (10.0, 8.0), (1.3, 6.1), (0.4, -0.7)
    lmp = make_lammps()
    lmp.commands_string(f"""units lj
dimension 2
atom_style atomic
boundary p p p
region box block 0 {lengths[0]} 0 {lengths[1]} -0.5 0.5
create_box 1 box
create_atoms 1 single {r[0]} {r[1]} 0.0 units box
mass 1 1.0
velocity all set {vel[0]} {vel[1]} 0.0
compute fm all fourier/modes 2
run 0
""")
    got = compute_vector(lmp).reshape(-1, 6)
    assert got.shape == (6, 6)
    for row, n in zip(got, wave_vectors(2, 2)):
        k = 2 * np.pi * n[:2] / np.array(lengths)
        khat = k / np.linalg.norm(k)
        rho = np.exp(1j * k @ np.array(r))
        expected = [rho, khat @ np.array(vel) * rho,
                    np.array([-khat[1], khat[0]]) @ np.array(vel) * rho]
        assert np.allclose(row, np.ravel([[z.real, z.imag] for z in expected]), atol=1e-14)


def _read_ave_time(path):
    rows = [line.split() for line in path.read_text().splitlines() if not line.startswith("#")]
    return {int(row[0]): np.array([float(value) for value in row[1:]]) for row in rows}


def _read_dump(path):
    """step -> (x, v) of a dump custom file of id x y z vx vy vz sorted by id."""
    frames, lines, i = {}, path.read_text().splitlines(), 0
    while i < len(lines):
        step, natoms = int(lines[i + 1]), int(lines[i + 3])
        table = np.array([[float(w) for w in line.split()] for line in lines[i + 9:i + 9 + natoms]])
        frames[step] = (table[:, 1:4], table[:, 4:7])
        i += 9 + natoms
    return frames


@pytest.mark.parametrize("ranks", [1, 2])
def test_mpi_ranks_sum_to_numpys_values(tmp_path, ranks):
    """lmp on 1 and 2 ranks: fix ave/time c_fm[*] (the fluid deck's record) at steps 0 and 53
    against numpy's sums over a dump of the same steps."""
    lengths, nmax = (16.0, 11.0), 3
    deck = INCLUDE_PLUGIN + "\n" + random_deck(2, lengths, natoms=400, nmax=nmax) + f"""
fix rec all ave/time 53 1 53 c_fm[*] format " %.17g" file {tmp_path}/fm.dat
dump d all custom 53 {tmp_path}/atoms.dump id x y z vx vy vz
dump_modify d sort id format float %.17g
run 53
"""
    rc, out = run_lmp([], deck, np=ranks, cwd=tmp_path)
    assert rc == 0, out
    if ranks == 2:
        assert "2 by 1 by 1 MPI processor grid" in out or "1 by 2 by 1 MPI" in out, out
    records, frames = _read_ave_time(tmp_path / "fm.dat"), _read_dump(tmp_path / "atoms.dump")
    assert sorted(records) == sorted(frames) == [0, 53]
    header = (tmp_path / "fm.dat").read_text().splitlines()[1].split()
    assert header[1:3] == ["TimeStep", "c_fm[1]"] and len(header) == 2 + 6 * len(
        wave_vectors(nmax, 2))
    for step, (x, v) in frames.items():
        expected = numpy_modes(x, v, lengths, nmax, 2)
        worst = np.abs(records[step] - expected).max()
        print(f"\n[fourier/modes] {ranks} rank(s), step {step}: max |difference| {worst:.2e}")
        assert worst < 1e-12 * np.abs(expected).max() * np.sqrt(len(x))


# ---------------------------------------------------------------------------
# refusals: each an ERROR line naming the problem (lmp subprocesses: an error ends LAMMPS)

BOX_2D = """units lj
dimension 2
atom_style atomic
boundary {boundary}
region box {region}
create_box 1 box
create_atoms 1 random 20 4811 NULL
mass 1 1.0
"""
SQUARE = "block 0 10 0 10 -0.5 0.5"

REFUSALS = {
    "nmax 0": (BOX_2D.format(boundary="p p p", region=SQUARE)
               + "compute fm all fourier/modes 0\n", "nmax must be an integer >= 1"),
    "nmax negative": (BOX_2D.format(boundary="p p p", region=SQUARE)
                      + "compute fm all fourier/modes -2\n", "got -2"),
    "nmax not an integer": (BOX_2D.format(boundary="p p p", region=SQUARE)
                            + "compute fm all fourier/modes 2.5\n", "2.5"),
    "no nmax": (BOX_2D.format(boundary="p p p", region=SQUARE)
                + "compute fm all fourier/modes\n", "usage is compute ID group fourier/modes nmax"),
    "two arguments": (BOX_2D.format(boundary="p p p", region=SQUARE)
                      + "compute fm all fourier/modes 2 3\n", "expected 1"),
    "too many wave vectors": (BOX_2D.format(boundary="p p p", region=SQUARE)
                              + "compute fm all fourier/modes 100000\n", "the limit is"),
    "y not periodic": (BOX_2D.format(boundary="p f p", region=SQUARE)
                       + "compute fm all fourier/modes 2\n", "the y boundary is not periodic"),
    "3d z not periodic": ("""units lj
dimension 3
atom_style atomic
boundary p p f
region box block 0 6 0 6 0 6
create_box 1 box
compute fm all fourier/modes 2
""", "the z boundary is not periodic"),
    "triclinic": (BOX_2D.format(boundary="p p p", region="prism 0 10 0 10 -0.5 0.5 2 0 0")
                  + "compute fm all fourier/modes 2\n", "does not support triclinic boxes"),
    "made non-periodic after": (BOX_2D.format(boundary="p p p", region=SQUARE)
                                + "compute fm all fourier/modes 2\n"
                                + "change_box all boundary f p p\n"
                                + "thermo_style custom step c_fm[1]\nrun 0\n",
                                "the x boundary is not periodic"),
}


@pytest.mark.parametrize("case", list(REFUSALS))
def test_bad_input_is_refused_by_name(case):
    deck, expected = REFUSALS[case]
    rc, out = run_lmp([], INCLUDE_PLUGIN + "\n" + deck)
    errors = error_lines(out)
    assert rc != 0 and errors, out
    assert any(expected in line for line in errors), errors
