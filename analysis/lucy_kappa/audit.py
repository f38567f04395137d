"""Audit of the optional trajectory dump of inputs/kappa.in, read through MDAnalysis.

Run with ``-var dump_every K`` the deck writes, for each run segment, a custom
dump ``traj.<start>.lammpstrj`` (columns ``id type x y z vx vy vz``, sorted by
id, a frame every K steps).  This module checks two things the block records
cannot show directly:

confinement   every atom stays in its strip for the whole run (the elastic
              walls of fix reflect/internal); the strip of an atom is the one
              it was created in at step 0;
profile       the kinetic-temperature profile rebuilt from the frames agrees
              with the fix ave/chunk profile (records.read_profile) over the
              same production blocks.  With dump_every == sample the frames of
              a block are exactly the ave/chunk samples and the two agree to
              the dump's precision, block by block; otherwise statistically.

Segments are merged by the rule of the records (segments.kept): a segment
starting at step S supersedes every frame after S of earlier files.

Units are the Lucy fluid's reduced units (m = k = 1, density 1, lengths in
lattice spacings, time in units of the deck's dt * steps).

MDAnalysis 2.4 (DumpReader, format="LAMMPSDUMP") facts this module relies on,
all checked on Debian's python3-mdanalysis 2.4.2:
- it converts no units for dump files: the reader's ``units`` are all None, so
  ``convert_units`` has no effect and values come back as dumped (LAMMPS lj
  units here), not rescaled as if they were "real" units;
- positions and velocities are stored as float32: a dumped decimal comes back
  as the nearest float32 (the deck's %g dumps carry 6 significant digits,
  which float32 reproduces exactly when printed again with %.6g);
- positions are translated so that the box's lower corner is the origin
  (x - xlo, y - ylo, z - zlo); the deck's box has xlo = ylo = 0, so x and y
  are unchanged (z is shifted by +0.5 and not used);
- ``lammps_coordinate_convention="unscaled"`` reads the x y z columns as they
  are, i.e. wrapped positions without image flags;
- ``ts.time`` is the frame index times a default dt of 1, not the step: the
  step is ``ts.data["step"]``;
- frames are located by counting lines (n_atoms + 9 per frame), so a truncated
  file or a change of the atom count is not reported clearly by MDAnalysis;
  the dumps' parser (lammps_output.DumpFile) checks their structure first.
"""

import dataclasses
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple, Optional

import numpy as np

from .params import KappaParams
from . import records
from .lammps_output import Defect, DumpFile, RecordError
from .meta import read_params
from .segments import kept, segments
from .stats import MIN_BLOCKS, ratio_of_means

STRIPS = ("cold", "newt1", "hot", "newt2")
_REQUIRED_COLUMNS = ("id", "x", "y", "vx", "vy")


class Frames(NamedTuple):
    """Merged trajectory frames.

    steps: (nframes,) int64 timesteps.
    positions: (nframes, natoms, 2) x, y in lattice spacings, relative to the
        box's lower corner (= the deck's box coordinates), wrapped as dumped.
    velocities: (nframes, natoms, 2) vx, vy in reduced units (m = k = 1).
    box: (2,) box lengths Lx, Ly in lattice spacings.
    """

    steps: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray
    box: np.ndarray


class TemperatureProfile(NamedTuple):
    """Kinetic temperature along x.

    x: (nbins,) bin centres, lattice spacings.
    temperature: (nbins,) count-weighted mean of (vx^2 + vy^2) / 2, energy
        units (k = 1); NaN in bins that were always empty.
    error: (nbins,) block-averaging standard error of temperature (NaN where
        temperature is NaN).
    count: (nbins,) mean number of atoms in the bin per frame (or sample).
    """

    x: np.ndarray
    temperature: np.ndarray
    error: np.ndarray
    count: np.ndarray


@dataclass(frozen=True)
class ProfileAgreement:
    """How two TemperatureProfiles agree over the bins where both are defined
    (compare_profiles).

    bins: bins compared; max_abs_dT: max |dT| (energy units); max_rel_dT: max |dT| / T;
    max_dT_over_sigma: max |dT| / sigma, sigma = sqrt(error_a^2 + error_b^2); chi2_per_bin:
    the mean of (dT / sigma)^2.
    """

    bins: int
    max_abs_dT: float
    max_rel_dT: float
    max_dT_over_sigma: float
    chi2_per_bin: float


@dataclass(frozen=True)
class ProductionAgreement(ProfileAgreement):
    """The production profile of the frames against that of ave/chunk: production_blocks
    and production_frames compared, after equil (time units)."""

    production_blocks: int
    production_frames: int
    equil: float


@dataclass(frozen=True)
class EdgeFreeAgreement(ProfileAgreement):
    """The production comparison without the bins_edge_ambiguous bins next to an edge that
    an edge-rounded position lies on (ambiguous_bins)."""

    bins_edge_ambiguous: int


@dataclass(frozen=True)
class ExactComparison:
    """The block-by-block check of the frames against ave/chunk (exact_block_comparison).

    blocks: blocks whose frames are exactly the ave/chunk samples; cells: (block, bin)
    cells compared; cells_edge_ambiguous: cells left out (bin_edge_atoms); count_mismatches:
    compared cells whose atom counts differ (should be 0); max_rel_dT over the compared
    non-empty cells, max_rel_dT_all including the left-out ones; production: the
    production comparison free of edge rounding (audit_folder sets it).
    """

    blocks: int
    cells: int
    cells_edge_ambiguous: int
    count_mismatches: int
    max_rel_dT: float
    max_rel_dT_all: float
    production: Optional[EdgeFreeAgreement] = None


@dataclass(frozen=True)
class Audit:
    """The audit of a run folder's trajectory (audit_folder).

    folder; dump_every, sample: steps between frames and between ave/chunk samples;
    frames, atoms, first_step, last_step of the merged trajectory; dump_segments: start
    steps of the dump files; box: (Lx, Ly), lattice spacings; strips_from_step: the frame
    that assigns the atoms to strips; atoms_per_strip, escapes (frame, atom pairs outside
    their strip), max_excursion (lattice spacings): strip name -> value, with their totals;
    profile: the production profile comparison; exact: the block-by-block comparison, or
    None when no block's frames are the ave/chunk samples.
    """

    folder: str
    dump_every: int
    sample: int
    frames: int
    atoms: int
    first_step: int
    last_step: int
    dump_segments: tuple
    box: tuple
    strips_from_step: int
    atoms_per_strip: dict
    escapes: dict
    escapes_total: int
    max_excursion: dict
    max_excursion_total: float
    profile: ProductionAgreement
    exact: Optional[ExactComparison]

    def as_dict(self):
        """The audit as a JSON-ready dict (lucy-kappa audit prints it)."""
        return dataclasses.asdict(self)


# ---------------------------------------------------------------- reading

def _scan_dump(path):
    """Structure of a dump file, as its parser (lammps_output.DumpFile) reads it.

    Returns (steps of the complete frames (list of int), natoms, truncated,
    columns of the first frame).  truncated is True when the file ends in an
    incomplete frame (killed while writing).  Raises RecordError for an empty
    or malformed file or a change of the atom count.
    """
    if path.stat().st_size == 0:
        raise RecordError(f"{path}: empty dump file")
    dump = DumpFile(path)
    complete, natoms, columns, truncated = [], 0, [], dump.ends_cut()
    for frame in dump.records():
        if isinstance(frame, Defect):
            if not frame.cut:
                raise RecordError(frame.text(path))
            truncated = True
            break
        if not complete:
            natoms, columns = len(frame.rows), frame.head[8].decode(errors="replace").split()[2:]
        elif len(frame.rows) != natoms:
            raise RecordError(f"{path}: the number of atoms changes from {natoms} "
                              f"(step {complete[0]}) to {len(frame.rows)} at step {frame.step}")
        complete.append(frame.step)
    missing = [c for c in _REQUIRED_COLUMNS if c not in columns]
    if complete and missing:
        raise RecordError(f"{path}: dump lacks the column(s) {', '.join(missing)} "
                          f"(has: {' '.join(columns)})")
    if any(b <= a for a, b in zip(complete, complete[1:])):
        raise RecordError(f"{path}: timesteps do not increase from frame to frame")
    return complete, natoms, truncated, columns


def _read_segment(path, wanted_steps, complete_steps):
    """(steps, positions, velocities, box, ids) of the chosen frames of one file."""
    import MDAnalysis as mda

    index = np.flatnonzero(np.isin(complete_steps, wanted_steps))
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            universe = mda.Universe(str(path), format="LAMMPSDUMP",
                                    lammps_coordinate_convention="unscaled")
            reader = universe.trajectory
            natoms = universe.atoms.n_atoms
            steps = np.empty(index.size, dtype=np.int64)
            positions = np.empty((index.size, natoms, 2))
            velocities = np.empty((index.size, natoms, 2))
            boxes = np.empty((index.size, 2))
            for j, ts in enumerate(reader[index] if index.size else []):
                if not ts.has_velocities:
                    raise RecordError(f"{path}: frame of step {ts.data['step']} has no velocities")
                steps[j] = ts.data["step"]
                positions[j] = ts.positions[:, :2]
                velocities[j] = ts.velocities[:, :2]
                boxes[j] = ts.dimensions[:2]
            ids = np.asarray(universe.atoms.ids)
    except RecordError:
        raise
    except (ValueError, IndexError, EOFError, OSError) as error:
        raise RecordError(f"{path}: MDAnalysis cannot read it ({error})") from None
    if not np.array_equal(steps, np.asarray(complete_steps)[index]):
        raise RecordError(f"{path}: MDAnalysis found other frames than the file's headers")
    bad = ~(np.isfinite(positions).all(axis=(1, 2)) & np.isfinite(velocities).all(axis=(1, 2)))
    if bad.any():
        raise RecordError(f"{path}: NaN or infinite position or velocity at step "
                          f"{steps[np.argmax(bad)]}")
    return steps, positions, velocities, boxes, np.sort(ids)


def read_frames(folder):
    """Merged frames of all traj.<start>.lammpstrj segments of an output folder.

    A segment starting at step S keeps its frames with S < step <= the next
    segment's start (the first segment keeps its frame at S too); segment
    starts are those of the dump files and of the record files, so frames of
    an interrupted and recomputed stretch are dropped even when the
    recomputing segment wrote no dump.  A truncated last frame is tolerated
    only where it is superseded this way.

    Returns Frames (steps, positions, velocities, box); see Frames for units.
    Raises RecordError naming the file for missing, truncated or inconsistent
    dumps (atom count or ids changing, box changing, no velocities).
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise RecordError(f"{folder}: no such output folder")
    dumps = segments(folder, "traj")
    if not dumps:
        raise RecordError(f"{folder}: no traj.<step>.lammpstrj files "
                          "(run inputs/kappa.in with -var dump_every K)")
    pieces = []
    for k, (path, start, until) in enumerate(dumps):
        complete, natoms, truncated, _ = _scan_dump(path)
        if truncated and (until is None or not complete or complete[-1] < until):
            raise RecordError(f"{path}: the last frame is incomplete (file truncated while "
                              "being written?)")
        steps = np.asarray(complete, dtype=np.int64)
        keep = kept(steps, start, until)
        if k == 0:
            keep |= steps == start  # the initial state: it assigns the atoms to strips
        if keep.any():
            pieces.append((path, natoms) + _read_segment(path, steps[keep], steps))
    if not pieces:
        raise RecordError(f"{folder}: the dump files hold no frame that was not superseded")
    path0, natoms0, _, _, _, _, ids0 = pieces[0]
    for path, natoms, _, _, _, _, ids in pieces[1:]:
        if natoms != natoms0 or not np.array_equal(ids, ids0):
            raise RecordError(f"{path}: the atoms ({natoms}) differ from those of "
                              f"{path0.name} ({natoms0})")
    steps = np.concatenate([p[2] for p in pieces])
    boxes = np.concatenate([p[5] for p in pieces])
    if np.any(np.diff(steps) <= 0):
        raise RecordError(f"{folder}: merged frame steps do not increase")
    if not np.allclose(boxes, boxes[0], rtol=1e-6, atol=0.0):
        raise RecordError(f"{folder}: the box changes during the trajectory")
    return Frames(steps=steps, positions=np.concatenate([p[3] for p in pieces]),
                  velocities=np.concatenate([p[4] for p in pieces]), box=boxes[0].copy())


# ---------------------------------------------------------------- strips

def strip_of_atoms(x0, N):
    """Strip index per atom, 0 cold [0,N], 1 newt1 [N,2N], 2 hot, 3 newt2 [3N,4N].

    x0: (natoms,) x positions in lattice spacings, normally at step 0 where the
    deck's lattice puts atoms at i + 0.5, well inside their strip.  Periodic
    in the box length 4N.  Returns (natoms,) int array.
    """
    x = np.mod(np.asarray(x0, dtype=float), 4.0 * N)
    return np.clip(np.floor(x / N).astype(int), 0, 3)


def confinement(positions, strips, N, Lx):
    """Per strip: (frame, atom) pairs outside their strip and the worst excursion.

    positions: (nframes, natoms, 2) or (nframes, natoms) x; strips: (natoms,)
    from strip_of_atoms; N: strip length and Lx: box length, lattice spacings.
    The distance from the strip centre is taken as the minimum image, so
    positions slightly outside [0, Lx) are handled.
    Returns (escapes (4,) int, max_excursion (4,) float, lattice spacings,
    0 where no atom left the strip).
    """
    x = np.asarray(positions, dtype=float)
    if x.ndim == 3:
        x = x[:, :, 0]
    strips = np.asarray(strips)
    offset = x - (strips + 0.5) * N
    offset -= Lx * np.round(offset / Lx)
    excursion = np.abs(offset) - 0.5 * N
    escapes = np.zeros(4, dtype=int)
    worst = np.zeros(4)
    for s in range(4):
        e = excursion[:, strips == s]
        if e.size:
            escapes[s] = int(np.count_nonzero(e > 0.0))
            worst[s] = max(0.0, float(e.max()))
    return escapes, worst


# ---------------------------------------------------------------- profiles

def _nbins(Lx, binwidth):
    nbins = int(round(Lx / binwidth))
    if nbins < 1 or abs(nbins * binwidth - Lx) > 1e-9 * Lx:
        raise ValueError(f"bin width {binwidth} does not divide the box length {Lx}")
    return nbins


def bin_index(x, Lx, binwidth):
    """x bin of each position as compute chunk/atom bin/1d x lower does it.

    x: array of positions (lattice spacings), box [0, Lx) periodic.  A
    position is wrapped once into the box, binned from 0 and clamped to the
    first and last bin.  Returns int array of x's shape.
    """
    nbins = _nbins(Lx, binwidth)
    x = np.asarray(x, dtype=float)
    x = np.where(x < 0.0, x + Lx, x)
    x = np.where(x >= Lx, x - Lx, x)
    return np.clip(np.floor(x / binwidth).astype(int), 0, nbins - 1)


def bin_edge_atoms(x, Lx, binwidth):
    """Positions that lie on a bin edge to within the dump's rounding.

    A dumped x is LAMMPS's double rounded twice: to the dump's digits (%g:
    6 significant) and then by MDAnalysis to float32.  Rounding is monotonic
    and the deck's edges (multiples of the bin width) are representable, so
    an atom can change bins only if its rounded x lies on an edge, to within
    one float32 spacing (for edges that float32 cannot represent).  Its bin
    in LAMMPS, which bins the unrounded value, is then one of the two bins
    next to the edge.  x in lattice spacings.  Returns (bool array of x's
    shape, int array of the edge index mod nbins, meaningful where True):
    edge k lies between bins k - 1 and k.
    """
    x = np.asarray(x, dtype=float)
    edge = np.round(x / binwidth)
    spacing = np.spacing(np.abs(x).astype(np.float32)).astype(float)
    on_edge = np.abs(x - edge * binwidth) <= spacing
    return on_edge, np.mod(edge.astype(int), _nbins(Lx, binwidth))


def ambiguous_bins(x, Lx, binwidth):
    """Bins whose LAMMPS count may differ from the dump's by edge rounding.

    x: array of dumped x positions (any shape), lattice spacings.  Returns a
    (nbins,) bool mask of the two bins next to every edge that some position
    lies on (bin_edge_atoms).
    """
    nbins = _nbins(Lx, binwidth)
    on_edge, edge = bin_edge_atoms(x, Lx, binwidth)
    mask = np.zeros(nbins, dtype=bool)
    mask[edge[on_edge]] = True
    mask[(edge[on_edge] - 1) % nbins] = True
    return mask


def bin_sums(positions, velocities, Lx, binwidth):
    """Per frame and x bin: atom count and summed kinetic energy (vx^2 + vy^2)/2.

    positions, velocities: (nframes, natoms, 2).  Returns (counts, kinetic),
    each (nframes, nbins); kinetic in energy units (m = 1).
    """
    nbins = _nbins(Lx, binwidth)
    pos = np.asarray(positions, dtype=float)
    vel = np.asarray(velocities, dtype=float)
    nframes = pos.shape[0]
    flat = bin_index(pos[:, :, 0], Lx, binwidth) + nbins * np.arange(nframes)[:, None]
    ke = 0.5 * (vel[:, :, 0] ** 2 + vel[:, :, 1] ** 2)
    size = nframes * nbins
    counts = np.bincount(flat.ravel(), minlength=size).reshape(nframes, nbins)
    kinetic = np.bincount(flat.ravel(), weights=ke.ravel(), minlength=size)
    return counts.astype(float), kinetic.reshape(nframes, nbins)


def _weighted_profile(x, weights, sums):
    """Count-weighted mean per bin of a (nsamples, nbins) series with its error."""
    nbins = weights.shape[1]
    temperature = np.full(nbins, np.nan)
    error = np.full(nbins, np.nan)
    for j in range(nbins):
        if weights[:, j].sum() > 0.0:
            estimate = ratio_of_means(sums[:, j], weights[:, j])
            temperature[j], error[j] = estimate.value, estimate.error
    return TemperatureProfile(x=x, temperature=temperature, error=error,
                              count=weights.mean(axis=0))


def temperature_profile(positions, velocities, Lx, binwidth):
    """Kinetic temperature per x bin from trajectory frames (m = k = 1, 2D).

    T = sum over frames and atoms in the bin of (vx^2 + vy^2)/2, divided by
    the number of (frame, atom) pairs in the bin: the count-weighted average
    that fix ave/chunk computes for v_tkin = c_ke_atom with norm all.  The
    standard error is the block-averaging error over frames of this ratio
    (stats.ratio_of_means of the per-frame sums and counts).
    positions, velocities: (nframes, natoms, 2), at least 4 frames; Lx and
    binwidth in lattice spacings.  Returns a TemperatureProfile.
    """
    counts, kinetic = bin_sums(positions, velocities, Lx, binwidth)
    x = (np.arange(counts.shape[1]) + 0.5) * binwidth
    return _weighted_profile(x, counts, kinetic)


def chunk_profile(profile, blocks, bin_area):
    """ave/chunk profile averaged over the chosen blocks, count-weighted.

    profile: records.Profile; blocks: boolean mask or index of the blocks;
    bin_area: binwidth * Ly, which turns density/number into the mean count.
    Every block holds the same number of samples, so weighting a block's
    temperature by its density reproduces the average over all its samples.
    Returns a TemperatureProfile (error: block-averaging error over blocks).
    """
    counts = profile.density[blocks] * bin_area
    return _weighted_profile(profile.x, counts, counts * profile.temperature[blocks])


def compare_profiles(a, b, bins=None, kind=ProfileAgreement, **more):
    """Agreement of two TemperatureProfiles over the bins where both are defined.

    bins: optional boolean mask (nbins,) restricting the comparison further.

    sigma = sqrt(error_a^2 + error_b^2), which ignores that both may come from
    the same trajectory and so overstates the sigma of the difference.
    Returns a ProfileAgreement (of type kind, a subclass, with the further fields given).
    """
    both = np.isfinite(a.temperature) & np.isfinite(b.temperature)
    if bins is not None:
        both &= np.asarray(bins, dtype=bool)
    dT = (a.temperature - b.temperature)[both]
    sigma = np.hypot(a.error, b.error)[both]
    with np.errstate(divide="ignore", invalid="ignore"):
        z = np.where(sigma > 0, np.abs(dT) / sigma, np.where(dT == 0, 0.0, np.inf))
        rel = np.abs(dT) / np.abs(b.temperature[both])
    if not both.any():
        raise RecordError("the two profiles have no bin in common")
    return kind(bins=int(both.sum()), max_abs_dT=float(np.max(np.abs(dT))),
                max_rel_dT=float(np.max(rel)), max_dT_over_sigma=float(np.max(z)),
                chi2_per_bin=float(np.mean(z ** 2)), **more)


def exact_block_comparison(steps, positions, velocities, profile, Lx, Ly, binwidth,
                           blocksteps, sample):
    """Block-by-block check of the frames against ave/chunk, where they coincide.

    A block ending at step S qualifies when its frames are exactly the
    ave/chunk samples S - blocksteps + sample, ..., S (dump_every == sample).
    For those blocks the atom count and temperature of every bin must equal
    the ave/chunk values to the dump's precision, except in bins next to an
    edge that some frame's rounded x lies on (bin_edge_atoms), which are
    left out.  Returns None if no block qualifies, else an ExactComparison
    (its production not set).
    """
    nrepeat = blocksteps // sample
    chosen = []
    for b, end in enumerate(profile.steps):
        inside = (steps > end - blocksteps) & (steps <= end)
        expected = end - blocksteps + sample * np.arange(1, nrepeat + 1)
        if np.array_equal(steps[inside], expected):
            chosen.append((b, np.flatnonzero(inside)))
    if not chosen:
        return None
    compared = ambiguous_cells = mismatches = 0
    worst = worst_all = 0.0
    for b, frames in chosen:
        counts, kinetic = bin_sums(positions[frames], velocities[frames], Lx, binwidth)
        n_traj, k_traj = counts.sum(axis=0), kinetic.sum(axis=0)
        n_chunk = np.round(profile.density[b] * binwidth * Ly * nrepeat)
        ambiguous = ambiguous_bins(positions[frames][:, :, 0], Lx, binwidth)
        nonempty = (n_traj > 0) & (n_chunk > 0)
        with np.errstate(divide="ignore", invalid="ignore"):
            rel = np.abs(k_traj / n_traj - profile.temperature[b]) / profile.temperature[b]
        ok = ~ambiguous
        compared += int(ok.sum())
        ambiguous_cells += int(ambiguous.sum())
        mismatches += int(np.count_nonzero(n_traj[ok] != n_chunk[ok]))
        if (ok & nonempty).any():
            worst = max(worst, float(np.max(rel[ok & nonempty])))
        if nonempty.any():
            worst_all = max(worst_all, float(np.max(rel[nonempty])))
    return ExactComparison(blocks=len(chosen), cells=compared,
                           cells_edge_ambiguous=ambiguous_cells, count_mismatches=mismatches,
                           max_rel_dT=worst, max_rel_dT_all=worst_all)


# ---------------------------------------------------------------- folder

def _names(values, kind):
    return {name: kind(v) for name, v in zip(STRIPS, values)}


def audit_folder(folder, equil=None):
    """Audit the trajectory of an output folder of inputs/kappa.in.

    equil: time units discarded before the production blocks (default: the
    run's equil from meta.json); production blocks are those starting at or
    after equil, as in kappa.analyse, and the production frames are those
    inside them (start < step <= end).
    Returns an Audit: frames, atoms, step range, atoms per strip, escapes and
    max_excursion (lattice spacings) per strip and in total, the production
    profile comparison (compare_profiles) and, when the frames coincide with the
    ave/chunk samples, the block-by-block exact comparison (exact_block_comparison,
    else None) with, as its production, the production comparison restricted to
    bins free of edge rounding.
    """
    folder = Path(folder)
    p, _ = read_params(folder, KappaParams, "kappa")
    N, M, dt, block, binwidth = p.N, p.M, p.dt, p.block, p.binwidth
    blocksteps, sample = p.derived.blocksteps, p.derived.sample
    equil = p.equil if equil is None else float(equil)

    steps, positions, velocities, box = read_frames(folder)
    Lx, Ly = float(box[0]), float(box[1])
    if abs(Lx - 4 * N) > 1e-6 * N or abs(Ly - M) > 1e-6 * M:
        raise RecordError(f"{folder}: dump box {Lx} x {Ly} is not 4N x M = {4 * N} x {M}")
    strips = strip_of_atoms(positions[0, :, 0], N)
    escapes, excursion = confinement(positions, strips, N, Lx)

    profile = records.read_profile(folder, blocksteps)
    x_bins = (np.arange(_nbins(Lx, binwidth)) + 0.5) * binwidth
    if profile.x.shape != x_bins.shape or not np.allclose(profile.x, x_bins, atol=1e-6):
        raise RecordError(f"{folder}: ave/chunk bins differ from bins of width {binwidth}")
    production = profile.steps * dt - block >= equil - 1e-9 * block
    nprod = int(production.sum())
    if nprod < MIN_BLOCKS:
        raise RecordError(f"{folder}: only {nprod} production blocks after equil = {equil}: "
                          f"need at least {MIN_BLOCKS}")
    first_start = profile.steps[production][0] - blocksteps
    last_end = profile.steps[production][-1]
    frames = (steps > first_start) & (steps <= last_end)
    if frames.sum() < MIN_BLOCKS:
        raise RecordError(f"{folder}: only {int(frames.sum())} frames in the production "
                          f"blocks (steps {first_start}..{last_end}): need at least {MIN_BLOCKS}")
    traj = temperature_profile(positions[frames], velocities[frames], Lx, binwidth)
    chunk = chunk_profile(profile, production, binwidth * Ly)
    agreement = compare_profiles(traj, chunk, kind=ProductionAgreement,
                                 production_blocks=nprod, production_frames=int(frames.sum()),
                                 equil=equil)
    exact = exact_block_comparison(steps, positions, velocities, profile, Lx, Ly, binwidth,
                                   blocksteps, sample)
    if exact is not None:
        # the production average without the bins an edge-rounded position may have
        # changed: agrees to round-off when all production frames are ave/chunk samples
        edge = ambiguous_bins(positions[frames][:, :, 0], Lx, binwidth)
        exact = dataclasses.replace(exact, production=compare_profiles(
            traj, chunk, bins=~edge, kind=EdgeFreeAgreement, bins_edge_ambiguous=int(edge.sum())))

    return Audit(
        folder=str(folder), dump_every=p.dump_every, sample=sample, frames=int(steps.size),
        atoms=int(positions.shape[1]), first_step=int(steps[0]), last_step=int(steps[-1]),
        dump_segments=tuple(start for _, start, _ in segments(folder, "traj")),
        box=(Lx, Ly), strips_from_step=int(steps[0]),
        atoms_per_strip=_names(np.bincount(strips, minlength=4), int),
        escapes=_names(escapes, int), escapes_total=int(escapes.sum()),
        max_excursion=_names(excursion, float), max_excursion_total=float(excursion.max()),
        profile=agreement, exact=exact)
