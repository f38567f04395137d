"""Read the per-block records that inputs/kappa.in writes into its output folder.

Each run segment (a fresh start, or a resumption from a restart file) writes
its own files, named by the step at which it starts:

    flux.<start>.dat     fix ave/time: block means of heat fluxes and strip temperatures
    energy.<start>.dat   fix ave/time: total energy and thermostat energies at block ends
    profile.<start>.dat  fix ave/chunk: block-averaged density and temperature per x bin

A segment that resumed from the restart file of step S supersedes every
record of earlier segments after step S: those came from a trajectory that
was interrupted and recomputed.  Merging keeps, for segment k starting at
S_k, the records with S_k < step <= S_{k+1}; nothing is counted twice.

A kill can leave a half-written last line (or, in a profile file, a last
block with fewer bins than its header says).  In a superseded segment that
tail lies after the step the next segment resumed from (the deck resumes
only from a restart file older than a complete record), so it is dropped
with the rest of the superseded records; in the newest segment it is an
error naming the file.
"""

import json
import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

FLUX_COLUMNS = (
    "step",
    "J_newt1", "Jconv_newt1", "Jkin_newt1",
    "J_newt2", "Jconv_newt2", "Jkin_newt2",
    "T_cold", "T_newt1", "T_hot", "T_newt2",
)
ENERGY_COLUMNS = (
    "step", "etotal", "E_tstat_cold", "E_tstat_hot",
    "reflections_cold", "reflections_newt1", "reflections_hot", "reflections_newt2",
)
SEGMENT_NAME = re.compile(r"^(flux|energy|profile|series)\.(\d+)\.dat$")
# ave/time records, one line per step: inputs/kappa.in writes flux and energy, inputs/fluid.in
# series and energy
TIME_RECORDS = ("flux", "energy", "series")


class RecordError(ValueError):
    """A record file is missing, truncated, malformed or inconsistent."""


@dataclass
class Profile:
    """Block-averaged profiles along x.

    steps: (nblocks,) step at the end of each block.
    x: (nbins,) bin centres, length units.
    density: (nblocks, nbins) number density.
    temperature: (nblocks, nbins) kinetic temperature, energy units (k = 1).
    """

    steps: np.ndarray
    x: np.ndarray
    density: np.ndarray
    temperature: np.ndarray


def segment_starts(folder, kind):
    """Sorted start steps of the segments of one kind of record in folder."""
    starts = []
    for path in Path(folder).iterdir():
        match = SEGMENT_NAME.match(path.name)
        if match and match.group(1) == kind:
            starts.append(int(match.group(2)))
    return sorted(starts)


def _data_lines(path, partial_tail=False):
    """(line number, tokens) of the non-comment lines of a LAMMPS output file.

    partial_tail: drop an incomplete last line instead of raising RecordError.
    """
    text = Path(path).read_text()
    if text and not text.endswith("\n"):
        if not partial_tail:
            raise RecordError(f"{path}: last line is incomplete (file truncated while being "
                              "written?)")
        text = text[:text.rfind("\n") + 1]
    for number, line in enumerate(text.splitlines(), start=1):
        if line.strip() and not line.lstrip().startswith("#"):
            yield number, line.split()


def _to_floats(path, number, tokens):
    try:
        values = [float(t) for t in tokens]
    except ValueError:
        raise RecordError(f"{path}, line {number}: not a number in {' '.join(tokens)!r}") from None
    if not all(math.isfinite(v) for v in values):
        raise RecordError(f"{path}, line {number}: NaN or infinite value in {' '.join(tokens)!r}")
    return values


def read_table(path, ncolumns, partial_tail=False):
    """Rows of an ave/time file as an (nrows, ncolumns) array."""
    rows = []
    for number, tokens in _data_lines(path, partial_tail):
        if len(tokens) != ncolumns:
            raise RecordError(
                f"{path}, line {number}: expected {ncolumns} columns, found {len(tokens)}")
        rows.append(_to_floats(path, number, tokens))
    return np.array(rows, dtype=float).reshape(-1, ncolumns)


def read_chunks(path, partial_tail=False):
    """Blocks of an ave/chunk file: (steps, x, [nblocks, nbins, nvalues] values).

    Rows are 'chunk coord count value...' and each block starts with
    'step nchunks total'.  partial_tail: drop an incomplete last line and an
    incomplete last block instead of raising RecordError.
    """
    steps, blocks, coords = [], [], None
    lines = list(_data_lines(path, partial_tail))
    i = 0
    while i < len(lines):
        number, tokens = lines[i]
        if len(tokens) != 3 or not (tokens[0].isdigit() and tokens[1].isdigit()):
            raise RecordError(f"{path}, line {number}: expected a block header 'step nchunks "
                              f"total', found {' '.join(tokens)!r}")
        step, nchunks = int(tokens[0]), int(tokens[1])
        if nchunks < 1:
            raise RecordError(f"{path}, line {number}: block of step {step} has no bins")
        rows = lines[i + 1:i + 1 + nchunks]
        if len(rows) < nchunks and partial_tail:
            break
        if len(rows) < nchunks:
            raise RecordError(f"{path}: block of step {step} has {len(rows)} of {nchunks} bins")
        for n, t in rows:
            if len(t) != len(rows[0][1]) or len(t) < 4:
                raise RecordError(f"{path}, line {n}: expected {max(len(rows[0][1]), 4)} "
                                  f"columns 'chunk coord count value...', found {len(t)}")
        values = np.array([_to_floats(path, n, t) for n, t in rows])
        if coords is None:
            coords = values[:, 1]
        elif values.shape[0] != coords.size or not np.allclose(values[:, 1], coords):
            raise RecordError(f"{path}: bins of step {step} differ from the first block's")
        steps.append(step)
        blocks.append(values[:, 3:])
        i += 1 + nchunks
    if coords is None:
        return np.zeros(0, dtype=int), np.zeros(0), np.zeros((0, 0, 0))
    return np.array(steps), coords, np.array(blocks)


def _merged(folder, kind, reader):
    """Segments of one kind, each cut where the next one took over.

    reader(path, partial_tail) returns (steps, per-block array, bins or None);
    returns the list of (steps, per-block array, bins) that were kept.
    """
    starts = segment_starts(folder, kind)
    if not starts:
        raise RecordError(f"{folder}: no {kind}.<step>.dat files")
    pieces = []
    for k, start in enumerate(starts):
        superseded = k + 1 < len(starts)
        steps, blocks, bins = reader(Path(folder) / f"{kind}.{start}.dat", superseded)
        keep = steps > start
        if k + 1 < len(starts):
            keep &= steps <= starts[k + 1]
        pieces.append((steps[keep], blocks[keep], bins))
    return pieces


def _check_contiguous(folder, kind, steps, blocksteps):
    if steps.size == 0:
        raise RecordError(f"{folder}: the {kind} records hold no complete block")
    expected = np.arange(1, steps.size + 1) * blocksteps + (steps[0] - blocksteps)
    if steps[0] % blocksteps or not np.array_equal(steps, expected):
        gaps = np.flatnonzero(np.diff(steps) != blocksteps)
        where = f" after step {steps[gaps[0]]}" if gaps.size else ""
        raise RecordError(f"{folder}: {kind} records are not contiguous blocks of "
                          f"{blocksteps} steps{where}")


def read_series(folder, kind, columns, blocksteps):
    """Merged ave/time records of one kind: dict column name -> (nblocks,) array."""
    def reader(path, partial_tail):
        table = read_table(path, len(columns), partial_tail)
        return table[:, 0].astype(np.int64), table, None
    tables = [piece[1] for piece in _merged(folder, kind, reader)]
    table = np.concatenate(tables)
    steps = table[:, 0].astype(np.int64)
    _check_contiguous(folder, kind, steps, blocksteps)
    return {name: (steps if name == "step" else table[:, j]) for j, name in enumerate(columns)}


def read_profile(folder, blocksteps):
    """Merged ave/chunk profile records as a Profile."""
    def reader(path, partial_tail):
        steps, x, values = read_chunks(path, partial_tail)
        return steps, values, x
    pieces = [p for p in _merged(folder, "profile", reader) if p[0].size]
    if not pieces:
        raise RecordError(f"{folder}: the profile records hold no complete block")
    x = pieces[0][2]
    for p in pieces[1:]:
        if p[2].shape != x.shape or not np.allclose(p[2], x):
            raise RecordError(f"{folder}: profile bins differ between segments")
    for p in pieces:
        if p[1].shape[2] != 2:
            raise RecordError(f"{folder}: profile records have {p[1].shape[2]} values per bin, "
                              "expected 2 (density/number, kinetic temperature)")
    steps = np.concatenate([p[0] for p in pieces]).astype(np.int64)
    values = np.concatenate([p[1] for p in pieces])
    _check_contiguous(folder, "profile", steps, blocksteps)
    return Profile(steps=steps, x=x, density=values[:, :, 0], temperature=values[:, :, 1])


def latest_record_step(folder):
    """Largest step in a complete line of any ave/time record file, or -1.

    Used to tell whether a restart file was written completely: LAMMPS
    writes the restart of step S after the records of step S, so a record
    of a later step proves the restart file finished.
    """
    latest = -1
    for kind in TIME_RECORDS:
        for start in segment_starts(folder, kind):
            text = (Path(folder) / f"{kind}.{start}.dat").read_text()
            for line in text[:text.rfind("\n") + 1].splitlines():
                tokens = line.split()
                if tokens and tokens[0].isdigit():
                    latest = max(latest, int(tokens[0]))
    return latest


def read_params(folder, spec, deck_name, deck=None):
    """(params, meta) of an output folder: meta.json, its params validated by spec.parse.

    spec: the deck's parameter module (params or fluid_params); deck_name names the deck
    in messages; deck: the 'deck' entry meta.json must hold, if given.  A missing,
    damaged or foreign meta.json, or parameters the deck would refuse, raise
    RecordError naming the file, so that they are reported here and not as a wrong
    number or a traceback later.
    """
    folder = Path(folder)
    meta_path = folder / "meta.json"
    if not meta_path.is_file():
        raise RecordError(f"{folder}: no meta.json (not an output folder of {deck_name}?)")
    try:
        meta = json.loads(meta_path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as error:
        raise RecordError(f"{meta_path}: not valid JSON ({error})") from None
    if not isinstance(meta, dict) or not isinstance(meta.get("params"), dict):
        raise RecordError(f"{meta_path}: no 'params' object (not written by {deck_name}?)")
    if deck is not None and meta.get("deck") != deck:
        raise RecordError(f"{folder}: not an output folder of {deck_name} (meta.json has no "
                          f"deck = {deck})")
    names = spec.DEFAULTS
    missing = [n for n in names if n not in meta["params"]]
    if missing:
        raise RecordError(f"{meta_path}: params lack {', '.join(missing)}")
    try:
        params = spec.parse(" ".join(f"{n}={meta['params'][n]}" for n in names))
    except spec.ParameterError as error:
        raise RecordError(f"{meta_path}: {error}") from None
    return params, meta
