"""A plane shock in the 2d Lucy fluid (inputs/shock.in): its speed, profiles, widths and the
Rankine-Hugoniot check.

Units: LAMMPS lj with m = k = 1 (densities per area, pressures energy per length, heat fluxes
energy per length and time); positions x from the wall at x = 0; times t after the stream
starts (the start of production), each block at the middle of its averaging interval.

The records: per block and bin of width b along x (fix ave/chunk, bins of area b Ly), the number
density n and per-atom means <a> over the atoms in the bin and the block's samples of
vx, vy, vx^2, vy^2, vx vy, vx^3, vx vy^2, pe, W_xx, W_yy, W_xy, pe vx, W_xx vx, W_xy vy, where pe
is compute pe/atom (half of each pair's energy) and W_ab = -(compute stress/atom NULL virial)_ab,
the virial part of the per-atom pressure tensor times the area (half of each pair's
r_ab F_b).  n <a> is the block mean of the sum of a over the bin per area.  From them, per block
and bin (local_fields):

    u_x = <vx>,  u_y = <vy>                       the local flow velocity (lab frame)
    T_xx = (<vx^2> - u_x^2) N / (N - 1),  T_yy = (<vy^2> - u_y^2) N / (N - 1)
                                                  the kinetic temperatures (k = m = 1), N = n Ly b
    P_xx = n (T_xx + <W_xx>),  P_yy = n (T_yy + <W_yy>),  P_xy = n (<vx vy> - u_x u_y + <W_xy>)
    e = <pe> + (T_xx + T_yy) / 2                  internal energy per particle
    J_x = n [(<vx^3> + <vx vy^2>) / 2 + <pe vx> + <W_xx vx> + <W_xy vy>]   energy flux (lab)
    q_x = J_x - n u_x (|u|^2 / 2 + e) - P_xx u_x - P_xy u_y                 heat flux

q_x is the energy flux in the local flow frame: with c_i = v_i - u, the sum over a bin of
(c_i^2 / 2 + pe_i) c_ix + W_i,xb c_ib per area; J_x minus the convected total energy and the
work of the pressure tensor on the flow is exactly that (the cross terms vanish since the
c_i sum to zero).  Assigning pair energies and virials half to each atom (rather than along the
line between them, Irving-Kirkwood) is exact in the plateaus and smooths the front by about
the kernel range h.  The bin's own mean velocity u is subtracted, so <vx^2> - u_x^2 is low by
the variance of u_x, about T / N for the N = n Ly b atoms of a bin (a block's samples of a bin
hold mostly the same atoms, with the same velocities): 3 % at Ly = 30, b = 1.  The factor
N / (N - 1) removes it (Bessel's correction, N the bin's atoms per sample); it enters T_xx,
T_yy, P_xx, P_yy and e.  q_x is taken from the uncorrected fields: the sum over a bin of odd
powers of the velocities relative to the bin's mean has no such bias (zero for a Gaussian
stream), and correcting e and P there would bias it by -n u_x (Delta e + Delta T_xx).  (In
the demonstration run the variance over blocks of u_y in the plateaus was T_yy / 31.7 ahead,
where N = 30.0, and T_yy / 53 behind, where N = 44.9: the correction is right to about 0.5 %
of T.)

The analysis (analyse):
  - the front of each block: where the (3-bin smoothed) density crosses the midpoint
    (rho0 + rho1) / 2 of the plateaus ahead and behind, nearest to where the flow velocity
    crosses -u_p / 2 (found first, scanning out from the wall);
  - the usable blocks: the front at least MIN_FRONT_H h from the wall (the shock has formed)
    and at least MIN_AHEAD_H h behind the rarefaction's head, taken at each block's end as the
    nearer of the mean-field estimate x_r = Lx - (u_p + c0) t (shock_params) and the head
    detected in the block's profile (the first bin, from xhi inwards, whose 5-bin smoothed flow
    velocity is back within HEAD_FRACTION u_p of -u_p; in a block where it is lost after it
    was found, merged with the front, the line fitted to the heads found);
  - the trajectory: a straight line x_f(t) = a + D t fitted to the usable fronts; the lab front
    speed D, and U_s = D + u_p, the shock speed into the fluid at rest ahead; the error is the
    larger of the least-squares error scaled by the ratio of the block-averaged
    (stats.block_mean) to the naive error of the residuals' mean (they correlate from block
    to block) and the jackknife error of the slope over the time windows below (the front
    wanders about the line on times of tens of blocks);
  - the profiles in the shock frame, xi = x - x_f(t) (xi > 0 ahead): each block's fields,
    shifted by the fitted trajectory and interpolated onto a grid of spacing b, averaged over
    the usable blocks (at each xi over the blocks where it lies between MIN_WALL_H h from the
    wall and the rarefaction's head): density, velocity u_x + u_p (the frame of the fluid
    ahead: 0 ahead, u_p behind), T_xx, T_yy, P_xx, P_yy, e and q_x.  Fields are averaged, not
    moments: the front's wander between blocks does not enter the temperatures (within a
    block the front moves D block, which does);
  - the plateaus: the means of the profiles over xi in [gap, window] ahead and [-window, -gap]
    behind, gap = max(PLATEAU_GAP_H h, 2 w_10-90);
  - the widths: 10-90 % (the distance between the levels rho0 + 0.1 (rho1 - rho0) and
    rho0 + 0.9 (rho1 - rho0) next to the front), maximum gradient (rho1 - rho0) / max
    |d rho / d xi| (five-point derivative, refined by a parabola) and tanh, 2 l of the fit
    rho = m - d tanh((xi - xi0) / l) (for a tanh profile the same as the maximum-gradient
    width; the 10-90 % width is 2 atanh(0.8) l = 2.197 l);
  - the Rankine-Hugoniot residuals, relative: mass rho1 (U - du) / (rho0 U) - 1, momentum
    (P1 - P0) / (rho0 U du) - 1, energy (e1 - e0) / ((P0 + P1) (1/rho0 - 1/rho1) / 2) - 1,
    with P = P_xx of the plateaus, twice: with the measured flow velocities u0 ahead and u1
    behind (frame of the stream), du = u1 - u0 and U = U_s - u0 the shock's speed into the
    fluid ahead as it moves (rankine_hugoniot), and with the piston's du = u_p, U = U_s
    (rankine_hugoniot_piston; the energy condition is the same in both);
  - the errors of the plateaus, widths and residuals: a jackknife over time windows.  The
    usable blocks are cut into `windows` consecutive windows; each part (the usable blocks
    less one window, so that every part still holds late blocks, which reach far behind the
    front) is analysed with the fitted trajectory and the whole's plateau ranges, and the
    error is sqrt((n - 1) / n sum (v_i - mean)^2) over the n parts, Student-t corrected (the
    residuals' combined with their change through the error of U_s).
"""

import dataclasses
import math
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar, Optional

import numpy as np
from scipy.ndimage import uniform_filter1d
from scipy.optimize import curve_fit

from . import records, runfolder, stats
from .kinds import PointSpec
from .meta import core_seconds, kernels, read_params
from .results import _JSONResult
from .segments import segment_files
from .shock_params import RHO0, ShockParams
from .stats import Estimate

# name -> column of the profile file's header: the fix ave/chunk values of inputs/shock.in
PROFILE_COLUMNS = {"density": "density/number", "vx": "vx", "vy": "vy", "vx2": "v_vx2",
                   "vy2": "v_vy2", "vxvy": "v_vxvy", "vx3": "v_vx3", "vxvy2": "v_vxvy2",
                   "pe": "c_pe_atom", "Wxx": "v_Wxx", "Wyy": "v_Wyy", "Wxy": "v_Wxy",
                   "pevx": "v_pevx", "Wxxvx": "v_Wxxvx", "Wxyvy": "v_Wxyvy"}
ENERGY_COLUMNS = {"step": "TimeStep", "etotal": "v_etotal", "ke": "v_ke", "pe": "v_pe"}
# the profiles of the result, in the shock frame
PROFILE_FIELDS = ("density", "velocity", "T_xx", "T_yy", "P_xx", "P_yy", "energy", "q_x")

MIN_FRONT_H = 4.0      # a usable block's front is this many h from the wall, at least
MIN_AHEAD_H = 3.0      # ... and this many h behind the rarefaction's head
MIN_WALL_H = 2.0       # profiles leave out the wall's layer: x < MIN_WALL_H h
WINDOW_H = 25.0        # default half-width of the shock-frame profiles, in h (the 10-90 % width
#                        is about 7 h at Mach 1.4, T0 = 0.07: the plateaus lie beyond 2 widths)
PLATEAU_GAP_H = 2.0    # plateaus start this many h (at least) from the front
HEAD_FRACTION = 0.1    # the head: the flow back within this fraction of u_p of -u_p
WINDOWS = 4            # time windows for the errors
MIN_WINDOW_BLOCKS = 2  # usable blocks per window, at least
MAX_DRIFT_PER_ATOM = 0.01  # |change of etotal| / (atoms T0) over the production run
MAX_RESIDUAL = 0.05    # Rankine-Hugoniot residuals beyond this are reported


@dataclass(frozen=True)
class Profiles:
    """The block records of a shock run.

    steps: (nblocks,) step at the end of each block; x: (nbins,) bin centres (length);
    moments: name (PROFILE_COLUMNS) -> (nblocks, nbins) per-area density or per-atom mean.
    """

    steps: np.ndarray
    x: np.ndarray
    moments: dict


# ---------------------------------------------------------------- result types

@dataclass(frozen=True, kw_only=True)
class ShockState:
    """A plateau of the shock-frame profiles (ahead: upstream, behind: downstream).

    density (per area); velocity u_x + u_p (frame of the fluid ahead); T_xx, T_yy (energy);
    P_xx, P_yy (energy per area); energy: internal energy per particle; range: the xi
    interval averaged (length).  Errors: the jackknife over time windows.
    """

    density: Estimate
    velocity: Estimate
    T_xx: Estimate
    T_yy: Estimate
    P_xx: Estimate
    P_yy: Estimate
    energy: Estimate
    range: tuple[float, float]


@dataclass(frozen=True, kw_only=True)
class ShockWidths:
    """The front's width three ways (length): ten_ninety (10-90 % of the density jump),
    max_gradient ((rho1 - rho0) / max |d rho / d xi|), tanh (2 l of the tanh fit, whose
    centre is tanh_center in the shock frame)."""

    ten_ninety: Estimate
    max_gradient: Estimate
    tanh: Estimate
    tanh_center: float


@dataclass(frozen=True, kw_only=True)
class RankineHugoniotCheck:
    """Relative residuals of the jump conditions (module docstring): mass, momentum, energy
    (dimensionless; 0 for a steady shock between uniform states); U, du: the shock speed
    into the fluid ahead and the velocity jump they used."""

    mass: Estimate
    momentum: Estimate
    energy: Estimate
    U: float
    du: float


@dataclass(frozen=True, kw_only=True)
class UsableWindow:
    """The blocks the analysis used: t_start, t_end (time units after the stream started,
    block middles), blocks, windows (jackknife parts that gave a profile); head_speed: the lab speed
    u_p + c0 of the rarefaction's head assumed (mean-field c0); head_speed_detected: the
    speed of the head found in the profiles (least squares over the blocks where it was found,
    None if in fewer than 4; the level HEAD_FRACTION puts it behind the true head, the more
    the wider the fan); meeting_time:
    Lx / (U_s + c0) with the measured U_s."""

    t_start: float
    t_end: float
    blocks: int
    windows: int
    head_speed: float
    head_speed_detected: Optional[float]
    meeting_time: float


@dataclass(frozen=True, kw_only=True)
class ShockResult(_JSONResult):
    """The shock of a run of inputs/shock.in: shock.json.

    U_s: shock speed into the fluid at rest ahead (front_speed + u_p); front_speed: the
    front's lab speed D (length per time); mach: U_s / c0 with the mean-field c0;
    front_wander: rms distance of the usable blocks' fronts from the fitted line (length).
    *_mean_field: the estimates of shock_params (c0, U_s, rho1, T1).  upstream, downstream:
    the plateaus (ShockState); widths (ShockWidths); rankine_hugoniot (RankineHugoniotCheck
    with the measured flow velocities), rankine_hugoniot_piston (with u_p);
    profiles: the shock-frame profiles, lists over xi (length; > 0 ahead) of PROFILE_FIELDS
    and blocks (how many blocks each point averages; null values where none);
    trajectory: t, x_front (null where none was found), usable (0/1) and head (the
    rarefaction's head detected; where it was lost after it had been found, the line fitted
    to the heads found; null before it is found) of every production block; usable (UsableWindow);
    energy_drift_per_atom: change of etotal over production per atom, in units of T0;
    warnings.  T0 ... run: the run's parameters; atoms; wall_seconds, core_seconds,
    mpi_ranks, kernels: the cost from meta.json (as TransportResult).
    """

    # 2: temperatures with N / (N - 1); rankine_hugoniot with the measured velocities,
    # rankine_hugoniot_piston with u_p; ShockParams.dump_every
    schema_version: ClassVar[int] = 2

    deck: str = "shock"
    T0: float
    u_p: float
    Lx: int
    Ly: int
    h: float
    dt: float
    binwidth: float
    block: float
    equil: float
    run: float
    atoms: int
    c0_mean_field: float
    U_s_mean_field: float
    rho1_mean_field: float
    T1_mean_field: float
    U_s: Estimate
    front_speed: Estimate
    mach: Estimate
    front_wander: float
    upstream: ShockState
    downstream: ShockState
    widths: ShockWidths
    rankine_hugoniot: RankineHugoniotCheck
    rankine_hugoniot_piston: RankineHugoniotCheck
    usable: UsableWindow
    energy_drift_per_atom: Optional[float]
    warnings: tuple[str, ...]
    profiles: dict[str, list]
    trajectory: dict[str, list]
    wall_seconds: Optional[float] = None
    core_seconds: Optional[float] = None
    mpi_ranks: Optional[tuple[int, ...]] = None
    kernels: Optional[tuple[str, ...]] = None


# ---------------------------------------------------------------- local fields

def local_fields(m, bin_area=None):
    """The fields of the module docstring from moments m (PROFILE_COLUMNS names -> arrays of
    one shape), as a dict: density, ux, uy, T_xx, T_yy, P_xx, P_yy, P_xy, energy,
    energy_flux (J_x) and q_x; NaN where a bin was empty.

    bin_area: the bin's area Ly b; the temperatures (and the kinetic parts of P_xx, P_yy and
    e) get the factor N / (N - 1), N = n bin_area the bin's atoms per sample (module
    docstring); None: the fields of the bin's atoms about their own mean velocity,
    uncorrected.  q_x is the uncorrected one in both cases."""
    n = np.asarray(m["density"], dtype=float)
    empty = n <= 0

    def mean(name):
        return np.where(empty, np.nan, np.asarray(m[name], dtype=float))

    ux, uy = mean("vx"), mean("vy")
    T_xx, T_yy = mean("vx2") - ux**2, mean("vy2") - uy**2
    P_xx = n * (T_xx + mean("Wxx"))
    P_yy = n * (T_yy + mean("Wyy"))
    P_xy = n * (mean("vxvy") - ux * uy + mean("Wxy"))
    energy = mean("pe") + 0.5 * (T_xx + T_yy)
    flux = n * (0.5 * (mean("vx3") + mean("vxvy2")) + mean("pevx") + mean("Wxxvx")
                + mean("Wxyvy"))
    q_x = flux - n * ux * (0.5 * (ux**2 + uy**2) + energy) - P_xx * ux - P_xy * uy
    if bin_area is not None:
        atoms = n * float(bin_area)
        with np.errstate(divide="ignore", invalid="ignore"):
            factor = np.where(atoms > 1.0, atoms / (atoms - 1.0), np.nan)
        extra_xx, extra_yy = T_xx * (factor - 1.0), T_yy * (factor - 1.0)
        T_xx, T_yy = T_xx + extra_xx, T_yy + extra_yy
        P_xx, P_yy = P_xx + n * extra_xx, P_yy + n * extra_yy
        energy = energy + 0.5 * (extra_xx + extra_yy)
    return {"density": np.where(empty, 0.0, n), "ux": ux, "uy": uy, "T_xx": T_xx,
            "T_yy": T_yy, "P_xx": P_xx, "P_yy": P_yy, "P_xy": P_xy, "energy": energy,
            "energy_flux": flux, "q_x": q_x}


# ---------------------------------------------------------------- fronts

def _smooth(a, size=3):
    """Running mean over `size` bins along the last axis (NaN taken as 0)."""
    return uniform_filter1d(np.nan_to_num(np.asarray(a, dtype=float)), size, axis=-1,
                            mode="nearest")


def _interpolated_crossing(x, y, i, level):
    """x where y crosses level between bins i and i + 1 (linear)."""
    dy = y[i + 1] - y[i]
    w = 0.5 if dy == 0 else (level - y[i]) / dy
    return float(x[i] + min(max(w, 0.0), 1.0) * (x[i + 1] - x[i]))


def _cubic_crossing(x, y, i, level):
    """x where the cubic through the bins i - 1 ... i + 2 crosses level between bins i and
    i + 1 (the linear crossing where those four are not all there, or the cubic does not
    cross there); x equally spaced."""
    if i < 1 or i + 2 >= y.size or not np.all(np.isfinite(y[i - 1:i + 3])):
        return _interpolated_crossing(x, y, i, level)
    cubic = np.polyfit([-1.0, 0.0, 1.0, 2.0], y[i - 1:i + 3] - level, 3)
    roots = [r.real for r in np.roots(cubic) if abs(r.imag) < 1e-9 and -1e-9 <= r.real <= 1 + 1e-9]
    if not roots:
        return _interpolated_crossing(x, y, i, level)
    linear = _interpolated_crossing(x, y, i, level)
    found = [float(x[i] + r * (x[i + 1] - x[i])) for r in roots]
    return min(found, key=lambda value: abs(value - linear))


def velocity_fronts(x, ux, u_p, x_min):
    """Per block, where the smoothed flow velocity first drops below -u_p / 2 scanning out
    from x_min (the shocked fluid behind is at rest): (nblocks,) positions, NaN if none."""
    s = _smooth(ux)
    fronts = np.full(s.shape[0], np.nan)
    start = int(np.searchsorted(x, x_min))
    for b, row in enumerate(s):
        below = np.flatnonzero(row[start:] < -0.5 * u_p)
        if below.size:
            i = start + below[0]
            fronts[b] = x[i] if i == start else _interpolated_crossing(x, row, i - 1,
                                                                       -0.5 * u_p)
    return fronts


def density_fronts(x, density, middle, guesses):
    """Per block, where the smoothed density crosses `middle` nearest to its guess (the
    velocity front): (nblocks,) positions, NaN where no crossing or no guess."""
    s = _smooth(density)
    fronts = np.full(s.shape[0], np.nan)
    for b, row in enumerate(s):
        if not np.isfinite(guesses[b]):
            continue
        sign = np.sign(row - middle)
        crossings = np.flatnonzero(sign[:-1] * sign[1:] <= 0)
        if crossings.size:
            i = crossings[np.argmin(np.abs(x[crossings] - guesses[b]))]
            fronts[b] = _interpolated_crossing(x, row, i, middle)
    return fronts


def rarefaction_heads(x, ux, u_p):
    """Per block, the detected head of the rarefaction from xhi: scanning from xhi inwards,
    the first bin whose smoothed flow velocity is back below -u_p (1 - HEAD_FRACTION);
    NaN where the whole row is disturbed or none is found."""
    s = _smooth(ux, 5)
    heads = np.full(s.shape[0], np.nan)
    level = -u_p * (1.0 - HEAD_FRACTION)
    for b, row in enumerate(s):
        back = np.flatnonzero(row[::-1] < level)
        if back.size and back[0] > 0:
            heads[b] = x[x.size - 1 - back[0]]
    return heads


# ---------------------------------------------------------------- shock frame

def _lagrange_weights(w):
    """Weights of the cubic through the bins i - 1, i, i + 1, i + 2 at i + w (0 <= w < 1)."""
    return ((-w * (w - 1) * (w - 2) / 6), ((w + 1) * (w - 1) * (w - 2) / 2),
            (-(w + 1) * w * (w - 2) / 2), ((w + 1) * w * (w - 1) / 6))


def shock_frame(x, fields, shifts, valid, grid):
    """Fields of the blocks shifted by `shifts` (xi = x - shift) and interpolated onto grid.

    fields: name -> (nblocks, nbins); valid: (nblocks, nbins) bins to use; x: equally spaced
    bin centres.  The interpolation is the cubic through the four bins around each point
    (linear interpolation would widen a front: by a variance b^2 / 6 averaged over the
    shifts).  Returns name -> (nblocks, ngrid), NaN where a grid point is not inside four
    valid bins."""
    spacing = x[1] - x[0]
    where = (grid[None, :] + shifts[:, None] - x[0]) / spacing
    i = np.floor(where).astype(int)
    w = where - i
    inside = (i >= 1) & (i < x.size - 2)
    i = np.clip(i, 1, x.size - 3)
    rows = np.arange(shifts.size)[:, None]
    ok = inside & valid[rows, i - 1] & valid[rows, i] & valid[rows, i + 1] & valid[rows, i + 2]
    weights = _lagrange_weights(w)
    shifted = {}
    for name, value in fields.items():
        v = sum(weight * value[rows, i + k] for k, weight in zip((-1, 0, 1, 2), weights))
        shifted[name] = np.where(ok & np.isfinite(v), v, np.nan)
    return shifted


def average_blocks(shifted, blocks):
    """(name -> mean over the chosen blocks at each grid point, NaN where none; counts of
    the density's blocks at each grid point)."""
    means = {}
    for name, value in shifted.items():
        chosen = value[blocks]
        count = np.sum(np.isfinite(chosen), axis=0)
        with np.errstate(invalid="ignore"):
            means[name] = np.where(count > 0, np.nansum(chosen, axis=0) / np.maximum(count, 1),
                                   np.nan)
    return means, np.sum(np.isfinite(shifted["density"][blocks]), axis=0)


def plateau(grid, profile, low, high):
    """Mean of a profile over low <= xi <= high where it is defined; NaN if nowhere."""
    keep = (grid >= low) & (grid <= high) & np.isfinite(profile)
    return float(profile[keep].mean()) if keep.any() else float("nan")


# ---------------------------------------------------------------- widths

def _center_index(grid, n):
    """Index next to the crossing of the normalised profile n through 1/2 nearest xi = 0."""
    finite = np.isfinite(n)
    sign = np.sign(np.where(finite, n - 0.5, 0.0))
    crossings = np.flatnonzero((sign[:-1] * sign[1:] <= 0) & finite[:-1] & finite[1:])
    if not crossings.size:
        raise ValueError("the density profile does not cross its midpoint")
    return int(crossings[np.argmin(np.abs(grid[crossings]))])


def width_10_90(grid, density, rho0, rho1):
    """Distance between the 90 % and 10 % levels of the density jump next to the front."""
    n = (density - rho0) / (rho1 - rho0)
    c = _center_index(grid, n)
    i = c
    while i >= 0 and np.isfinite(n[i]) and n[i] < 0.9:
        i -= 1
    j = c + 1
    while j < n.size and np.isfinite(n[j]) and n[j] > 0.1:
        j += 1
    if i < 0 or j >= n.size or not (np.isfinite(n[i]) and np.isfinite(n[j])):
        raise ValueError("the density profile does not reach 90 % and 10 % of its jump "
                         "inside the window")
    behind = _cubic_crossing(grid, n, i, 0.9)
    ahead = _cubic_crossing(grid, n, j - 1, 0.1)
    return ahead - behind


def width_max_gradient(grid, density, rho0, rho1, near):
    """(rho1 - rho0) / max |d rho / d xi| over |xi| <= near (five-point derivative, its
    maximum refined by a parabola through the three points around it)."""
    step = grid[1] - grid[0]
    d = np.full(density.size, np.nan)
    d[2:-2] = (-density[4:] + 8 * density[3:-1] - 8 * density[1:-3] + density[:-4]) / (12 * step)
    slope = np.where((np.abs(grid) <= near) & np.isfinite(d), -d * np.sign(rho1 - rho0), -np.inf)
    k = int(np.argmax(slope))
    if not np.isfinite(slope[k]) or slope[k] <= 0:
        raise ValueError("no density gradient next to the front")
    top = slope[k]
    if 0 < k < slope.size - 1 and np.isfinite(slope[k - 1]) and np.isfinite(slope[k + 1]):
        a, b, c = slope[k - 1], slope[k], slope[k + 1]
        curvature = a - 2 * b + c
        if curvature < 0:
            top = b - (a - c) ** 2 / (8 * curvature)
    return abs(rho1 - rho0) / top


def _tanh(xi, middle, half, center, length):
    return middle - half * np.tanh((xi - center) / length)


def tanh_fit(grid, density, rho0, rho1, guess, fixed_ends=False):
    """(2 l, xi0) of the least-squares fit rho = m - d tanh((xi - xi0) / l) over the defined
    points of the profile; guess: a width to start from; fixed_ends: m and d held at the
    states rho0, rho1 given (otherwise fitted from them)."""
    keep = np.isfinite(density)
    middle, half = 0.5 * (rho0 + rho1), 0.5 * (rho1 - rho0)
    start = (0.0, max(guess / 2.197, 1e-3))
    try:
        if fixed_ends:
            params, _ = curve_fit(lambda xi, c, l: _tanh(xi, middle, half, c, l), grid[keep],
                                  density[keep], p0=start, maxfev=5000)
            center, length = params
        else:
            params, _ = curve_fit(_tanh, grid[keep], density[keep], p0=(middle, half) + start,
                                  maxfev=5000)
            center, length = params[2], params[3]
    except RuntimeError as error:
        raise ValueError(f"the tanh fit failed: {error}") from None
    return 2.0 * abs(length), float(center)


# ---------------------------------------------------------------- one set of blocks

@dataclass(frozen=True)
class _Window:
    """What one set of blocks gives: profiles (name -> grid array, with 'blocks'),
    plateaus ahead and behind (name -> value), gap and widths."""

    profiles: dict
    upstream: dict
    downstream: dict
    gap: float
    ten_ninety: float
    max_gradient: float
    tanh: float
    tanh_center: float


def _analyse_window(shifted, blocks, grid, u_p, h, gap=None):
    """Profiles, plateaus and widths of the chosen blocks (see the module docstring); gap:
    where the plateaus start (None: PLATEAU_GAP_H h, widened to twice the 10-90 % width
    while the window holds that)."""
    means, counts = average_blocks(shifted, blocks)
    profiles = {"density": means["density"], "velocity": means["ux"] + u_p,
                **{name: means[name] for name in PROFILE_FIELDS[2:]}, "blocks": counts}
    edge = float(grid[-1])
    passes = 2 if gap is None else 1
    gap = PLATEAU_GAP_H * h if gap is None else gap
    for _ in range(passes):  # the gap follows the width
        up = {name: plateau(grid, profiles[name], gap, edge) for name in PROFILE_FIELDS}
        down = {name: plateau(grid, profiles[name], -edge, -gap) for name in PROFILE_FIELDS}
        if not (np.isfinite(up["density"]) and np.isfinite(down["density"])):
            raise ValueError("no plateau ahead or behind the front inside the window")
        rho0, rho1 = up["density"], down["density"]
        ten_ninety = width_10_90(grid, profiles["density"], rho0, rho1)
        wider = max(PLATEAU_GAP_H * h, 2.0 * ten_ninety)
        if wider <= gap or wider >= 0.8 * edge:
            break
        gap = wider
    max_gradient = width_max_gradient(grid, profiles["density"], rho0, rho1, gap)
    tanh, center = tanh_fit(grid, profiles["density"], rho0, rho1, ten_ninety)
    return _Window(profiles, up, down, gap, ten_ninety, max_gradient, tanh, center)


def rankine_hugoniot(rho0, rho1, P0, P1, e0, e1, U_s, u_p):
    """(mass, momentum, energy) relative residuals of the jump conditions."""
    mass = rho1 * (U_s - u_p) / (rho0 * U_s) - 1.0
    momentum = (P1 - P0) / (rho0 * U_s * u_p) - 1.0
    energy = (e1 - e0) / (0.5 * (P0 + P1) * (1.0 / rho0 - 1.0 / rho1)) - 1.0
    return mass, momentum, energy


def _spread(values):
    """Jackknife standard error from the leave-one-window-out values (Student-t corrected
    for their number): sqrt((n - 1) / n sum (v_i - mean)^2)."""
    values = np.asarray(values, dtype=float)
    n = values.size
    return float(math.sqrt((n - 1) / n * np.sum((values - values.mean()) ** 2))
                 * stats.student_factor(n))


def _estimate(value, window_values):
    return Estimate(float(value), _spread(window_values))


# ---------------------------------------------------------------- the analysis

def _line_fit(t, x):
    """(intercept, slope, slope error, residuals) of the least-squares line x = a + D t, the
    slope's error scaled by the residuals' blocking ratio (module docstring)."""
    design = np.vstack([np.ones_like(t), t]).T
    params, *_ = np.linalg.lstsq(design, x, rcond=None)
    residuals = x - design @ params
    dof = max(t.size - 2, 1)
    variance = float(residuals @ residuals) / dof
    covariance = variance * np.linalg.inv(design.T @ design)
    error = math.sqrt(covariance[1, 1])
    if residuals.size >= stats.MIN_BLOCKS and np.std(residuals) > 0:
        naive = np.std(residuals, ddof=1) / math.sqrt(residuals.size)
        error *= max(1.0, stats.block_mean(residuals).error / naive)
    return float(params[0]), float(params[1]), error, residuals


def analyse(profiles, energy, p, window=None, windows=WINDOWS):
    """The ShockResult (without the cost fields) of a run's records.

    profiles: Profiles; energy: the energy records (name -> array, ENERGY_COLUMNS) or None;
    p: ShockParams; window: half-width of the shock-frame profiles (length, default
    WINDOW_H h); windows: time windows of the jackknife errors.  Raises RecordError when the
    records hold too few usable blocks.
    """
    d = p.derived
    h, u_p, dt = p.h, p.u_p, p.dt
    window = WINDOW_H * h if window is None else float(window)
    production = profiles.steps > d.equilsteps
    if production.sum() < stats.MIN_BLOCKS:
        raise records.RecordError(f"only {int(production.sum())} production blocks: run longer")
    steps = profiles.steps[production]
    x = profiles.x
    moments = {name: np.asarray(value)[production] for name, value in profiles.moments.items()}
    fields = local_fields(moments, bin_area=p.Ly * p.binwidth)
    t_end = (steps - d.equilsteps) * dt
    t_mid = t_end - 0.5 * p.block

    # the rarefaction's head at each block's end: estimate and detection
    head_estimate = p.Lx - (u_p + d.c0) * t_end
    heads = rarefaction_heads(x, fields["ux"], u_p)
    detected = np.isfinite(heads)
    head_speed_detected = None
    if detected.sum() >= stats.MIN_BLOCKS:
        # a head lost after it was found has merged with the front (or noise hid it): the
        # line through the heads found stands in for it
        slope, intercept = np.polyfit(t_end[detected], heads[detected], 1)
        head_speed_detected = float(-slope)
        lost = ~detected & (np.arange(heads.size) > np.flatnonzero(detected)[0])
        heads = np.where(lost, intercept + slope * t_end, heads)
    head = np.fmin(head_estimate, heads)
    valid = ((x[None, :] >= MIN_WALL_H * h) & (x[None, :] <= head[:, None])
             & (fields["density"] > 0))

    # fronts: by the velocity first, then by the density's midpoint (twice: the plateaus
    # come from the averaged profile)
    guesses = velocity_fronts(x, fields["ux"], u_p, MIN_WALL_H * h)
    middle = 0.5 * (RHO0 + d.rho1)
    grid = np.arange(-round(window / p.binwidth), round(window / p.binwidth) + 1) * p.binwidth
    for _ in range(2):
        fronts = density_fronts(x, fields["density"], middle, guesses)
        usable = (np.isfinite(fronts) & (fronts >= MIN_FRONT_H * h)
                  & (head - fronts >= MIN_AHEAD_H * h))
        chosen = np.flatnonzero(usable)
        if chosen.size < max(stats.MIN_BLOCKS, 2 * MIN_WINDOW_BLOCKS):
            raise records.RecordError(
                f"only {chosen.size} usable blocks (front {MIN_FRONT_H:g} h from the wall and "
                f"{MIN_AHEAD_H:g} h behind the rarefaction's head): run longer, or a longer box")
        a, D, D_error, residuals = _line_fit(t_mid[chosen], fronts[chosen])
        shifted = shock_frame(x, fields, a + D * t_mid, valid, grid)
        whole = _analyse_window(shifted, chosen, grid, u_p, h)
        middle = 0.5 * (whole.upstream["density"] + whole.downstream["density"])

    # the errors: the usable blocks less one time window, for each window (jackknife: each
    # part keeps most blocks, so the late ones that reach far behind the front too)
    count = max(2, min(windows, chosen.size // MIN_WINDOW_BLOCKS))
    parts, slopes = [], []
    for piece in np.array_split(chosen, count):
        keep = np.setdiff1d(chosen, piece)
        slopes.append(np.polyfit(t_mid[keep], fronts[keep], 1)[0])
        try:
            parts.append(_analyse_window(shifted, keep, grid, u_p, h, gap=whole.gap))
        except ValueError:
            continue
    if len(parts) < 2:
        raise records.RecordError(f"fewer than 2 of {count} jackknife parts give a shock "
                                  "profile: run longer")
    # the front wanders on times longer than a few blocks, which the blocking of a short
    # trajectory may miss: the larger of the two errors
    D_error = max(D_error, _spread(slopes))

    U_s = Estimate(D + u_p, D_error)
    up, down = whole.upstream, whole.downstream

    def jumps(w, measured):
        """(U, du) of a window: measured (flow velocities) or the piston's."""
        if not measured:
            return U_s.value, u_p
        return U_s.value - w.upstream["velocity"], w.downstream["velocity"] - w.upstream["velocity"]

    def check(measured):
        U, du = jumps(whole, measured)
        values = rankine_hugoniot(up["density"], down["density"], up["P_xx"], down["P_xx"],
                                  up["energy"], down["energy"], U, du)
        per_window = []
        for w in parts:
            Uw, duw = jumps(w, measured)
            per_window.append(rankine_hugoniot(
                w.upstream["density"], w.downstream["density"], w.upstream["P_xx"],
                w.downstream["P_xx"], w.upstream["energy"], w.downstream["energy"],
                Uw, duw))
        per_window = np.array(per_window)
        speed_errors = [stats.propagate(
            lambda s, k=k: rankine_hugoniot(up["density"], down["density"], up["P_xx"],
                                            down["P_xx"], up["energy"], down["energy"],
                                            s - (U_s.value - U), du)[k],
            [U_s.value], [U_s.error]).error for k in range(3)]
        return RankineHugoniotCheck(U=float(U), du=float(du), **{
            name: Estimate(float(values[k]), math.hypot(_spread(per_window[:, k]),
                                                        speed_errors[k]))
            for k, name in enumerate(("mass", "momentum", "energy"))})

    rh, rh_piston = check(True), check(False)

    def state(side, low, high):
        return ShockState(range=(low, high), **{
            name: _estimate(getattr(whole, side)[name], [getattr(w, side)[name] for w in parts])
            for name in ("density", "velocity", "T_xx", "T_yy", "P_xx", "P_yy", "energy")})

    widths = ShockWidths(
        ten_ninety=_estimate(whole.ten_ninety, [w.ten_ninety for w in parts]),
        max_gradient=_estimate(whole.max_gradient, [w.max_gradient for w in parts]),
        tanh=_estimate(whole.tanh, [w.tanh for w in parts]), tanh_center=whole.tanh_center)

    drift = None
    if energy is not None:
        keep = energy["step"] > d.equilsteps
        if keep.sum() >= 2:
            conserved = energy["etotal"][keep]
            drift = float((conserved[-1] - conserved[0]) / (d.atoms * p.T0))

    def listed(values):
        return [None if not np.isfinite(v) else float(v) for v in values]

    result = ShockResult(
        T0=p.T0, u_p=u_p, Lx=p.Lx, Ly=p.Ly, h=h, dt=dt, binwidth=p.binwidth, block=p.block,
        equil=p.equil, run=p.run, atoms=d.atoms, c0_mean_field=d.c0, U_s_mean_field=d.U_s,
        rho1_mean_field=d.rho1, T1_mean_field=d.T1, U_s=U_s, front_speed=Estimate(D, D_error),
        mach=Estimate(U_s.value / d.c0, U_s.error / d.c0),
        front_wander=float(np.sqrt(np.mean(residuals**2))),
        upstream=state("upstream", whole.gap, float(grid[-1])),
        downstream=state("downstream", -float(grid[-1]), -whole.gap),
        widths=widths, rankine_hugoniot=rh, rankine_hugoniot_piston=rh_piston,
        usable=UsableWindow(t_start=float(t_mid[chosen[0]]), t_end=float(t_mid[chosen[-1]]),
                            blocks=int(chosen.size), windows=len(parts), head_speed=u_p + d.c0,
                            head_speed_detected=head_speed_detected,
                            meeting_time=p.Lx / (U_s.value + d.c0)),
        energy_drift_per_atom=drift, warnings=(),
        profiles={"xi": listed(grid), **{name: listed(whole.profiles[name])
                                         for name in PROFILE_FIELDS},
                  "blocks": [int(c) for c in whole.profiles["blocks"]]},
        trajectory={"t": listed(t_mid), "x_front": listed(fronts),
                    "usable": [int(u) for u in usable], "head": listed(heads)})
    return dataclasses.replace(result, warnings=tuple(checks(p, result)))


def checks(p, r):
    """Warnings that the shock's numbers cannot be trusted as they stand."""
    warnings = p.warnings()
    if r.energy_drift_per_atom is not None and abs(r.energy_drift_per_atom) > MAX_DRIFT_PER_ATOM:
        warnings.append(f"the total energy changed by {r.energy_drift_per_atom:.3g} T0 per atom "
                        "over the production run: the timestep is too large")
    for name in ("mass", "momentum", "energy"):
        residual = getattr(r.rankine_hugoniot, name)
        if abs(residual.value) > max(MAX_RESIDUAL, 3 * residual.error):
            warnings.append(f"the {name} jump condition misses by {residual.value:+.3g} "
                            f"(+/- {residual.error:.2g}): the plateaus are not steady, or the "
                            "window reaches the wall's layer or the rarefaction")
    if abs(r.upstream.velocity.value) > 0.05 * p.u_p:
        warnings.append(f"the fluid ahead moves at {r.upstream.velocity.value:+.3g} in the frame "
                        "of the stream: the upstream plateau is disturbed (precursor, "
                        "rarefaction)")
    if r.upstream.range[0] < 1.99 * r.widths.ten_ninety.value:
        warnings.append(f"the plateaus start {r.upstream.range[0]:.3g} from the front, within "
                        f"twice its 10-90 % width {r.widths.ten_ninety.value:.3g}: they hold "
                        "the front's tails (analyse_folder's window widens them where the "
                        "records reach further)")
    if r.front_wander > r.widths.ten_ninety.value:
        warnings.append(f"the front wanders by {r.front_wander:.3g} about its fitted line, more "
                        f"than its 10-90 % width {r.widths.ten_ninety.value:.3g}: the shock is "
                        "not steady in the usable blocks")
    return warnings


# ---------------------------------------------------------------- the front against its end states

@dataclass(frozen=True, kw_only=True)
class JumpWidths:
    """The widths of a shock-frame density profile measured against the end states of the
    jump instead of the plateaus next to the front (length): rho0 = RHO0, the fluid ahead as
    the deck made it, and rho1 = rho0 U_s / (U_s - u_p), the mass balance with the measured
    shock speed and the piston's velocity jump.  The plateaus of a window narrower than the
    front's tails (the precursor ahead, the slow rise behind) hold part of the front, and
    widths measured between them shrink with the window; these do not, as long as the
    profile reaches 10 % and 90 % of the jump inside it (ten_ninety None where it does not).
    tanh: 2 l of the fit with its ends held at rho0, rho1."""

    rho0: float
    rho1: float
    ten_ninety: Optional[float]
    max_gradient: float
    tanh: float


def jump_widths(result, U_s=None):
    """The JumpWidths of a ShockResult's density profile; the maximum gradient is sought
    over the same |xi| as the result's (its plateaus' gap).  U_s: the shock speed of the mass
    balance (default the result's; a short time window's own speed is noisy, d rho1 / d U_s
    = -u_p / (U_s - u_p)^2, about -1 at u_p = 1: the whole run's is the better one)."""
    grid = np.array(result.profiles["xi"], dtype=float)
    density = np.array([np.nan if v is None else v for v in result.profiles["density"]])
    U_s = result.U_s.value if U_s is None else float(U_s)
    rho1 = RHO0 * U_s / (U_s - result.u_p)
    try:
        ten_ninety = width_10_90(grid, density, RHO0, rho1)
    except ValueError:
        ten_ninety = None
    max_gradient = width_max_gradient(grid, density, RHO0, rho1, result.upstream.range[0])
    tanh, _ = tanh_fit(grid, density, RHO0, rho1, result.widths.tanh.value, fixed_ends=True)
    return JumpWidths(rho0=RHO0, rho1=float(rho1), ten_ninety=ten_ninety,
                      max_gradient=float(max_gradient), tanh=float(tanh))


# ---------------------------------------------------------------- the front in time

@dataclass(frozen=True)
class TimeWindow:
    """The shock of one time window of the production: t_from, t_to (time after the stream
    started); result: the ShockResult of the blocks ending inside it (its own trajectory
    line, plateaus and jackknife), or None and why in error."""

    t_from: float
    t_to: float
    result: Optional[ShockResult]
    error: Optional[str] = None


def blocks_between(profiles, p, t_from, t_to):
    """The Profiles of the equilibration's blocks and of the production blocks that end in
    (t_from, t_to] (time after the stream started)."""
    d = p.derived
    keep = (profiles.steps <= d.equilsteps) | (
        (profiles.steps > d.equilsteps + round(t_from / p.dt))
        & (profiles.steps <= d.equilsteps + round(t_to / p.dt)))
    return Profiles(steps=profiles.steps[keep], x=profiles.x,
                    moments={name: value[keep] for name, value in profiles.moments.items()})


def analyse_in_windows(profiles, p, edges, window=None):
    """The TimeWindow of each consecutive pair of edges (time after the stream started),
    each analysed on its own (analyse, without the energy records); window: the profiles'
    half-width, as analyse's."""
    found = []
    for low, high in zip(edges[:-1], edges[1:]):
        try:
            result = analyse(blocks_between(profiles, p, low, high), None, p, window=window)
        except (records.RecordError, ValueError) as error:
            found.append(TimeWindow(float(low), float(high), None, str(error)))
            continue
        found.append(TimeWindow(float(low), float(high), result))
    return tuple(found)


# ---------------------------------------------------------------- behind and ahead of the front

@dataclass(frozen=True, kw_only=True)
class Anisotropy:
    """T_xx - T_yy of the shock-frame profiles.

    peak: the largest T_xx - T_yy within the front (energy), at xi = peak_at (length); peak_ratio:
    (T_xx / T_yy - 1) there; downstream: its mean over the downstream plateau; decay_length:
    l of the fit T_xx - T_yy = A exp((xi - peak_at) / l) + B behind the peak (xi from
    -window to peak_at; length; None where the fit fails); decay_time: l / w1, w1 = U - du the
    speed at which the shocked fluid leaves the front (time units)."""

    peak: float
    peak_at: float
    peak_ratio: float
    downstream: float
    decay_length: Optional[float]
    decay_time: Optional[float]


def anisotropy(result):
    """The Anisotropy of a ShockResult's profiles."""
    xi = np.array(result.profiles["xi"], dtype=float)
    get = lambda name: np.array([np.nan if v is None else v for v in result.profiles[name]],
                                dtype=float)
    T_xx, T_yy = get("T_xx"), get("T_yy")
    delta = T_xx - T_yy
    near = np.isfinite(delta) & (np.abs(xi) <= max(2.0 * result.widths.ten_ninety.value,
                                                   2.0 * result.h))
    k = int(np.flatnonzero(near)[np.argmax(delta[near])])
    low, high = result.downstream.range
    plateau_mask = (xi >= low) & (xi <= high) & np.isfinite(delta)
    downstream = float(delta[plateau_mask].mean()) if plateau_mask.any() else float("nan")
    behind = (xi <= xi[k]) & np.isfinite(delta)
    length = time = None
    if behind.sum() >= 6:
        x, y = xi[behind] - xi[k], delta[behind]
        try:
            params, _ = curve_fit(lambda s, a, lam, b: a * np.exp(s / lam) + b, x, y,
                                  p0=(delta[k] - downstream, max(result.widths.ten_ninety.value
                                                                 / 2, 1.0), downstream),
                                  maxfev=5000)
            if params[1] > 0 and params[0] > 0 and params[1] < -x.min():
                length = float(params[1])
                w1 = result.rankine_hugoniot.U - result.rankine_hugoniot.du
                time = length / w1 if w1 > 0 else None
        except RuntimeError:
            pass
    return Anisotropy(peak=float(delta[k]), peak_at=float(xi[k]),
                      peak_ratio=float(T_xx[k] / T_yy[k] - 1.0), downstream=downstream,
                      decay_length=length, decay_time=time)


@dataclass(frozen=True, kw_only=True)
class Precursor:
    """How far ahead of the front (xi = 0, the density's midpoint) a field of the shock-frame
    profiles stays above the fluid ahead: per field (density, T_xx, T_yy), reach: the first xi
    > 0 where the excess over the baseline falls below NOISE_SIGMAS sigma (length; None if it
    stays above to the edge); baseline and sigma: the mean and standard deviation of the
    profile over the far half of the window ahead (xi from edge / 2 to the edge); the
    excess at one 10-90 % width ahead (xi = w), over the baseline."""

    field: str
    reach: Optional[float]
    baseline: float
    sigma: float
    excess_at_width: float


NOISE_SIGMAS = 2.0


def precursor(result, fields=("density", "T_xx", "T_yy")):
    """The Precursor of each field of a ShockResult's profiles (a tuple)."""
    xi = np.array(result.profiles["xi"], dtype=float)
    edge = float(xi[-1])
    width = result.widths.ten_ninety.value
    found = []
    for name in fields:
        y = np.array([np.nan if v is None else v for v in result.profiles[name]], dtype=float)
        far = (xi >= edge / 2) & np.isfinite(y)
        baseline, sigma = float(y[far].mean()), float(y[far].std(ddof=1))
        sign = 1.0 if name != "density" or result.downstream.density.value > baseline else -1.0
        ahead = np.flatnonzero((xi > 0) & np.isfinite(y))
        reach = None
        for i in ahead:
            if sign * (y[i] - baseline) < NOISE_SIGMAS * sigma:
                reach = float(xi[i])
                break
        at = int(np.argmin(np.abs(xi - width)))
        found.append(Precursor(field=name, reach=reach, baseline=baseline, sigma=sigma,
                               excess_at_width=float(y[at] - baseline)))
    return tuple(found)


EDGE_FRACTION = 0.1        # the precursor's edge: its anisotropy down to this part of its peak
EDGE_GROUP_BLOCKS = 10     # blocks averaged for one edge
EDGE_COARSE_LENGTH = 30.0  # bins averaged over this length for the edge (length)
RUNAWAY_SIGMA = 2.0        # an edge faster than the front by this many errors runs away
EDGE_MIN_PEAK = 0.1        # no precursor where the anisotropy's peak is below this times T0
EDGE_MIN_GROUPS = 6        # groups with an edge in the later half needed for the speeds


@dataclass(frozen=True, kw_only=True)
class PrecursorEdge(_JSONResult):
    """How far ahead of the front the fast particles reach, in the lab frame (x from the wall).

    The shock-frame profiles cannot show a precursor longer than their window, and one that
    grows with time has no shock-frame profile at all; this follows it block by block.  Per
    group of EDGE_GROUP_BLOCKS production blocks (t: the group's middle, time after the
    stream started): front, where the flow velocity first drops below -u_p / 2 scanning out
    from the wall (velocity_fronts, mean over the group); peak, the largest T_xx - T_yy
    (energy) of the group's mean profile averaged over EDGE_COARSE_LENGTH, ahead of the wall
    and behind the rarefaction's head; edge, the first x past the peak where that falls below
    EDGE_FRACTION of the peak (NaN where it does not before the head, where it meets the head,
    or where the peak is below EDGE_MIN_PEAK T0: no precursor).
    front_speed and edge_speed: lab speeds (length per time unit) of straight lines through
    the groups with an edge from half the time of the last such group on (the precursor forms
    first; later its edge meets the rarefaction), at least EDGE_MIN_GROUPS of them, the
    slope's error scaled for correlated residuals as the trajectory's; length_growth:
    edge_speed - front_speed; runaway: length_growth above RUNAWAY_SIGMA of its error, the
    precursor growing while the box lasts."""

    T0: float
    u_p: float
    Lx: int
    Ly: int
    t: tuple
    front: tuple
    edge: tuple
    peak: tuple
    front_speed: Estimate
    edge_speed: Estimate
    length_growth: Estimate
    runaway: bool


def _coarse(x, y, length):
    """(x, y) averaged over consecutive bins of about `length`."""
    k = max(1, int(round(length / float(x[1] - x[0]))))
    n = (x.size // k) * k
    return x[:n].reshape(-1, k).mean(axis=1), y[:n].reshape(-1, k).mean(axis=1)


def precursor_edge(profiles, p, group=EDGE_GROUP_BLOCKS, coarse=EDGE_COARSE_LENGTH,
                   fraction=EDGE_FRACTION):
    """The PrecursorEdge of a run's profile records (Profiles, ShockParams p).  Raises
    RecordError with fewer than EDGE_MIN_GROUPS groups with an edge in the later half."""
    d = p.derived
    production = profiles.steps > d.equilsteps
    steps = profiles.steps[production]
    fields = local_fields({name: np.asarray(value)[production]
                           for name, value in profiles.moments.items()})
    x = profiles.x
    t_mid = (steps - d.equilsteps) * p.dt - 0.5 * p.block
    # the head: the nearer of the mean-field estimate and the detected one (as analyse's)
    detected = rarefaction_heads(x, fields["ux"], p.u_p)
    heads = np.fmin(p.Lx - (p.u_p + d.c0) * (t_mid + 0.5 * p.block),
                    np.where(np.isfinite(detected), detected, np.inf))
    fronts = velocity_fronts(x, fields["ux"], p.u_p, MIN_WALL_H * p.h)
    rows = []
    for start in range(0, steps.size - group + 1, group):
        members = slice(start, start + group)
        front, head = float(np.nanmean(fronts[members])), float(np.min(heads[members]))
        if not math.isfinite(front) or front < MIN_FRONT_H * p.h or head <= front:
            continue
        with warnings.catch_warnings():  # bins empty in every block of the group stay NaN
            warnings.simplefilter("ignore", RuntimeWarning)
            excess = np.nanmean(fields["T_xx"][members] - fields["T_yy"][members], axis=0)
        xc, ac = _coarse(x, excess, coarse)
        inside = (xc >= MIN_WALL_H * p.h) & (xc < head) & np.isfinite(ac)
        if not inside.any():
            continue
        k = int(np.argmax(np.where(inside, ac, -np.inf)))
        below = np.flatnonzero(inside[k:] & (ac[k:] < fraction * ac[k]))
        edge = (float(xc[k + below[0]]) if below.size and ac[k] >= EDGE_MIN_PEAK * p.T0
                else float("nan"))
        if math.isfinite(edge) and edge >= head - coarse:
            edge = float("nan")  # merged with the rarefaction
        rows.append((float(t_mid[members].mean()), front, edge, float(ac[k])))
    t, front, edge, peak = (np.array(column) for column in zip(*(rows or [(0.0,) * 4])))
    found = np.isfinite(edge)
    later = found & (t >= 0.5 * (t[found].max() if found.any() else 0.0))
    if later.sum() < EDGE_MIN_GROUPS:
        raise records.RecordError(f"only {int(later.sum())} groups of {group} blocks with a "
                                  f"precursor edge in the later half (at least "
                                  f"{EDGE_MIN_GROUPS}): run longer")
    _, front_speed, front_error, _ = _line_fit(t[later], front[later])
    _, edge_speed, edge_error, _ = _line_fit(t[later], edge[later])
    growth = Estimate(edge_speed - front_speed, math.hypot(edge_error, front_error))
    return PrecursorEdge(
        T0=p.T0, u_p=p.u_p, Lx=p.Lx, Ly=p.Ly, t=tuple(t.tolist()), front=tuple(front.tolist()),
        edge=tuple(edge.tolist()), peak=tuple(peak.tolist()),
        front_speed=Estimate(front_speed, front_error), edge_speed=Estimate(edge_speed, edge_error),
        length_growth=growth, runaway=bool(growth.value > RUNAWAY_SIGMA * growth.error))


@dataclass(frozen=True, kw_only=True)
class VelocityDistribution:
    """f(v_x) of the atoms in a slab xi_low <= xi < xi_high of the shock frame (xi > 0 ahead),
    v_x in the frame of the fluid ahead (v_x + u_p): the dumped atoms of the frames inside the
    usable blocks' time window.

    samples: atoms counted; frames; mean, T_xx (variance), skewness, excess kurtosis;
    bimodality: Sarle's coefficient (skew^2 + 1) / (kurtosis + 3 (n - 1)^2 / ((n - 2)(n - 3)))
    (5/9 for a uniform, above it bimodal or heavy-skewed; 1/3 for a Gaussian); modes: local
    maxima of the histogram, 3-bin smoothed, that stand above the minimum between them by
    more than twice its Poisson error; mixture: the weight w of the downstream Maxwellian in
    w M(u1, T1_xx) + (1 - w) M(u0, T0_xx) from the mean (Mott-Smith), the plateaus' u and
    T_xx; chi2_gauss, chi2_mixture: chi^2 per bin of the histogram against the Gaussian of
    the sample's mean and variance and against that mixture; edges, density: the histogram."""

    xi_low: float
    xi_high: float
    samples: int
    frames: int
    mean: float
    T_xx: float
    skewness: float
    kurtosis: float
    bimodality: float
    modes: int
    mixture: float
    chi2_gauss: float
    chi2_mixture: float
    edges: tuple[float, ...]
    density: tuple[float, ...]


def read_dump_frames(path):
    """(step, array of rows) of each complete frame of a dump of x vx vy."""
    frames = []
    with open(path) as handle:
        lines = handle.read().split("\n")
    i = 0
    while i + 9 <= len(lines) and lines[i] == "ITEM: TIMESTEP":
        step, natoms = int(lines[i + 1]), int(lines[i + 3])
        body = lines[i + 9:i + 9 + natoms]
        if len(body) < natoms or (body and not body[-1].strip()):
            break
        frames.append((step, np.loadtxt(body, ndmin=2) if natoms else np.zeros((0, 3))))
        i += 9 + natoms
    return frames


def _maxwellian(v, mean, T):
    return np.exp(-(v - mean) ** 2 / (2 * T)) / math.sqrt(2 * math.pi * T)


def _count_modes(counts):
    """Local maxima of the 3-bin smoothed counts separated by a dip deeper than twice its
    Poisson error below the lower of the two."""
    s = np.convolve(counts, np.ones(3) / 3, mode="same")
    peaks = [i for i in range(1, s.size - 1) if s[i] > s[i - 1] and s[i] >= s[i + 1]
             and s[i] > 0]
    kept = []
    for i in peaks:
        if not kept:
            kept.append(i)
            continue
        dip = s[kept[-1]:i + 1].min()
        if min(s[kept[-1]], s[i]) - dip > 2 * math.sqrt(max(dip, 1.0) / 3):
            kept.append(i)
        elif s[i] > s[kept[-1]]:
            kept[-1] = i
    return len(kept)


def velocity_distribution(folder, result, slabs, bins=60):
    """The VelocityDistribution of each (xi_low, xi_high) of slabs from the dumps
    (traj.<start>.lammpstrj, dump_every > 0) of a run folder and its ShockResult; the front at
    the line fitted to the usable blocks' fronts (the analysis's x_f(t) = a + D t)."""
    folder = Path(folder)
    p, _ = read_params(folder, ShockParams, "shock")
    d = p.derived
    t = np.array(result.trajectory["t"], dtype=float)
    x = np.array([np.nan if v is None else v for v in result.trajectory["x_front"]])
    use = np.array(result.trajectory["usable"], dtype=bool) & np.isfinite(x)
    D, a = np.polyfit(t[use], x[use], 1)
    t_low, t_high = result.usable.t_start, result.usable.t_end
    frames = []
    for _, path in segment_files(folder, "traj"):
        frames.extend(read_dump_frames(path))
    seen, chosen = set(), []
    for step, rows in frames:
        time = (step - d.equilsteps) * p.dt
        if step in seen or not (t_low <= time <= t_high) or rows.size == 0:
            continue
        seen.add(step)
        chosen.append((time, rows))
    if not chosen:
        raise records.RecordError(f"{folder}: no dumped atoms in the usable blocks' time "
                                  "(run with dump_every > 0)")
    u0, u1 = result.upstream.velocity.value, result.downstream.velocity.value
    T0x, T1x = result.upstream.T_xx.value, result.downstream.T_xx.value
    found = []
    for low, high in slabs:
        v = np.concatenate([rows[:, 1][(rows[:, 0] - (a + D * time) >= low)
                                       & (rows[:, 0] - (a + D * time) < high)]
                            for time, rows in chosen]) + p.u_p
        found.append(distribution(v, (u0, T0x), (u1, T1x), bins=bins, xi_low=low,
                                  xi_high=high, frames=len(chosen)))
    return tuple(found)


def distribution(v, ahead, behind, bins=60, xi_low=float("nan"), xi_high=float("nan"),
                 frames=0):
    """The VelocityDistribution of velocities v (frame of the fluid ahead); ahead, behind:
    (u, T_xx) of the plateaus, for the histogram's range and the mixture."""
    (u0, T0x), (u1, T1x) = ahead, behind
    v = np.asarray(v, dtype=float)
    n = v.size
    if n < 10:
        raise ValueError(f"only {n} atoms in the slab {xi_low:g} <= xi < {xi_high:g}")
    mean, var = float(v.mean()), float(v.var())
    c = (v - mean) / math.sqrt(var)
    skew, kurt = float(np.mean(c**3)), float(np.mean(c**4) - 3.0)
    sarle = (skew**2 + 1) / (kurt + 3 * (n - 1) ** 2 / ((n - 2) * (n - 3)))
    lo = min(u0 - 4 * math.sqrt(T0x), u1 - 4 * math.sqrt(T1x))
    hi = max(u0 + 4 * math.sqrt(T0x), u1 + 4 * math.sqrt(T1x))
    counts, edges = np.histogram(v, bins=bins, range=(lo, hi))
    width = edges[1] - edges[0]
    centres = 0.5 * (edges[1:] + edges[:-1])
    w = min(max((mean - u0) / (u1 - u0), 0.0), 1.0)
    gauss = n * width * _maxwellian(centres, mean, var)
    mixture = n * width * (w * _maxwellian(centres, u1, T1x)
                           + (1 - w) * _maxwellian(centres, u0, T0x))
    ok = counts > 0

    def chi2(model):
        return float(np.sum((counts[ok] - model[ok]) ** 2 / counts[ok]) / ok.sum())

    return VelocityDistribution(
        xi_low=float(xi_low), xi_high=float(xi_high), samples=int(n), frames=int(frames),
        mean=mean, T_xx=var, skewness=skew, kurtosis=kurt, bimodality=float(sarle),
        modes=_count_modes(counts), mixture=float(w), chi2_gauss=chi2(gauss),
        chi2_mixture=chi2(mixture), edges=tuple(float(e) for e in edges),
        density=tuple(float(c) for c in counts / (n * width)))


# ---------------------------------------------------------------- run folders

def read_profiles(folder, blocksteps):
    """The merged profile records of a run folder as Profiles (records' merge rule)."""
    def reader(path, until):
        steps, x, values = records.read_chunks(path, PROFILE_COLUMNS, until)
        return steps, values, x
    pieces = [piece for piece in records._merged(folder, "profile", reader) if piece[0].size]
    if not pieces:
        raise records.RecordError(f"{folder}: the profile records hold no complete block")
    x = pieces[0][2]
    for piece in pieces[1:]:
        if piece[2].shape != x.shape or not np.allclose(piece[2], x):
            raise records.RecordError(f"{folder}: profile bins differ between segments")
    steps = np.concatenate([piece[0] for piece in pieces]).astype(np.int64)
    values = np.concatenate([piece[1] for piece in pieces])
    records._check_contiguous(folder, "profile", steps, blocksteps)
    return Profiles(steps=steps, x=x, moments={name: values[:, :, k]
                                               for k, name in enumerate(PROFILE_COLUMNS)})


def load_folder(folder):
    """(profiles, energy, p, meta) of an inputs/shock.in output folder."""
    p, meta = read_params(folder, ShockParams, "shock")
    d = p.derived
    profiles = read_profiles(folder, d.blocksteps)
    energy = records.read_series(folder, "energy", ENERGY_COLUMNS, d.blocksteps)
    return profiles, energy, p, meta


def analyse_folder(folder, write=False, window=None, windows=WINDOWS):
    """Analyse an output folder; with write=True also write <folder>/shock.json."""
    profiles, energy, p, meta = load_folder(folder)
    result = dataclasses.replace(
        analyse(profiles, energy, p, window=window, windows=windows),
        wall_seconds=meta.get("wall_seconds"),
        core_seconds=round(core_seconds(meta), 3),
        mpi_ranks=tuple(sorted({s["mpi_ranks"] for s in meta.get("segments", [])})),
        kernels=kernels([meta]) or None)
    if write:
        result.write(Path(folder) / runfolder.RESULT_FILES["shock"])
    return result


def summary_line(result):
    """One line of a ShockResult: U_s, Mach, the widths and the Rankine-Hugoniot residuals."""
    r = result
    w, rh = r.widths, r.rankine_hugoniot
    return (f"shock: U_s = {r.U_s} (Mach {r.mach.value:.3g} against mean-field c0 "
            f"{r.c0_mean_field:.4g}), rho1 = {r.downstream.density}; widths 10-90 "
            f"{w.ten_ninety}, max-gradient {w.max_gradient}, tanh {w.tanh}; Rankine-Hugoniot "
            f"residuals mass {rh.mass.value:+.3f}, momentum {rh.momentum.value:+.3f}, energy "
            f"{rh.energy.value:+.3f}; T0={r.T0:g} u_p={r.u_p:g} Lx x Ly = {r.Lx} x {r.Ly}, "
            f"t {r.usable.t_start:g}-{r.usable.t_end:g} ({r.usable.blocks} blocks)")


# ---------------------------------------------------------------- points files

# columns of an inputs/shock.in points file: required, and optional (empty or absent: the
# deck's default)
SHOCK_POINT_COLUMNS = ("T0", "u_p", "Lx", "run")
SHOCK_OPTIONAL_COLUMNS = ("Ly", "seed", "dt", "equil", "h", "binwidth", "sample", "block",
                          "restart_every", "dump_every", "skin")


def shock_point(row):
    """The PointSpec of a row of an inputs/shock.in points file: SHOCK_POINT_COLUMNS and any
    of SHOCK_OPTIONAL_COLUMNS; named T<T0>_up<u_p>_Lx<Lx>_seed<seed> (with _Ly<Ly> where Ly is
    not the deck's default), its folder
    T<T0>_up<u_p>_Lx<Lx>_Ly<Ly>_seed<seed> (with _dt<dt> where the row gives dt)."""
    missing = [name for name in SHOCK_POINT_COLUMNS if not row.get(name)]
    if missing:
        raise ValueError(f"shock point {row} has no {', '.join(missing)}")
    variables = {name: row[name] for name in SHOCK_POINT_COLUMNS + SHOCK_OPTIONAL_COLUMNS
                 if row.get(name)}
    defaults = ShockParams.defaults()
    Ly, seed = variables.get("Ly", defaults["Ly"]), variables.get("seed", defaults["seed"])
    name = f"T{row['T0']}_up{row['u_p']}_Lx{row['Lx']}_seed{seed}"
    if int(Ly) != int(defaults["Ly"]):
        name += f"_Ly{Ly}"
    folder = f"T{row['T0']}_up{row['u_p']}_Lx{row['Lx']}_Ly{Ly}_seed{seed}"
    if row.get("dt"):
        folder += f"_dt{row['dt']}"
    return PointSpec(name, variables, folder,
                     {"T0": row["T0"], "u_p": row["u_p"], "Lx": row["Lx"], "Ly": str(Ly),
                      "seed": str(seed)})
