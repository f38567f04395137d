"""lucy_kappa.transport_map (the map's table, lookup and SPH helper), lucy-kappa map and
studies/transport_map/report.py's map.json; no LAMMPS."""

import dataclasses
import json
import math

import numpy as np
import pytest

from conftest import REPO_ROOT, load_study_script
from lucy_kappa import cli, kinetic
from lucy_kappa import transport_map as tm
from lucy_kappa.lammps_output import RecordError
from lucy_kappa.results import Estimate
from lucy_kappa.theory import lucy_units

# a power law per coefficient: A N^a noise^b, by dimension-free exponents
LAWS = {"eta": (0.5, 0.7, -0.4), "kappa": (3.0, 1.2, 0.3), "zeta": (0.2, -0.5, -0.6),
        "self_diffusion": (0.01, 0.9, 1.1), "pressure": (0.5, 2.0, 0.05),
        "c_v": (1.2, -0.1, -0.02)}
RELATIVE_ERROR = 0.05


def law(name, neighbours, noise):
    a, p, q = LAWS[name]
    return a * neighbours ** p * noise ** q


def point(dimension, neighbours, noise, box=10.0, scale=1.0, phase="fluid", weak=(),
          nominal=None, **given):
    """A MapPoint with the power laws' coefficients (times scale), 5 % errors; given
    overrides a coefficient (None: not measured)."""
    coefficients = {name: Estimate(scale * law(name, neighbours, noise),
                                   RELATIVE_ERROR * scale * law(name, neighbours, noise))
                    for name in tm.COEFFICIENTS}
    coefficients.update(given)
    return tm.MapPoint(folder=f"d{dimension}_N{neighbours:.4g}_x{noise:.4g}_L{box:g}",
                       dimension=dimension, neighbours=neighbours,
                       resolution=tm.resolution_of(dimension, neighbours), noise=noise,
                       nominal_noise=noise if nominal is None else nominal, box=box,
                       weak_fits=tuple(weak), phase=phase,
                       flags=((f"weak fit: {', '.join(weak)}",) if weak else ())
                       + (() if phase == "fluid" else (phase,)), **coefficients)


NEIGHBOURS = {2: (9.6, 18.1, 28.3, 50.3), 3: (14.1, 44.6, 137.0)}
NOISES = (0.003, 0.01, 0.03, 0.1, 0.3)


def grid(dimension=2, jitter=True, **options):
    """Points on a grid of NEIGHBOURS x NOISES, the measured noise a few % off the nominal
    (as a run's measured temperature is)."""
    rng = np.random.default_rng(7)
    points = []
    for n in NEIGHBOURS[dimension]:
        for x in NOISES:
            measured = x * (1 + 0.03 * rng.uniform(-1, 1)) if jitter else x
            points.append(point(dimension, n, measured, nominal=x, **options))
    return points


def table(points):
    return tm.MapTable(source="tests", points=tuple(points))


def test_the_interpolation_is_exact_for_a_power_law():
    t = table(grid(2) + grid(3))
    rng = np.random.default_rng(1)
    for dimension in (2, 3):
        low, high = NEIGHBOURS[dimension][0], NEIGHBOURS[dimension][-1]
        for _ in range(25):
            n = math.exp(rng.uniform(math.log(low * 1.05), math.log(high / 1.05)))
            x = math.exp(rng.uniform(math.log(0.0035), math.log(0.28)))
            found = tm.lookup(dimension, x, neighbours=n, table=t)
            assert found.phase == "fluid"
            for name in tm.COEFFICIENTS:
                value = getattr(found, name)
                assert value.value == pytest.approx(law(name, n, x), rel=1e-10), name
                # the Clough-Tocher interpolant is exact for it too
                assert value.interpolation_error < 1e-8 * value.value, name
                assert not value.weak_fit
            # the weights are barycentric: they sum to 1 and reproduce the state
            w = np.array(found.weights)
            assert w.sum() == pytest.approx(1.0) and (w > 0).all()
            corners = np.array([[math.log(p.neighbours), math.log(p.noise)]
                                for p in found.vertices])
            assert w @ corners == pytest.approx([math.log(n), math.log(x)])
            # the statistical error: the corners' 5 % through the weights
            assert found.eta.error / found.eta.value == pytest.approx(
                RELATIVE_ERROR * math.sqrt(np.sum(w ** 2)))


def test_resolution_and_neighbours_are_one_state():
    t = table(grid(3))
    by_n = tm.lookup(3, 0.02, neighbours=60.0, table=t)
    by_r = tm.lookup(3, 0.02, resolution=tm.resolution_of(3, 60.0), table=t)
    assert by_r.kappa.value == pytest.approx(by_n.kappa.value)
    assert by_n.resolution == pytest.approx((60.0 / (4 * math.pi / 3)) ** (1 / 3))
    assert tm.neighbours_of(2, 3.0) == pytest.approx(9 * math.pi)


def test_at_a_map_point_the_lookup_gives_that_point():
    points = grid(2)
    t = table(points)
    p = points[7]
    found = tm.lookup(2, p.noise, neighbours=p.neighbours, table=t)
    assert found.vertices == (p,) and found.weights == (1.0,)
    assert (found.kappa.value, found.kappa.error) == pytest.approx((p.kappa.value, p.kappa.error))
    assert found.kappa.interpolation_error == pytest.approx(0.0, abs=1e-9 * p.kappa.value)


def test_the_interpolation_error_follows_the_curvature():
    # ln eta quadratic in ln noise: the linear interpolant errs by about (1/2) f'' (x-a)(b-x)
    # in ln, and the cubic interpolant nearly follows it, so their difference estimates it
    def curved(n, x):
        return math.exp(0.05 * math.log(x) ** 2)
    points = [dataclasses.replace(p, eta=Estimate(curved(p.neighbours, p.noise), 0.0))
              for p in grid(2, jitter=False)]
    t = table(points)
    # the middles in ln of the cells of noise 0.01-0.03 and 0.03-0.1, inside the map, and of
    # 0.003-0.01 and 0.1-0.3, at its edges, where the cubic's gradients are worse
    for x, low, high in ((0.0173, 0.85, 1.15), (0.0548, 0.85, 1.15), (0.00548, 0.4, 1.0),
                         (0.173, 0.4, 1.0)):
        for n in (12.0, 25.0, 40.0):
            found = tm.lookup(2, x, neighbours=n, table=t)
            true_error = abs(found.eta.value - curved(n, x))
            assert true_error > 0.01 * found.eta.value  # the linear interpolant does err here
            assert low * true_error < found.eta.interpolation_error < high * true_error
            assert found.kappa.interpolation_error < 1e-8 * found.kappa.value


def test_a_state_outside_the_hull_is_refused_naming_the_bound():
    t = table(grid(2, jitter=False))
    with pytest.raises(ValueError, match=r"neighbours 5 is below the fewest the map holds in "
                                         r"2d, 9\.6 .*does not extrapolate"):
        tm.lookup(2, 0.01, neighbours=5.0, table=t)
    with pytest.raises(ValueError, match=r"neighbours 80 is above the most .* 50\.3"):
        tm.lookup(2, 0.01, neighbours=80.0, table=t)
    with pytest.raises(ValueError, match=r"noise 0\.001 is below the lowest noise the map "
                                         r"reaches in 2d at 20 neighbours, 0\.003 "):
        tm.lookup(2, 0.001, neighbours=20.0, table=t)
    with pytest.raises(ValueError, match=r"noise 0\.5 is above the highest noise .* 0\.3 "):
        tm.lookup(2, 0.5, neighbours=20.0, table=t)
    # a hull with a corner cut off: at 40 neighbours the map reaches noise 0.1 only
    cut = [p for p in grid(2, jitter=False)
           if not (p.neighbours == 50.3 and p.noise > 0.15)]
    t = table(cut)
    top = math.exp(math.log(0.3) + (math.log(0.1) - math.log(0.3))
                   * (math.log(40) - math.log(28.3)) / (math.log(50.3) - math.log(28.3)))
    with pytest.raises(ValueError, match=rf"noise 0\.2 is above the highest noise the map "
                                         rf"reaches in 2d at 40 neighbours, {top:.3g} \(the "
                                         rf"edge between its points"):
        tm.lookup(2, 0.2, neighbours=40.0, table=t)
    assert tm.lookup(2, 0.15, neighbours=40.0, table=t).phase == "fluid"  # inside it


def test_bad_inputs_are_refused():
    t = table(grid(2))
    for args, words in (((4, 0.01), "dimension 4"), ((2, -0.01), "noise must be a positive number"),
                        ((2, 0.01), "neighbours or its resolution")):
        with pytest.raises(ValueError, match=words):
            tm.lookup(*args, table=t)
    with pytest.raises(ValueError, match="one of them"):
        tm.lookup(2, 0.01, neighbours=20, resolution=2.5, table=t)
    with pytest.raises(ValueError, match="too few to interpolate"):
        tm.lookup(3, 0.01, neighbours=20, table=t)  # no 3d points
    line = [point(2, n, 0.01) for n in (10.0, 20.0, 40.0)]
    with pytest.raises(ValueError, match="span no area"):
        tm.lookup(2, 0.01, neighbours=20, table=table(line))


def test_clumped_points_are_not_interpolated_across():
    points = grid(3, jitter=False)
    clumped = [p if not (p.neighbours == 137.0 and p.noise == 0.003) else
               dataclasses.replace(p, phase="clumped", flags=("no flow", "clumped"))
               for p in points]
    t = table(clumped)
    with pytest.raises(ValueError, match=r"between fluid points of the map and \(137 "
                                         r"neighbours, noise 0\.003, box 10 H\) clumped: the "
                                         r"phase line passes"):
        tm.lookup(3, 0.005, neighbours=100.0, table=t)
    # away from it the fluid points answer; at it, the map says clumped, with no values
    assert tm.lookup(3, 0.005, neighbours=20.0, table=t).phase == "fluid"
    at = tm.lookup(3, 0.003, neighbours=137.0, table=t)
    assert at.phase == "clumped" and at.eta is None and at.kappa is None
    # a region of clumped points only is clumped
    cold = [dataclasses.replace(p, phase="clumped") if p.noise < 0.005 else p for p in points]
    below = tm.lookup(3, 0.003, neighbours=60.0, table=table(cold))
    assert below.phase == "clumped" and below.c_v is None
    with pytest.raises(ValueError, match="phase line"):
        tm.lookup(3, 0.005, neighbours=60.0, table=table(cold))


def test_a_coefficient_a_corner_lacks_is_none_and_named():
    points = grid(2, jitter=False)
    lacking = [dataclasses.replace(p, eta=None) if (p.neighbours, p.noise) == (18.1, 0.01)
               else p for p in points]
    found = tm.lookup(2, 0.012, neighbours=19.0, table=table(lacking))
    assert found.eta is None and found.kappa is not None
    assert any(f.startswith("eta: none at (18.1 neighbours, noise 0.01") for f in found.flags)


def test_weak_fits_and_the_points_flags_carry_over():
    points = [dataclasses.replace(p, weak_fits=("kappa",), flags=("weak fit: kappa", "T off"))
              if (p.neighbours, p.noise) == (18.1, 0.01) else p
              for p in grid(2, jitter=False)]
    found = tm.lookup(2, 0.012, neighbours=19.0, table=table(points))
    assert found.kappa.weak_fit and not found.eta.weak_fit
    assert found.flags[0] == "weak fit: kappa"
    assert "T off at (18.1 neighbours, noise 0.01, box 10 H)" in found.flags
    far = tm.lookup(2, 0.2, neighbours=40.0, table=table(points))
    assert not far.kappa.weak_fit and not any("weak" in f for f in far.flags)


def test_in_2d_the_rows_of_the_box_asked_are_used():
    # every state at boxes 10 and 20 H, the larger box's coefficients 1.2 times the smaller's
    points = grid(2, box=10.0) + grid(2, box=20.0, scale=1.2)
    t = table(points)
    n, x = 25.0, 0.02
    small = tm.lookup(2, x, neighbours=n, box=10.0, table=t)
    large = tm.lookup(2, x, neighbours=n, box=20.0, table=t)
    assert small.boxes == (10.0,) and large.boxes == (20.0,)
    assert small.kappa.value == pytest.approx(law("kappa", n, x))
    assert large.kappa.value == pytest.approx(1.2 * law("kappa", n, x))
    assert not any(f.startswith("box") for f in small.flags)
    default = tm.lookup(2, x, neighbours=n, table=t)  # none asked: the largest, and said so
    assert default.boxes == (20.0,)
    assert "box: the values hold for boxes of 20 H (2d coefficients depend on the box)" \
        in default.flags
    between = tm.lookup(2, x, neighbours=n, box=15.0, table=t)  # nearer 20 than 10 in ln
    assert between.boxes == (20.0,)
    assert "box: the values hold for boxes of 20 H, not the 15 H asked" in between.flags


# ---------------------------------------------------------------- the weak-coupling corner

def kinetic_grid(dimension, factor, box=10.0):
    """The grid's points with eta and kappa factor times the kinetic limit at their T*."""
    limit = kinetic.weak_scattering_limit(dimension)
    return [dataclasses.replace(
        p, eta=Estimate(factor * limit.eta(p.temperature), 0.05 * factor
                        * limit.eta(p.temperature)),
        kappa=Estimate(factor * limit.kappa(p.temperature), 0.05 * factor
                       * limit.kappa(p.temperature)))
        for p in grid(dimension, box=box)]


def test_the_weak_coupling_limit_is_fitted_to_the_hot_fluid_points():
    """The computed amplitude is kinetic's; the fit takes the fluid points above T* = C_d
    (kT above phi(0)), one per state at the largest box, and finds a law factor times the
    limit with chi2 0; points off the law give a chi2 that says so."""
    points = kinetic_grid(2, 1.5, box=10.0) + kinetic_grid(2, 3.0, box=20.0)
    hot = [p for p in grid(2) if p.temperature > 5.0 / math.pi]
    assert hot and all(p.temperature == pytest.approx(p.noise * p.neighbours / math.pi)
                       for p in hot)
    for name in ("eta", "kappa"):
        limit = tm.weak_coupling_limit(2, name, table=table(points))
        amplitude = getattr(kinetic.weak_scattering_limit(2), f"{name}_amplitude")
        assert limit.amplitude == amplitude and limit.threshold == pytest.approx(5 / math.pi)
        assert len(limit.points) == len(hot) and set(limit.boxes) == {20.0}
        assert list(limit.temperatures) == sorted(limit.temperatures)
        assert limit.fitted_amplitude == pytest.approx(3.0 * amplitude)
        assert limit.chi2 == pytest.approx(0.0, abs=1e-9)
        assert limit.degrees_of_freedom == len(hot) - 1
        assert limit.ratios == pytest.approx([3.0] * len(hot))
        assert limit.value(10.0) == pytest.approx(amplitude * 10.0**2.5)
        assert limit.at_state(0.5, 20.0 * math.pi) == pytest.approx(limit.value(10.0))
        small = tm.weak_coupling_limit(2, name, table=table(points), box=10.0)
        assert small.fitted_amplitude == pytest.approx(1.5 * amplitude)
    off = tm.weak_coupling_limit(2, "eta", table=table(grid(2)))  # power laws, not T*^(5/2)
    assert off.chi2 > 10 * off.degrees_of_freedom
    assert tm.weak_coupling_limit(3, "eta", table=table(grid(2))).fitted_amplitude is None
    with pytest.raises(ValueError, match="not 'zeta'"):
        tm.weak_coupling_limit(2, "zeta", table=table(grid(2)))


def test_a_state_in_the_weak_coupling_corner_is_refused_naming_the_limit():
    """Outside the map with kT above phi(0): a WeakCouplingCorner, the bound's message and
    the limit's values at the state, which it carries; a cold state outside: the bound
    alone."""
    t = table(kinetic_grid(2, 2.0))
    with pytest.raises(tm.WeakCouplingCorner) as refused:
        tm.lookup(2, 0.6, neighbours=40.0, table=t)
    corner = refused.value
    T = 0.6 * 40.0 / math.pi
    assert corner.temperature == pytest.approx(T)
    eta = kinetic.weak_scattering_limit(2).eta(T)
    assert corner.value("eta") == pytest.approx(eta)
    assert [limit.coefficient for limit in corner.limits] == ["eta", "kappa"]
    message = str(corner)
    assert message.startswith("noise 0.6 is above the highest noise the map reaches in 2d at "
                              "40 neighbours, 0.3")
    assert f"T* = T H^d / s = {T:.3g} lies in the weak-coupling corner" in message
    assert f"eta* = 0.967 T*^(5/2) = {eta:.3g}, with the amplitude fitted to the map's " \
           f"hottest points {2 * eta:.3g}" in message
    assert "lie 2 to 2 (eta) and 2 to 2 (kappa) times the limit" in message
    with pytest.raises(tm.WeakCouplingCorner, match="above the most the map holds"):
        tm.lookup(2, 0.2, neighbours=200.0, table=t)  # T* 12.7: many neighbours, hot
    with pytest.raises(ValueError) as cold:
        tm.lookup(2, 0.01, neighbours=200.0, table=t)  # T* 0.64: outside, not hot
    assert not isinstance(cold.value, tm.WeakCouplingCorner)
    assert "weak-coupling" not in str(cold.value)
    with pytest.raises(tm.WeakCouplingCorner, match="no fluid point above T\\* = 2.09"):
        tm.lookup(3, 0.5, neighbours=200.0,
                  table=table([p for p in grid(3) if p.temperature < 2.0]))


def test_on_the_pilot_map_the_hot_corner_names_the_limit_and_its_distance():
    """The committed map: beyond its hottest 2d point (55.1 neighbours, noise 1.21) the
    lookup names the limit and how far the map's hot points (T* above C_2; 13 when this was
    written, more as the grid fills) lie from it."""
    with pytest.raises(tm.WeakCouplingCorner) as refused:
        tm.lookup(2, 2.0, neighbours=55.0)
    limit = refused.value.limits[0]
    assert len(limit.points) >= 12 and min(limit.temperatures) > limit.threshold
    assert max(limit.temperatures) == pytest.approx(21.2, abs=0.1)
    assert min(limit.ratios) > 1.5  # eta: the hot points are well above the limit
    assert limit.chi2 > 10 * limit.degrees_of_freedom


def test_the_committed_weak_coupling_study_is_of_the_committed_map():
    """results/transport_map/weak_coupling.json (studies/transport_map/weak_coupling.py)
    holds the amplitudes and fits that kinetic and weak_coupling_limit give on map.json."""
    data = json.loads((REPO_ROOT / "results" / "transport_map"
                       / "weak_coupling.json").read_text())
    for fit in data["fits"]:
        limit = tm.weak_coupling_limit(fit["dimension"], fit["coefficient"])
        assert fit["amplitude"] == pytest.approx(limit.amplitude, rel=1e-12)
        assert fit["points"] == len(limit.points), "stale weak_coupling.json: rerun its study"
        if limit.fitted_amplitude is not None:
            assert fit["fitted_amplitude"] == pytest.approx(limit.fitted_amplitude,
                                                            rel=1e-12)


# ---------------------------------------------------------------- the SPH helper

def test_an_sph_run_from_two_H_and_dx_of_one_state_gives_one_nu_over_c_H():
    t = table(grid(2) + grid(3))
    for dimension, resolution in ((2, 2.5), (3, 2.6)):
        a = tm.sph_run(dimension, H=0.025, dx=0.025 / resolution, rho=1000.0, c=12.0,
                       velocity_noise=12.0 * 0.1, box=0.25, table=t)
        b = tm.sph_run(dimension, H=3.0, dx=3.0 / resolution, rho=0.7, c=0.5,
                       velocity_noise=0.5 * 0.1, box=30.0, table=t)
        assert a.neighbours == pytest.approx(b.neighbours)
        assert a.noise == pytest.approx(0.01) and b.noise == pytest.approx(0.01)
        assert a.box_over_H == pytest.approx(10.0) and b.box_over_H == pytest.approx(10.0)
        for r in (a, b):
            assert r.resolution == pytest.approx(resolution)
        for name in ("nu", "D_T", "self_diffusion"):
            va, vb = getattr(a, name), getattr(b, name)
            assert va.value / (a.c * a.H) == pytest.approx(vb.value / (b.c * b.H), rel=1e-12)
            assert va.error / va.value == pytest.approx(vb.error / vb.value, rel=1e-9)
        assert a.alpha.value == pytest.approx(b.alpha.value, rel=1e-12)
        assert a.c_p.value == pytest.approx(b.c_p.value, rel=1e-12)
        # the same H and dx at another c: nu scales as c, the noise held by v / c
        c = tm.sph_run(dimension, H=0.025, dx=0.025 / resolution, rho=1000.0, c=24.0,
                       velocity_noise=24.0 * 0.1, box=0.25, table=t)
        assert c.nu.value == pytest.approx(2 * a.nu.value, rel=1e-12)


@pytest.mark.parametrize("dimension", (2, 3))
def test_the_sph_units_are_those_written_out(dimension):
    # the closed forms of sph_run's docstring, from the map's values in the kernel's units
    t = table(grid(dimension))
    H, dx, rho, c, v = 0.04, 0.015, 998.0, 15.0, 1.2
    r = tm.sph_run(dimension, H=H, dx=dx, rho=rho, c=c, velocity_noise=v, table=t)
    R, noise = H / dx, (v / c) ** 2
    assert r.neighbours == pytest.approx((math.pi if dimension == 2 else 4 * math.pi / 3)
                                         * R ** dimension)
    assert r.noise == pytest.approx(noise)
    found = tm.lookup(dimension, noise, resolution=R, table=t)
    eta, kappa, zeta, D = (getattr(found, name).value
                           for name in ("eta", "kappa", "zeta", "self_diffusion"))
    n, m = dx ** -dimension, rho * dx ** dimension
    tau = (H / c) * R ** (dimension / 2)
    assert r.nu.value == pytest.approx(c * H * eta * R ** (-1.5 * dimension))
    assert r.eta.value == pytest.approx(rho * r.nu.value)
    assert r.zeta.value == pytest.approx(zeta * m * c * R ** (-dimension / 2)
                                         / H ** (dimension - 1))
    assert r.kappa.value == pytest.approx(kappa / (tau * H ** (dimension - 2)))
    c_p = found.c_v.value + noise / (1 + noise)
    assert r.c_p.value == pytest.approx(c_p)
    assert r.D_T.value == pytest.approx(c * H * kappa / c_p * R ** (-1.5 * dimension))
    assert r.D_T.value == pytest.approx(r.kappa.value / (n * c_p))
    assert r.self_diffusion.value == pytest.approx(c * H * D * R ** (-dimension / 2))
    divisor = {2: 8, 3: 10}[dimension]
    assert r.alpha.value == pytest.approx(divisor * r.nu.value / (c * H / 2))
    wider = tm.sph_run(dimension, H=H, dx=dx, rho=rho, c=c, velocity_noise=v, table=t,
                       h_ratio=1.0)
    assert wider.alpha.value == pytest.approx(r.alpha.value / 2)
    # and back: the run's nu in the kernel's units (theory.lucy_units of s n = m c^2) is eta*
    units = lucy_units(dimension, H, s=m * c * c / n, m=m)
    assert r.nu.value * rho / units.viscosity() == pytest.approx(eta)
    assert r.lookup == found


def test_an_sph_run_outside_the_map_is_refused():
    t = table(grid(2))
    with pytest.raises(ValueError, match="below the fewest"):
        tm.sph_run(2, H=0.01, dx=0.01, rho=1.0, c=1.0, velocity_noise=0.1, table=t)
    with pytest.raises(ValueError, match="velocity_noise must be a positive number"):
        tm.sph_run(2, H=0.03, dx=0.01, rho=1.0, c=1.0, velocity_noise=0.0, table=t)


# ---------------------------------------------------------------- lucy-kappa map

@pytest.fixture
def map_file(tmp_path):
    path = tmp_path / "map.json"
    tm.write_map(path, grid(2) + grid(3), source="tests")
    return path


def run_cli(argv, capsys):
    try:
        code = cli.main(argv)
    except SystemExit as stop:
        code = stop.code
    out = capsys.readouterr()
    return code, out.out, out.err


def test_the_map_verb_prints_a_lookup(map_file, capsys):
    code, out, err = run_cli(["map", "--dimension", "2", "--neighbours", "20", "--noise",
                              "0.02", "--table", str(map_file)], capsys)
    assert code == 0 and err == ""
    lines = {line.split()[0]: line for line in out.splitlines()[1:] if line.startswith("  ")}
    found = tm.lookup(2, 0.02, neighbours=20.0, table=map_file)
    for name in tm.COEFFICIENTS:
        value = getattr(found, name)
        # printed to the second significant digit of its error
        assert float(lines[name].split()[1]) == pytest.approx(value.value,
                                                              abs=value.error / 10), name
        assert "+/-" in lines[name] and "(interpolation +/-" in lines[name]
    assert out.startswith("2d, 20 neighbours (H/dx 2.52), noise 0.02: fluid")
    assert "flag: box: the values hold for boxes of 10 H" in out
    code, out, _ = run_cli(["map", "--dimension", "2", "--neighbours", "20", "--noise", "0.02",
                            "--table", str(map_file), "--json"], capsys)
    assert code == 0 and json.loads(out)["kappa"]["value"] == pytest.approx(found.kappa.value)


def test_the_map_verb_prints_an_sph_run(map_file, capsys):
    argv = ["map", "--dimension", "3", "--H", "0.04", "--dx", "0.015", "--rho", "998",
            "--c", "15", "--velocity-noise", "1.2", "--table", str(map_file)]
    code, out, err = run_cli(argv, capsys)
    assert code == 0 and err == ""
    r = tm.sph_run(3, H=0.04, dx=0.015, rho=998.0, c=15.0, velocity_noise=1.2, table=map_file)
    lines = {line.split()[0]: line for line in out.splitlines() if line.startswith("  ")}
    for name in ("nu", "eta", "zeta", "kappa", "D_T", "alpha"):
        value = getattr(r, name)
        assert float(lines[name].split()[1]) == pytest.approx(value.value,
                                                              abs=value.error / 10), name
    assert "Monaghan's, h_M = 0.5 H" in lines["alpha"]
    assert "map state: 3d, 79.4 neighbours (H/dx 2.67), noise 0.0064" in out


@pytest.mark.parametrize("argv, message", [
    (["--neighbours", "5", "--noise", "0.01"], "neighbours 5 is below the fewest"),
    (["--neighbours", "40", "--noise", "0.6"], "lies in the weak-coupling corner"),
    (["--neighbours", "20", "--noise", "0.9"], "noise 0.9 is above the highest noise"),
    (["--neighbours", "20"], "takes --noise and one of --neighbours and --resolution"),
    (["--neighbours", "20", "--resolution", "2", "--noise", "0.01"], "one of --neighbours"),
    (["--H", "1", "--dx", "0.5", "--noise", "0.01"], "missing --rho, --c, --velocity-noise"),
    (["--neighbours", "20", "--noise", "0.01", "--h-ratio", "1"], "--h-ratio goes with"),
    (["--neighbours", "-3", "--noise", "0.01"], "expected a positive number, got '-3'"),
])
def test_the_map_verb_refuses_with_exit_status_2(map_file, capsys, argv, message):
    code, out, err = run_cli(["map", "--dimension", "2", "--table", str(map_file)] + argv,
                             capsys)
    assert code == 2 and out == ""
    assert message in err and "Traceback" not in err


def test_the_map_verb_names_a_missing_table(tmp_path, capsys):
    code, _, err = run_cli(["map", "--dimension", "2", "--neighbours", "20", "--noise", "0.01",
                            "--table", str(tmp_path / "none.json")], capsys)
    assert code == 2 and "none.json" in err


# ---------------------------------------------------------------- map.json

def test_the_map_table_reads_back_as_written(tmp_path):
    points = grid(2) + [point(3, 137.0, 0.001, phase="clumped", eta=None)]
    path = tmp_path / "map.json"
    written = tm.write_map(path, points[::-1], source="tests")
    back = tm.read_map(path)
    assert back == written
    assert [p.folder for p in back.points] == [p.folder for p in sorted(
        points, key=lambda p: (p.dimension, p.neighbours, p.noise))]
    assert back.points[-1].eta is None and back.points[-1].phase == "clumped"
    data = json.loads(path.read_text())
    assert data["schema_version"] == tm.MapTable.schema_version and "units" in data
    data["schema_version"] = 99
    path.write_text(json.dumps(data))
    with pytest.raises(RecordError, match="schema version 99"):
        tm.read_map(path)
    data["schema_version"] = tm.MapTable.schema_version
    data["points"][0]["phase"] = "gas"
    path.write_text(json.dumps(data))
    with pytest.raises(ValueError, match="phase 'gas' is not one of"):
        tm.read_map(path)


def test_the_committed_map_is_the_reports_of_the_committed_pilot(tmp_path):
    report = load_study_script("studies/transport_map/report.py")
    from lucy_kappa.results import TransportResult
    from lucy_kappa.study import read_result_table
    runs = read_result_table(report.TABLE, TransportResult, report.SCHEMA_VERSION)
    points = [report.map_point(row) for row in report.map_rows(runs)]
    written = tm.write_map(tmp_path / "map.json", points, source=tm.read_map().source)
    assert tm.read_map() == written, "stale results/transport_map/map.json: run its report"
    by_folder = {p.folder: p for p in written.points}
    cold = by_folder["T0.001_d3_n1_h3.2_L8_rate0_dt0.02"]
    assert cold.phase == "clumped" and cold.eta is None and "eta" in cold.weak_fits
    project = by_folder["T0.07_d2_n1_h3_L24_rate0_dt0.02"]
    assert project.box == pytest.approx(8.0) and project.resolution == pytest.approx(3.0)
    assert project.neighbours == pytest.approx(9 * math.pi)
    assert project.nominal_noise == pytest.approx(0.07)  # T / (s n) with n = s = 1
    # the coefficients are the run's in the kernel's units (2d, h = 3: energy 1 / 9, time 9,
    # so eta's unit is 1 / 9 and kappa's 1 / 9)
    assert project.eta.value == pytest.approx(runs[project.folder].eta.value * 9.0)
    assert project.kappa.value == pytest.approx(runs[project.folder].kappa.value * 9.0)


def test_on_the_pilot_map_the_3d_clumping_line_is_refused_and_the_fluid_answered():
    with pytest.raises(ValueError, match=r"\(137 neighbours, noise 0\.000966, box 2\.5 H\) "
                                         r"clumped"):
        tm.lookup(3, 0.002, neighbours=120.0)
    found = tm.lookup(2, 0.07, neighbours=9 * math.pi)
    assert found.eta.value == pytest.approx(5.26, rel=0.01)  # the project's T = 0.07 point
    assert REPO_ROOT / "results" / "transport_map" / "map.json" == tm.MAP_TABLE
