"""Tests of pair_style lucy: energy, forces, virial, single(), newton, MPI, NVE, restart, data files.

The reference for everything is the formula of docs/styles/pair_lucy.rst, evaluated here in numpy:
    phi(r) = scale C_d (1 + 3 s)(1 - s)^3,  s = r/h < 1,   C_2 = 5/(pi h^2),  C_3 = 105/(16 pi h^3)
    -phi'(r)/r = 12 scale C_d (1 - s)^2 / h^2   (the "fpair" of LAMMPS: F_i = fpair * (x_i - x_j))
"""

import ctypes
import math
import re
from pathlib import Path

import numpy as np
import pytest

from conftest import INCLUDE_PLUGIN, parse_thermo, random_2d_deck, run_lmp

# every test here runs LAMMPS (in-process or lmp subprocesses), on any LAMMPS: the style layer
pytestmark = [pytest.mark.slow, pytest.mark.styles]

# LAMMPS library constants (lammps.constants in newer modules)
STYLE_GLOBAL, STYLE_ATOM, STYLE_LOCAL = 0, 1, 2
TYPE_SCALAR, TYPE_VECTOR, TYPE_ARRAY = 0, 1, 2


# ---------------------------------------------------------------------------
# reference formulas


def norm_const(h, dim):
    return 5.0 / (math.pi * h * h) if dim == 2 else 105.0 / (16.0 * math.pi * h**3)


def phi_ref(r, h, dim, scale=1.0):
    r = np.asarray(r, dtype=float)
    s = r / h
    w = 1.0 - s
    return np.where(s < 1.0, scale * norm_const(h, dim) * (1.0 + 3.0 * s) * w**3, 0.0)


def fpair_ref(r, h, dim, scale=1.0):
    """-phi'(r)/r."""
    r = np.asarray(r, dtype=float)
    w = 1.0 - r / h
    return np.where(r < h, 12.0 * scale * norm_const(h, dim) * w * w / (h * h), 0.0)


def mix_params(s1, h1, s2, h2, rule):
    """scale and h of an unlike pair from Pair::mix_energy / mix_distance (eps=scale, sigma=h)."""
    if rule in ("geometric", "arithmetic"):
        scale = math.sqrt(s1 * s2)
    else:  # sixthpower
        scale = 2.0 * math.sqrt(s1 * s2) * h1**3 * h2**3 / (h1**6 + h2**6)
    if rule == "geometric":
        h = math.sqrt(h1 * h2)
    elif rule == "arithmetic":
        h = 0.5 * (h1 + h2)
    else:
        h = ((h1**6 + h2**6) / 2.0) ** (1.0 / 6.0)
    return scale, h


def reference_system(x, types, box, dim, params):
    """Brute-force energy, forces and virial (xx,yy,zz,xy,xz,yz) of a periodic system.

    params[(ti, tj)] = (scale, h) for ti <= tj.  Needs box lengths > 2 h (one image per pair).
    """
    x = np.asarray(x, dtype=float)
    types = np.asarray(types)
    n = len(x)
    box = np.asarray(box, dtype=float)
    energy = 0.0
    forces = np.zeros((n, 3))
    virial = np.zeros(6)
    for i in range(n - 1):
        d = x[i] - x[i + 1 :]
        d[:, :dim] -= box[:dim] * np.round(d[:, :dim] / box[:dim])
        r = np.sqrt((d * d).sum(axis=1))
        tj = types[i + 1 :]
        scale = np.empty(len(r))
        h = np.empty(len(r))
        for t in np.unique(tj):
            scale[tj == t], h[tj == t] = params[tuple(sorted((int(types[i]), int(t))))]
        c = np.where(dim == 2, 5.0 / (np.pi * h * h), 105.0 / (16.0 * np.pi * h**3))
        s = r / h
        w = np.where(s < 1.0, 1.0 - s, 0.0)
        energy += float((scale * c * (1.0 + 3.0 * s) * w**3).sum())
        fp = 12.0 * scale * c * w * w / (h * h)
        fij = fp[:, None] * d
        forces[i] += fij.sum(axis=0)
        forces[i + 1 :] -= fij
        virial += np.array([
            (fij[:, 0] * d[:, 0]).sum(), (fij[:, 1] * d[:, 1]).sum(), (fij[:, 2] * d[:, 2]).sum(),
            (fij[:, 0] * d[:, 1]).sum(), (fij[:, 0] * d[:, 2]).sum(), (fij[:, 1] * d[:, 2]).sum(),
        ])
    return energy, forces, virial


# ---------------------------------------------------------------------------
# building systems in an in-process LAMMPS


def build(lmp, dim, box, x, types=None, ntypes=1, pair="pair_style lucy 3.0",
          coeffs=("pair_coeff * *",), newton="on", extra=()):
    """Create a periodic system of atoms at positions x (box units) and run 0."""
    types = [1] * len(x) if types is None else types
    zlo, zhi = (-0.5, 0.5) if dim == 2 else (0.0, box[2])
    cmds = [
        "units lj",
        f"dimension {dim}",
        "atom_style atomic",
        "atom_modify map array",
        f"newton {newton}",
        "boundary p p p",
        f"region box block 0 {float(box[0])!r} 0 {float(box[1])!r} {float(zlo)!r} {float(zhi)!r}",
        f"create_box {ntypes} box",
    ]
    cmds += [
        f"create_atoms {t} single {float(p[0])!r} {float(p[1])!r} "
        f"{float(p[2] if dim == 3 else 0.0)!r} units box"
        for t, p in zip(types, x)
    ]
    cmds += ["mass * 1.0", pair, *coeffs, "neighbor 0.3 bin", *extra, "run 0 post no"]
    lmp.commands_list(cmds)
    assert lmp.get_natoms() == len(x)


def total_pe(lmp):
    return lmp.extract_compute("thermo_pe", STYLE_GLOBAL, TYPE_SCALAR)


def gather(lmp, name):
    n = lmp.get_natoms()
    return np.array(lmp.gather_atoms(name, 1, 3)[: 3 * n]).reshape(n, 3)


def scatter_x(lmp, x):
    flat = np.ascontiguousarray(x, dtype=float).ravel()
    lmp.scatter_atoms("x", 1, 3, (ctypes.c_double * len(flat))(*flat))


def random_config(rng, n, box, dim):
    """n random atoms, with one exactly coincident pair (0,1) and one pair (2,3) at r = 1e-12."""
    x = np.zeros((n, 3))
    x[:, :dim] = rng.uniform(0.0, 1.0, (n, dim)) * np.asarray(box[:dim])
    x[1] = x[0]
    x[3] = x[2]
    x[3, 0] += 1e-12
    return x


# ---------------------------------------------------------------------------
# 1. two-atom energies against the formula


R_VALUES = [0.0, 1e-12, 0.3, 1.0, 1.5, 2.5, 3.0 - 1e-6, 3.0 - 1e-9, 3.0, 3.0 + 1e-9, 3.2, 5.0]


@pytest.mark.parametrize("dim", [2, 3])
def test_two_atom_energy_and_force(make_lammps, dim):
    """E and F of one pair at r from 0 (coincident) to beyond h, along an oblique direction."""
    h = 3.0
    direction = np.array([0.6, 0.8, 0.0]) if dim == 2 else np.array([2.0, 3.0, 6.0]) / 7.0
    for r in R_VALUES:
        lmp = make_lammps()
        x = np.array([[10.0, 10.0, 10.0 if dim == 3 else 0.0], [0.0, 0.0, 0.0]])
        x[1] = x[0] + r * direction
        if r == 3.0:  # exactly h: put the pair along x so that rsq == 9 exactly
            x[1] = x[0] + np.array([3.0, 0.0, 0.0])
        build(lmp, dim, (20.0, 20.0, 20.0), x)
        xl = gather(lmp, "x")
        d = xl[0] - xl[1]
        r_actual = math.sqrt(float(d @ d))
        e = total_pe(lmp)
        f = gather(lmp, "f")
        e_ref = float(phi_ref(r_actual, h, dim))
        f_ref = float(fpair_ref(r_actual, h, dim)) * d
        if r_actual < h:
            assert e > 0.0, (r, e)
            # 1 - r/h loses digits as r -> h: allow for it
            rel = 1e-12 + 2e-15 / (1.0 - r_actual / h)
            assert e == pytest.approx(e_ref, rel=rel, abs=0.0), (r, e, e_ref)
        else:
            assert e == 0.0, (r, e)
            assert np.all(f == 0.0), (r, f)
        assert np.allclose(f[0], f_ref, rtol=1e-12, atol=1e-15), (r, f, f_ref)
        assert np.array_equal(f[1], -f[0]), (r, f)
        assert np.all(np.isfinite(f))
    # the coincident pair has the kernel's peak energy C_d
    lmp = make_lammps()
    build(lmp, dim, (20.0, 20.0, 20.0), np.array([[5.0, 5.0, 5.0 * (dim == 3)]] * 2))
    assert total_pe(lmp) == pytest.approx(norm_const(h, dim), rel=1e-15)
    if dim == 2:
        assert total_pe(lmp) == pytest.approx(5.0 / (9.0 * math.pi), rel=1e-15)  # 0.177 of the paper


@pytest.mark.parametrize("dim", [2, 3])
def test_scale_and_per_pair_range(make_lammps, dim):
    """pair_coeff I J scale h_IJ: like pairs, an explicit unlike pair, and the global h as default."""
    # type 1: scale 0.7, h 2.5; type 2: scale 1.3, global h 3.0; 1-2 explicit: scale 0.4, h 2.0
    coeffs = ("pair_coeff 1 1 0.7 2.5", "pair_coeff 2 2 1.3", "pair_coeff 1 2 0.4 2.0")
    params = {(1, 1): (0.7, 2.5), (2, 2): (1.3, 3.0), (1, 2): (0.4, 2.0)}
    z = 5.0 if dim == 3 else 0.0
    # three isolated pairs, 1-1 at r=1.1, 2-2 at r=2.7, 1-2 at r=1.9, plus a 1-2 pair at r=2.2 > h_12
    x = np.array([
        [2.0, 2.0, z], [3.1, 2.0, z],
        [2.0, 9.0, z], [2.0, 11.7, z],
        [12.0, 2.0, z], [12.0, 3.9, z],
        [12.0, 10.0, z], [14.2, 10.0, z],
    ])
    types = [1, 1, 2, 2, 1, 2, 1, 2]
    lmp = make_lammps()
    build(lmp, dim, (20.0, 20.0, 20.0), x, types, ntypes=2, coeffs=coeffs,
          extra=("compute pea all pe/atom",))
    lmp.command("run 0 post no")
    pea = np.array(lmp.numpy.extract_compute("pea", STYLE_ATOM, TYPE_VECTOR)[:8])
    ids = np.array(lmp.numpy.extract_atom("id")[:8])
    pea = pea[np.argsort(ids)]
    for a, b in [(0, 1), (2, 3), (4, 5), (6, 7)]:
        scale, h = params[tuple(sorted((types[a], types[b])))]
        r = float(np.linalg.norm(x[a] - x[b]))
        expected = float(phi_ref(r, h, dim, scale))
        assert pea[a] + pea[b] == pytest.approx(expected, rel=1e-12, abs=1e-300), (a, b)
    assert pea[6] + pea[7] == 0.0  # r = 2.2 is beyond h_12 = 2.0 though below h_22
    e_ref, f_ref, _ = reference_system(x, types, (20.0, 20.0, 20.0), dim, params)
    assert total_pe(lmp) == pytest.approx(e_ref, rel=1e-12)
    assert np.allclose(gather(lmp, "f"), f_ref, rtol=1e-11, atol=1e-14)


@pytest.mark.parametrize("rule", ["default", "geometric", "arithmetic", "sixthpower"])
def test_mixing_unlike_types(make_lammps, rule):
    """Unset unlike pairs are mixed like LJ epsilon (scale) and sigma (h); default geometric."""
    s1, h1, s2, h2 = 0.6, 2.0, 1.5, 3.5
    mix = "geometric" if rule == "default" else rule
    scale12, h12 = mix_params(s1, h1, s2, h2, mix)
    coeffs = [f"pair_coeff 1 1 {s1} {h1}", f"pair_coeff 2 2 {s2} {h2}"]
    if rule != "default":
        coeffs.append(f"pair_modify mix {rule}")
    # a 1-2 pair inside h12, another just outside h12 (but inside h2), far from each other
    r_in, r_out = 0.8 * h12, h12 + 0.05
    x = np.array([[3.0, 3.0, 0.0], [3.0 + r_in, 3.0, 0.0], [3.0, 15.0, 0.0], [3.0 + r_out, 15.0, 0.0]])
    lmp = make_lammps()
    build(lmp, 2, (30.0, 30.0, 1.0), x, [1, 2, 1, 2], ntypes=2, pair="pair_style lucy 3.0",
          coeffs=coeffs)
    expected = float(phi_ref(r_in, h12, 2, scale12))
    assert expected > 0
    assert total_pe(lmp) == pytest.approx(expected, rel=1e-12)
    f = gather(lmp, "f")
    assert f[0, 0] == pytest.approx(-float(fpair_ref(r_in, h12, 2, scale12)) * r_in, rel=1e-12)
    assert np.all(f[2:] == 0.0)  # the pair at h12 + 0.05 does not interact


def test_pair_style_again_resets_ranges(make_lammps):
    """Re-issuing pair_style lucy h resets every h_IJ to the new h (as pair lj/cut does)."""
    x = np.array([[5.0, 5.0, 0.0], [7.5, 5.0, 0.0]])
    lmp = make_lammps()
    build(lmp, 2, (20.0, 20.0, 1.0), x, coeffs=("pair_coeff 1 1 0.5 2.0",))
    assert total_pe(lmp) == 0.0  # r = 2.5 > h_11 = 2.0
    lmp.commands_list(["pair_style lucy 3.0", "run 0 post no"])
    assert total_pe(lmp) == pytest.approx(float(phi_ref(2.5, 3.0, 2, 0.5)), rel=1e-13)


def test_fix_adapt_ramps_scale(make_lammps):
    """extract("scale") lets fix adapt change the kernel's strength (energy and force scale)."""
    x = np.array([[5.0, 5.0, 0.0], [6.2, 5.0, 0.0]])
    lmp = make_lammps()
    build(lmp, 2, (20.0, 20.0, 1.0), x, coeffs=("pair_coeff 1 1 0.8",))
    e_full = total_pe(lmp)
    assert e_full == pytest.approx(float(phi_ref(1.2, 3.0, 2, 0.8)), rel=1e-13)
    lmp.commands_list([
        "variable s equal 0.2",
        "fix ad all adapt 1 pair lucy scale 1 1 v_s reset yes",
        "run 0 post no",
    ])
    assert total_pe(lmp) == pytest.approx(float(phi_ref(1.2, 3.0, 2, 0.2)), rel=1e-13)
    assert gather(lmp, "f")[0, 0] == pytest.approx(-float(fpair_ref(1.2, 3.0, 2, 0.2)) * 1.2,
                                                   rel=1e-12)


# ---------------------------------------------------------------------------
# 2. forces against finite differences of the energy


FD_CASES = {
    # name: dim, n atoms, box, types, coefficient lines, reference params
    "2d": (2, 200, (10.0, 10.0, 1.0), None, ("pair_coeff * *",), {(1, 1): (1.0, 3.0)}),
    "3d": (3, 200, (8.0, 8.0, 8.0), None, ("pair_coeff * *",), {(1, 1): (1.0, 3.0)}),
    # the forces of a step without energy or virial: the 3d one-type kernel's
    "3d-kernel": (3, 200, (8.0, 8.0, 8.0), None, ("pair_coeff * *",), {(1, 1): (1.0, 3.0)}),
    "2d-two-types": (2, 200, (10.0, 10.0, 1.0), "alternate",
                     ("pair_coeff 1 1 0.5 2.0", "pair_coeff 2 2 2.0 3.0"),
                     {(1, 1): (0.5, 2.0), (2, 2): (2.0, 3.0), (1, 2): (1.0, math.sqrt(6.0))}),
}


def kernel_step_forces(lmp, tmp_path):
    """The forces of a step that needs no energy or virial (the one-type kernels' step), by
    atom ID: no integrator, so the atoms stay put; of `run 2`, step 1 prints no thermo."""
    dump = tmp_path / "kernel.dump"
    lmp.commands_list([f"dump kernel all custom 1 {dump} id fx fy fz",
                       "dump_modify kernel sort id format float %.17g", "thermo 100",
                       "run 2 post no", "undump kernel"])
    n = lmp.get_natoms()
    lines = dump.read_text().splitlines()
    frames = {int(lines[k + 1]): np.loadtxt(lines[k + 9:k + 9 + n])[:, 1:]
              for k, line in enumerate(lines) if line.startswith("ITEM: TIMESTEP")}
    return frames[min(frames) + 1]


@pytest.mark.parametrize("case", list(FD_CASES))
def test_forces_match_finite_differences(make_lammps, tmp_path, case):
    """F = -grad E by central differences on a dense random periodic configuration.

    Step 1e-4: truncation error ~ step^2 E''' ~ 1e-8 and round-off ~ 1e-16 |E| / step ~ 1e-10
    (|E| ~ 300) against forces of order 1; 1e-3 and 1e-5 are about 10x worse here.
    """
    dim, n, box, types, coeffs, params = FD_CASES[case]
    rng = np.random.default_rng(20240611)
    x = random_config(rng, n, box, dim)
    ntypes = 1
    if types == "alternate":
        types = [1 + (i % 2) for i in range(n)]
        types[3] = types[2]
        ntypes = 2
    lmp = make_lammps()
    build(lmp, dim, box, x, types, ntypes=ntypes, coeffs=coeffs)
    f = kernel_step_forces(lmp, tmp_path) if case.endswith("-kernel") else gather(lmp, "f")
    x0 = gather(lmp, "x")
    assert np.all(np.isfinite(f))
    # the coincident pair feels no force from each other; the system is otherwise exact in LAMMPS
    e_ref, f_ref, _ = reference_system(x0, types or [1] * n, box, dim, params)
    assert total_pe(lmp) == pytest.approx(e_ref, rel=1e-12)
    assert np.abs(f - f_ref).max() / np.abs(f).max() < 1e-11

    step = 1e-4
    f_fd = np.zeros_like(f)
    for i in range(n):
        for k in range(dim):
            xs = x0.copy()
            xs[i, k] += step
            scatter_x(lmp, xs)
            lmp.command("run 0 post no")
            e_plus = total_pe(lmp)
            xs[i, k] -= 2 * step
            scatter_x(lmp, xs)
            lmp.command("run 0 post no")
            e_minus = total_pe(lmp)
            f_fd[i, k] = -(e_plus - e_minus) / (2 * step)
    rel_err = np.abs(f - f_fd).max() / np.abs(f).max()
    print(f"\n[fd] {case}: max|F - F_fd| / max|F| = {rel_err:.3e} (max|F| = {np.abs(f).max():.3f})")
    assert rel_err < 1e-6


# ---------------------------------------------------------------------------
# 3. virial, per-atom energy and single()


@pytest.mark.parametrize("newton", ["on", "off"])
@pytest.mark.parametrize("dim", [2, 3])
def test_virial_and_per_atom_sums(make_lammps, dim, newton):
    """Global virial == sum of per-atom virials == brute force; pe == sum of pe/atom."""
    box = (10.0, 10.0, 1.0) if dim == 2 else (7.0, 7.0, 7.0)
    n = 200 if dim == 2 else 150
    rng = np.random.default_rng(7 + dim)
    x = random_config(rng, n, box, dim)
    lmp = make_lammps()
    build(lmp, dim, box, x, newton=newton, extra=(
        "compute pvir all pressure NULL virial",
        "compute satom all stress/atom NULL virial",
        "compute peatom all pe/atom",
    ))
    lmp.command("run 0 post no")
    volume = box[0] * box[1] * (box[2] if dim == 3 else 1.0)
    p_vec = np.array(lmp.numpy.extract_compute("pvir", STYLE_GLOBAL, TYPE_VECTOR)[:6])
    p_scalar = lmp.extract_compute("pvir", STYLE_GLOBAL, TYPE_SCALAR)
    satom = np.array(lmp.numpy.extract_compute("satom", STYLE_ATOM, TYPE_ARRAY)[:n])
    peatom = np.array(lmp.numpy.extract_compute("peatom", STYLE_ATOM, TYPE_VECTOR)[:n])
    # stress/atom holds -(per-atom virial) in pressure*volume units; pressure = virial / V
    w_global = p_vec * volume
    w_atoms = -satom.sum(axis=0)
    comps = [0, 1, 3] if dim == 2 else list(range(6))
    scale = np.abs(w_global[comps]).max()
    assert np.abs(w_global[comps] - w_atoms[comps]).max() / scale < 1e-12
    assert p_scalar == pytest.approx(-satom[:, :dim].sum() / (dim * volume), rel=1e-12)
    _, _, w_ref = reference_system(gather(lmp, "x"), [1] * n, box, dim, {(1, 1): (1.0, 3.0)})
    assert np.abs(w_global[comps] - w_ref[comps]).max() / scale < 1e-11
    assert total_pe(lmp) == pytest.approx(peatom.sum(), rel=1e-13)


@pytest.mark.parametrize("newton", ["on", "off"])
def test_one_type_tally_equals_general_tally(make_lammps, newton):
    """The one-type 2d path tallies energy and virial inline (tally_2d): per atom and in
    total the same numbers as Pair::ev_tally, which two types with equal coefficients use."""
    box, n = (10.0, 10.0, 1.0), 200
    x = random_config(np.random.default_rng(17), n, box, 2)
    computes = ("compute satom all stress/atom NULL virial", "compute peatom all pe/atom",
                "compute pvir all pressure NULL virial")
    results = []
    for types, ntypes in (([1] * n, 1), ([1 + k % 2 for k in range(n)], 2)):
        lmp = make_lammps()
        build(lmp, 2, box, x, types=types, ntypes=ntypes, newton=newton, extra=computes)
        lmp.command("run 0 post no")
        results.append((
            np.array(lmp.numpy.extract_compute("satom", STYLE_ATOM, TYPE_ARRAY)[:n]),
            np.array(lmp.numpy.extract_compute("peatom", STYLE_ATOM, TYPE_VECTOR)[:n]),
            np.array(lmp.numpy.extract_compute("pvir", STYLE_GLOBAL, TYPE_VECTOR)[:6]),
            total_pe(lmp)))
    (s1, e1, p1, pe1), (s2, e2, p2, pe2) = results
    assert np.abs(s1 - s2).max() <= 1e-13 * np.abs(s2).max()
    assert np.abs(e1 - e2).max() <= 1e-13 * np.abs(e2).max()
    assert np.abs(p1 - p2).max() <= 1e-13 * np.abs(p2).max()
    assert pe1 == pytest.approx(pe2, rel=1e-13)


def test_single_agrees_with_compute(make_lammps, tmp_path):
    """compute pair/local and pair_write (both via single()) against compute() and the formula."""
    dim, box, n = 2, (10.0, 10.0, 1.0), 200
    x = random_config(np.random.default_rng(99), n, box, dim)
    lmp = make_lammps()
    build(lmp, dim, box, x, extra=("compute pl all pair/local dist eng force fx fy fz",))
    lmp.command("run 0 post no")
    npairs = lmp.extract_compute("pl", STYLE_LOCAL, 4)  # LMP_SIZE_ROWS
    assert npairs > 1000
    pl = np.array(lmp.numpy.extract_compute("pl", STYLE_LOCAL, TYPE_ARRAY)[:npairs])
    dist, eng, force, fvec = pl[:, 0], pl[:, 1], pl[:, 2], pl[:, 3:6]
    assert dist.min() == 0.0  # the coincident pair is there
    assert np.all(dist < 3.0)
    # absolute tolerance: 1 - r/h loses relative digits for pairs right at the cutoff
    assert np.allclose(eng, phi_ref(dist, 3.0, dim), rtol=1e-12, atol=1e-16)
    assert np.allclose(force, fpair_ref(dist, 3.0, dim) * dist, rtol=1e-12, atol=1e-16)
    assert np.allclose(np.linalg.norm(fvec, axis=1), force, rtol=1e-12, atol=1e-16)
    # single()'s energies add up to compute()'s total
    assert eng.sum() == pytest.approx(total_pe(lmp), rel=1e-12)

    # pair_write tabulates single(): index, r, e, f = -dphi/dr (it wants inner > 0)
    table = tmp_path / "lucy.table"
    lmp.command(f"pair_write 1 1 301 r 1e-9 3.0 {table} LUCY")
    rows = np.array([[float(v) for v in line.split()] for line in table.read_text().splitlines()
                     if len(line.split()) == 4 and line.split()[0].isdigit()])
    assert len(rows) == 301
    r, e, f = rows[:, 1], rows[:, 2], rows[:, 3]
    inside = r < 3.0
    assert np.allclose(e[inside], phi_ref(r[inside], 3.0, dim), rtol=1e-9, atol=1e-14)
    assert np.allclose(f[inside], fpair_ref(r[inside], 3.0, dim) * r[inside], rtol=1e-9, atol=1e-14)
    assert e[0] == pytest.approx(5.0 / (9.0 * math.pi), rel=1e-9)
    assert 0.0 < f[0] < 1e-9 and e[-1] == 0.0 and f[-1] == 0.0


def test_newton_on_off_same_forces(make_lammps):
    """newton on (half list, reverse comm, fdotr virial) == newton off (ev_tally) to 1e-12."""
    dim, box, n = 2, (10.0, 10.0, 1.0), 200
    x = random_config(np.random.default_rng(5), n, box, dim)
    types = [1 + (i % 2) for i in range(n)]
    coeffs = ("pair_coeff 1 1 0.5 2.0", "pair_coeff 2 2 2.0 3.0")
    results = {}
    for newton in ("on", "off"):
        lmp = make_lammps()
        build(lmp, dim, box, x, types, ntypes=2, newton=newton, coeffs=coeffs,
              extra=("compute pvir all pressure NULL virial",))
        lmp.command("run 0 post no")
        results[newton] = (
            gather(lmp, "f"),
            total_pe(lmp),
            np.array(lmp.numpy.extract_compute("pvir", STYLE_GLOBAL, TYPE_VECTOR)[:6]),
        )
    f_on, e_on, p_on = results["on"]
    f_off, e_off, p_off = results["off"]
    assert np.abs(f_on - f_off).max() / np.abs(f_on).max() < 1e-12
    assert e_on == pytest.approx(e_off, rel=1e-12)
    assert np.abs(p_on - p_off).max() / np.abs(p_on).max() < 1e-12


@pytest.mark.parametrize("newton", ["on", "off"])
def test_fast_path_forces_equal_general_path(make_lammps, tmp_path, newton):
    """Steps without energy or virial take the vectorised one-type 2d path: same forces.

    No integrator, so the atoms stay put: step 1 (no thermo output, so no energy
    or virial: the fast path) and step 2 (thermo: the general path) see the
    same configuration; a dump of every step records both.
    """
    dim, box, n = 2, (10.0, 10.0, 1.0), 200
    x = random_config(np.random.default_rng(8), n, box, dim)
    lmp = make_lammps()
    build(lmp, dim, box, x, newton=newton)
    dump = tmp_path / "forces.dump"
    lmp.commands_list([f"dump forces all custom 1 {dump} id fx fy",
                       "dump_modify forces sort id format float %.17g",
                       "thermo 100", "run 2 post no"])
    frames = {}
    lines = dump.read_text().splitlines()
    for k, line in enumerate(lines):
        if line.startswith("ITEM: TIMESTEP"):
            step = int(lines[k + 1])
            frames[step] = np.loadtxt(lines[k + 9:k + 9 + n])[:, 1:]
    fast, general = frames[1], frames[2]
    assert np.abs(general).max() > 0
    assert np.abs(fast - general).max() / np.abs(general).max() < 1e-13


def cpu_flags():
    """The x86 feature flags of this CPU (empty elsewhere)."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("flags"):
                return set(line.split(":", 1)[1].split())
    except OSError:
        pass
    return set()


def kernel_that_runs(requested, flags):
    """The kernel pair lucy picks for LUCY_SIMD = requested on a CPU with these flags."""
    if requested == "avx512" and {"avx512f", "avx512vl"} <= flags:
        return "avx512"
    if requested in ("avx512", "avx2") and {"avx2", "fma"} <= flags:
        return "avx2"
    return "generic"


@pytest.mark.parametrize("neigh", ["", " neigh cluster"])
@pytest.mark.parametrize("newton", ["on", "off"])
@pytest.mark.parametrize("kernel", ["avx512", "avx2", "generic"])
def test_every_kernel_matches_general_path(monkeypatch, tmp_path, kernel, newton, neigh):
    """Each SIMD form of the one-type 2d path (LUCY_SIMD picks it) gives the general
    path's forces, with and without newton_pair, on 2 ranks (ghost neighbours).  With neigh
    cluster, where LUCY_SIMD allows AVX2 and the CPU has it, the form is the cluster kernel
    (`avx2-cluster`), which runs the step with energy and virial too and gives it the same
    forces to the bit (test_neigh_own.py compares them with the general path); elsewhere
    neigh cluster runs the list kernel LUCY_SIMD picks."""
    monkeypatch.setenv("LUCY_SIMD", kernel)
    deck = random_2d_deck(newton, "block 0 12 0 9 -0.5 0.5",
                          f"lucy 3.0{neigh}") + f"""
dump forces all custom 1 {tmp_path}/forces.dump id fx fy
dump_modify forces sort id format float %.17g
thermo 2
run 2 post no
"""
    code, out = run_lmp([], deck, np=2, cwd=tmp_path)
    assert code == 0, out
    runs = kernel_that_runs(kernel, cpu_flags())
    expected = "avx2-cluster" if neigh and runs in ("avx512", "avx2") else runs
    assert f"pair lucy: 2d one-type kernel {expected}\n" in out
    lines = (tmp_path / "forces.dump").read_text().splitlines()
    frames = {int(lines[k + 1]): np.loadtxt(lines[k + 9:k + 309])[:, 1:]
              for k, line in enumerate(lines) if line.startswith("ITEM: TIMESTEP")}
    fast, general = frames[1], frames[2]  # step 2 prints thermo: energy and virial
    assert np.abs(general).max() > 0
    deviation = np.abs(fast - general).max() / np.abs(general).max()
    print(f"\n[{expected}] LUCY_SIMD={kernel}, newton {newton}: {deviation:.1e}")
    assert deviation < 1e-13
    if expected == "avx2-cluster":
        assert np.array_equal(fast, general)


def random_3d_deck(newton, pair_style, ntypes=1):
    """The head of a 3d deck: a periodic box of 8 x 7 x 7.5 with 300 atoms of type 1 at random
    (ntypes declared: with 2 the style takes its general path), `pair_style` for all pairs and
    a skin of 0.7."""
    return f"""{INCLUDE_PLUGIN}
units lj
dimension 3
atom_style atomic
newton {newton}
boundary p p p
region box block 0 8 0 7 0 7.5
create_box {ntypes} box
create_atoms 1 random 300 58213 NULL
mass * 1.0
pair_style {pair_style}
pair_coeff * *
neighbor 0.7 bin
"""


def force_frames(path, n):
    lines = path.read_text().splitlines()
    return {int(lines[k + 1]): np.loadtxt(lines[k + 9:k + 9 + n])[:, 1:]
            for k, line in enumerate(lines) if line.startswith("ITEM: TIMESTEP")}


@pytest.mark.parametrize("neigh", ["", " neigh own", " neigh cluster"])
@pytest.mark.parametrize("newton", ["on", "off"])
@pytest.mark.parametrize("kernel", ["avx512", "avx2", "generic"])
def test_every_3d_kernel_matches_general_path(monkeypatch, tmp_path, kernel, newton, neigh):
    """3d, one atom type, 2 ranks: the forces of the step without energy (the 3d list kernel
    LUCY_SIMD picks, on LAMMPS's or the own list) and of the step with energy and virial
    (its ev form) equal the general path's (the same atoms with two atom types declared)
    within 1e-13, newton_pair on and off.  In 3d neigh cluster is neigh own."""
    dump = "\ndump forces all custom 1 {} id fx fy fz\n" \
           "dump_modify forces sort id format float %.17g\nthermo 2\nrun 2 post no\n"
    code, out = run_lmp([], random_3d_deck(newton, "lucy 3.0", ntypes=2)
                        + dump.format(tmp_path / "general.dump"), np=2, cwd=tmp_path)
    assert code == 0, out
    assert "one-type kernel" not in out
    general = force_frames(tmp_path / "general.dump", 300)[1]
    monkeypatch.setenv("LUCY_SIMD", kernel)
    code, out = run_lmp([], random_3d_deck(newton, f"lucy 3.0{neigh}")
                        + dump.format(tmp_path / "kernel.dump"), np=2, cwd=tmp_path)
    assert code == 0, out
    expected = kernel_that_runs(kernel, cpu_flags())
    assert f"pair lucy: 3d one-type kernel {expected}\n" in out
    frames = force_frames(tmp_path / "kernel.dump", 300)
    assert np.abs(general).max() > 0
    # step 1: no energy (the kernel); step 2 prints thermo (the kernel's ev form)
    deviations = [np.abs(frames[step] - general).max() / np.abs(general).max() for step in (1, 2)]
    print(f"\n[3d {expected}{neigh}] LUCY_SIMD={kernel}, newton {newton}: kernel "
          f"{deviations[0]:.1e}, ev form {deviations[1]:.1e}")
    assert max(deviations) < 1e-13


EV_3D_TAIL = """velocity all create 1.0 4928459 loop geom
compute pe all pe/atom
compute st all stress/atom NULL virial
compute ke all ke/atom
compute flux all heat/flux ke pe st
compute pv all pressure NULL virial
thermo_style custom step pe press {virial} {flux}
thermo_modify format float %.17g
thermo 1
dump tally all custom 1 {dump} id c_pe {stress}
dump_modify tally sort id format float %.17g
run 2 post no
"""


def ev_3d_run(tmp_path, name, deck, nprocs):
    """Thermo (pe, press, the pressure's virial, heat/flux) of steps 0 to 2 and the per-atom
    energies and stresses of each step, of a random_3d_deck with EV_3D_TAIL."""
    dump = tmp_path / f"{name}.dump"
    tail = EV_3D_TAIL.format(virial=" ".join(f"c_pv[{k}]" for k in range(1, 7)),
                             flux=" ".join(f"c_flux[{k}]" for k in range(1, 7)), dump=dump,
                             stress=" ".join(f"c_st[{k}]" for k in range(1, 7)))
    code, out = run_lmp([], deck + tail, np=nprocs, cwd=tmp_path)
    assert code == 0, out
    thermo = np.array(parse_thermo(out)[-1][1])
    return out, thermo, force_frames(dump, 300)


@pytest.mark.parametrize("nprocs", [1, 2])
@pytest.mark.parametrize("neigh", ["", " neigh own"])
@pytest.mark.parametrize("newton", ["on", "off"])
@pytest.mark.parametrize("kernel", ["avx2", "generic"])
def test_3d_ev_form_matches_general_tally(monkeypatch, tmp_path, kernel, newton, neigh, nprocs):
    """3d, one atom type: the steps with energy and virial (the ev form of the list kernel)
    give the energy, pressure, pressure virial, heat/flux, pe/atom and stress/atom of the
    general path (two atom types declared, Pair::ev_tally per pair) within 1e-12 of each
    quantity's largest magnitude, newton_pair on and off, on 1 and 2 ranks."""
    _, general, general_atoms = ev_3d_run(
        tmp_path, "general", random_3d_deck(newton, "lucy 3.0", ntypes=2), nprocs)
    monkeypatch.setenv("LUCY_SIMD", kernel)
    out, fast, fast_atoms = ev_3d_run(tmp_path, "kernel",
                                      random_3d_deck(newton, f"lucy 3.0{neigh}"), nprocs)
    expected = kernel_that_runs(kernel, cpu_flags())
    assert f"pair lucy: 3d one-type kernel {expected}\n" in out
    assert general.shape == fast.shape == (3, 15)
    assert np.array_equal(general[:, 0], fast[:, 0])
    # columns: pe, press, the virial's 6 components, the flux's 6
    deviations = []
    for columns in ([1], [2], list(range(3, 9)), list(range(9, 15))):
        scale = np.abs(general[:, columns]).max()
        assert scale > 0
        deviations.append(np.abs(fast[:, columns] - general[:, columns]).max() / scale)
    for step in (0, 1, 2):
        for columns in ([0], list(range(1, 7))):    # pe/atom, stress/atom
            ref = general_atoms[step][:, columns]
            assert np.abs(ref).max() > 0
            deviations.append(np.abs(fast_atoms[step][:, columns] - ref).max()
                              / np.abs(ref).max())
    print(f"\n[3d ev {expected}{neigh}] newton {newton}, {nprocs} rank(s): largest relative "
          f"deviation {max(deviations):.1e}")
    assert max(deviations) < 1e-12


def test_unknown_kernel_name_is_an_error(monkeypatch):
    monkeypatch.setenv("LUCY_SIMD", "sse9")
    code, out = run_lmp([], fluid_deck(0.07, 6, 1, 1))
    assert code != 0
    assert "ERROR: pair_style lucy: environment variable LUCY_SIMD = 'sse9' is not one of " \
        "avx512, avx2, generic" in out


# ---------------------------------------------------------------------------
# 4. MPI: 1 rank vs 2 ranks


def fluid_deck(temperature, n_side, steps, thermo_every, extra_atoms="", extra="", seed=4928459,
               dim=2, pair_style="lucy 3.0"):
    """Lucy fluid on a square (2d) or simple cubic (3d) lattice (density 1), h = 3 (or as
    pair_style says), dt = 0.01, NVE."""
    lattice, zrange = ("sq", "-0.5 0.5") if dim == 2 else ("sc", f"0 {n_side}")
    return f"""{INCLUDE_PLUGIN}
units lj
dimension {dim}
atom_style atomic
boundary p p p
lattice {lattice} 1.0
region box block 0 {n_side} 0 {n_side} {zrange}
create_box 1 box
create_atoms 1 box
{extra_atoms}
mass 1 1.0
pair_style {pair_style}
pair_coeff * *
velocity all create {temperature} {seed} loop geom dist gaussian
neighbor 0.3 bin
neigh_modify every 1 delay 0 check yes
timestep 0.01
fix nve all nve
{extra}
thermo {thermo_every}
thermo_style custom step temp pe ke etotal press pxx pyy pxy
thermo_modify norm no format float %20.15g
run {steps}
"""


def test_one_vs_two_mpi_ranks():
    """Same thermo for 100 steps on 1 and 2 ranks (displaced lattice + a coincident pair)."""
    deck = fluid_deck(
        0.54, 20, 100, 10,
        extra_atoms="create_atoms 1 single 5.0 5.0 0.0\ndisplace_atoms all random 0.2 0.2 0.0 8723",
    )
    results = {}
    for np_ in (1, 2):
        rc, out = run_lmp([], deck, np=np_, timeout=120)
        assert rc == 0, out
        assert f"{np_} by 1 by 1 MPI processor grid" in out or f"1 by {np_} by 1 MPI" in out, out
        header, rows = parse_thermo(out)[-1]
        assert len(rows) == 11
        results[np_] = np.array(rows)
    a, b = results[1], results[2]
    assert np.array_equal(a[:, 0], b[:, 0])
    # relative to each column's scale (pxy passes through zero)
    rel = np.abs(a - b) / np.abs(a).max(axis=0)
    worst = rel[:, 1:].max()
    print(f"\n[mpi] 1 vs 2 ranks, 100 steps: max relative difference of thermo columns = {worst:.3e}")
    assert worst < 1e-9
    assert a[-1, 3] > 0.1 * a[0, 3]  # it really moved


@pytest.mark.parametrize("neigh", ["", " neigh own", " neigh cluster"])
def test_one_vs_two_mpi_ranks_3d(neigh):
    """3d, one type (its list kernel, the ev form on the thermo steps): the same thermo for 100
    steps on 1 and 2 ranks (a displaced 8^3 lattice + a coincident pair, h = 2.2)."""
    deck = fluid_deck(
        0.54, 8, 100, 10, dim=3, pair_style=f"lucy 2.2{neigh}",
        extra_atoms="create_atoms 1 single 3.0 3.0 3.0\n"
                    "displace_atoms all random 0.2 0.2 0.2 8723",
    )
    results = {}
    for np_ in (1, 2):
        rc, out = run_lmp([], deck, np=np_, timeout=120)
        assert rc == 0, out
        grid = re.search(r"(\d+) by (\d+) by (\d+) MPI processor grid", out)
        assert grid and np.prod([int(g) for g in grid.groups()]) == np_, out
        assert "pair lucy: 3d one-type kernel " in out
        header, rows = parse_thermo(out)[-1]
        assert len(rows) == 11
        results[np_] = np.array(rows)
    a, b = results[1], results[2]
    assert np.array_equal(a[:, 0], b[:, 0])
    rel = np.abs(a - b) / np.abs(a).max(axis=0)
    worst = rel[:, 1:].max()
    print(f"\n[mpi 3d{neigh}] 1 vs 2 ranks, 100 steps: max relative difference of thermo "
          f"columns = {worst:.3e}")
    assert worst < 1e-9
    assert a[-1, 3] > 0.1 * a[0, 3]  # it really moved


# ---------------------------------------------------------------------------
# 5. NVE energy conservation


# Measured on this machine (LAMMPS 29Sep2021, 1296 atoms, 1e5 steps, seed 4928459):
# max_t |E(t) - E(0)| / |E(0)| = 3.1e-7 at T = 0.07 and 1.5e-6 at T = 0.54 (end-point drift
# 2.6e-7 and 1.0e-6).  Bounds: about 5x the measured value, to absorb the chaotic
# divergence of trajectories between machines/builds, while still catching an O(dt) error
# (a wrong force or a discontinuity at r = h gives drifts of 1e-4 or more over 1e5 steps).
NVE_BOUNDS = {0.07: 1.5e-6, 0.54: 7.5e-6}


@pytest.mark.slow
@pytest.mark.parametrize("temperature", [0.07, 0.54])
def test_nve_energy_conservation(temperature):
    rc, out = run_lmp([], fluid_deck(temperature, 36, 100000, 1000), timeout=300)
    assert rc == 0, out
    header, rows = parse_thermo(out)[-1]
    data = np.array(rows)
    assert len(data) == 101 and int(data[-1, 0]) == 100000
    etot = data[:, header.index("TotEng")]
    temp = data[:, header.index("Temp")]
    e0 = etot[0]
    drift_end = (etot[-1] - e0) / abs(e0)
    drift_max = np.abs(etot - e0).max() / abs(e0)
    print(f"\n[nve] T={temperature}: 1296 atoms, 1e5 steps: E0 = {e0:.6f}, "
          f"(E_end - E0)/|E0| = {drift_end:.3e}, max|E - E0|/|E0| = {drift_max:.3e}, "
          f"final T = {temp[-1]:.4f}")
    assert drift_max < NVE_BOUNDS[temperature]
    # the fluid is really at about the temperature it was started at (equipartition halves it
    # from a lattice start only for a harmonic solid; the soft fluid stays within a factor 2)
    assert 0.3 * temperature < temp[-1] < 1.5 * temperature


# The same in 3d, where the 3d one-type kernel runs every step, its ev form on the thermo
# steps (LAMMPS 29Sep2021, 10^3 atoms on the simple cubic lattice, h = 2.2, 2e4 steps, seed
# 4928459): max_t |E(t) - E(0)| / |E(0)| = 4.2e-7 at T = 0.07 and 2.1e-6 at T = 0.54 (4.3e-7
# and 2.2e-6 with the scalar loop on the thermo steps).  Bounds: about 5x.
NVE_BOUNDS_3D = {0.07: 2e-6, 0.54: 1.1e-5}


@pytest.mark.slow
@pytest.mark.parametrize("temperature", [0.07, 0.54])
def test_nve_energy_conservation_3d(temperature):
    rc, out = run_lmp([], fluid_deck(temperature, 10, 20000, 200, dim=3,
                                     pair_style="lucy 2.2"), timeout=600)
    assert rc == 0, out
    assert "pair lucy: 3d one-type kernel " in out
    header, rows = parse_thermo(out)[-1]
    data = np.array(rows)
    assert len(data) == 101 and int(data[-1, 0]) == 20000
    etot = data[:, header.index("TotEng")]
    temp = data[:, header.index("Temp")]
    drift_max = np.abs(etot - etot[0]).max() / abs(etot[0])
    print(f"\n[nve 3d] T={temperature}: 1000 atoms, 2e4 steps: E0 = {etot[0]:.6f}, "
          f"max|E - E0|/|E0| = {drift_max:.3e}, final T = {temp[-1]:.4f}")
    assert drift_max < NVE_BOUNDS_3D[temperature]
    assert 0.3 * temperature < temp[-1] < 1.5 * temperature


# ---------------------------------------------------------------------------
# 6. restart and data files


def test_restart_continues_identically(tmp_path):
    """write a restart at step 100 of a 200-step run; read it and run 100: same as uninterrupted."""
    setup = f"""{INCLUDE_PLUGIN}
units lj
dimension 2
atom_style atomic
atom_modify map array
boundary p p p
lattice sq 1.0
region box block 0 16 0 16 -0.5 0.5
create_box 2 box
create_atoms 1 box
set type 1 type/fraction 2 0.5 777
create_atoms 1 single 4.0 4.0 0.0
displace_atoms all random 0.2 0.2 0.0 8723
mass * 1.0
pair_style lucy 3.0
pair_coeff 1 1 1.0
pair_coeff 2 2 0.5 2.5
pair_coeff 1 2 0.8 2.7
velocity all create 0.54 4928459 loop geom dist gaussian
timestep 0.01
"""
    tail = """neighbor 0.3 bin
neigh_modify every 1 delay 0 check yes
fix nve all nve
thermo 10
thermo_style custom step temp pe ke etotal press
thermo_modify norm no format float %20.15g
"""
    dump = "write_dump all custom final.dump id x y vx vy modify sort id format float %20.15g\n"
    rc, out_a = run_lmp([], setup + tail + "restart 100 mid.restart.*\nrun 200\n" + dump,
                        cwd=tmp_path)
    assert rc == 0, out_a
    (tmp_path / "final.dump").rename(tmp_path / "uninterrupted.dump")
    assert (tmp_path / "mid.restart.100").is_file()

    deck_b = f"""{INCLUDE_PLUGIN}
read_restart mid.restart.100
{tail}run 100
{dump}"""
    rc, out_b = run_lmp([], deck_b, cwd=tmp_path)
    assert rc == 0, out_b
    header_a, rows_a = parse_thermo(out_a)[-1]
    header_b, rows_b = parse_thermo(out_b)[-1]
    assert header_a == header_b
    a = np.array(rows_a)[10:]  # steps 100..200
    b = np.array(rows_b)
    assert np.array_equal(a[:, 0], b[:, 0]) and b[0, 0] == 100 and b[-1, 0] == 200
    # Temp is left out: read_restart sets dimension 2 without the reset of the thermo_temp
    # compute's extra dof that the dimension command does (a LAMMPS quirk, not the plugin's),
    # so Temp differs by the factor 512/511; KE, PE, etotal and press must agree.
    cols = [header_b.index(name) for name in ("PotEng", "KinEng", "TotEng", "Press")]
    rel = np.abs(a - b)[:, cols] / np.abs(a)[:, cols]
    print(f"\n[restart] max relative thermo difference after restart: {rel.max():.3e}")
    assert rel.max() < 1e-10

    def load(name):
        lines = (tmp_path / name).read_text().splitlines()
        start = lines.index(next(l for l in lines if l.startswith("ITEM: ATOMS"))) + 1
        return np.array([[float(v) for v in l.split()] for l in lines[start:]])

    ua, ub = load("uninterrupted.dump"), load("final.dump")
    assert ua.shape == ub.shape == (16 * 16 + 1, 5)
    dx = ua[:, 1:3] - ub[:, 1:3]
    dx -= 16.0 * np.round(dx / 16.0)
    assert np.abs(dx).max() < 1e-9
    assert np.abs(ua[:, 3:5] - ub[:, 3:5]).max() < 1e-9


@pytest.mark.parametrize("pair_ij", [False, True])
def test_write_data_round_trip(make_lammps, tmp_path, pair_ij):
    """write_data -> read_data keeps the coefficients (%.17g) and so every force and energy."""
    s11, h11, s22, h22, s12, h12 = 0.7, 2.5, 1.3, 3.1, 0.45, 2.05
    coeffs = [f"pair_coeff 1 1 {s11} {h11}", f"pair_coeff 2 2 {s22} {h22}"]
    if pair_ij:
        coeffs.append(f"pair_coeff 1 2 {s12} {h12}")
    x = random_config(np.random.default_rng(3), 150, (10.0, 10.0, 1.0), 2)
    types = [1 + (i % 3 == 0) for i in range(150)]
    lmp = make_lammps()
    build(lmp, 2, (10.0, 10.0, 1.0), x, types, ntypes=2, coeffs=coeffs)
    e1, f1 = total_pe(lmp), gather(lmp, "f")
    data = tmp_path / "lucy.data"
    lmp.command(f"write_data {data}" + (" pair ij" if pair_ij else ""))

    # the file carries the exact coefficients
    text = data.read_text().splitlines()
    section = "PairIJ Coeffs # lucy" if pair_ij else "Pair Coeffs # lucy"
    start = text.index(section) + 2
    rows = []
    for line in text[start:]:
        if not line.strip():
            break
        rows.append(line.split())
    if pair_ij:
        table = {(int(r[0]), int(r[1])): (float(r[2]), float(r[3])) for r in rows}
        assert table == {(1, 1): (s11, h11), (1, 2): (s12, h12), (2, 2): (s22, h22)}
    else:
        table = {int(r[0]): (float(r[1]), float(r[2])) for r in rows}
        assert table == {1: (s11, h11), 2: (s22, h22)}

    lmp2 = make_lammps()
    lmp2.commands_list([
        "units lj", "dimension 2", "atom_style atomic", "atom_modify map array",
        "pair_style lucy 9.0",  # a different global h: all ranges must come from the file
        f"read_data {data}", "neighbor 0.3 bin", "run 0 post no",
    ])
    assert total_pe(lmp2) == pytest.approx(e1, rel=1e-14)
    assert np.abs(gather(lmp2, "f") - f1).max() <= 1e-13 * np.abs(f1).max()
