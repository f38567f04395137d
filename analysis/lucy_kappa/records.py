"""Read the block records that the decks write into their output folders, as arrays.

Each run segment (a fresh start, or a resumption from a restart file) writes
its own files, named by the step at which it starts:

    flux.<start>.dat     fix ave/time: block means of heat fluxes and strip temperatures
    energy.<start>.dat   fix ave/time: total energy and thermostat energies at block ends
    profile.<start>.dat  fix ave/chunk: block-averaged density and temperature per x bin

Segments are merged by the rule of segments.py: segment k, starting at S_k, keeps
the records with S_k < step <= S_{k+1}.

Columns are found by the files' own header lines (the '# TimeStep ...' line of
fix ave/time, the '# Chunk Coord1 Ncount ...' line of fix ave/chunk), not by
position: a file whose header does not hold exactly the expected columns is an
error naming the file and the column, so a reordered or edited deck cannot be
analysed silently wrong.  The files are parsed by lammps_output (AveTimeFile,
AveChunkFile), whose first Defect in a file is the RecordError raised here.

A kill can leave a half-written last line (or, in a profile file, a last
block with fewer bins than its header says), and a full disk a gap, half
lines or garbled lines anywhere after the first failed write.  In a
superseded segment all that lies after the step the next segment resumed
from (the deck resumes only from a step up to which every kind of record is
complete, runfolder.find_restart), so a superseded file is read only up to
that step's record; in the newest segment it is an error naming the file.
"""

import math
from dataclasses import dataclass

import numpy as np

from .lammps_output import AveChunkFile, AveTimeFile, Defect, RecordError
from .segments import kept, segments

# name the analysis uses -> column of the record file's header line ("# TimeStep ..."),
# i.e. the fix ave/time arguments of inputs/kappa.in, in any order
FLUX_COLUMNS = {
    "step": "TimeStep",
    "J_newt1": "c_flux_newt1[1]", "Jconv_newt1": "c_flux_newt1[4]", "Jkin_newt1": "c_jke_newt1",
    "J_newt2": "c_flux_newt2[1]", "Jconv_newt2": "c_flux_newt2[4]", "Jkin_newt2": "c_jke_newt2",
    "T_cold": "c_Tcold", "T_newt1": "c_Tnewt1", "T_hot": "c_Thot", "T_newt2": "c_Tnewt2",
}
ENERGY_COLUMNS = {
    "step": "TimeStep", "etotal": "v_etotal",
    "E_tstat_cold": "f_tstat_cold", "E_tstat_hot": "f_tstat_hot",
    "reflections_cold": "f_wall_cold", "reflections_newt1": "f_wall_newt1",
    "reflections_hot": "f_wall_hot", "reflections_newt2": "f_wall_newt2",
}
# per-bin values of the fix ave/chunk profile, after its 'Chunk Coord1 Ncount' columns
PROFILE_COLUMNS = {"density": "density/number", "temperature": "v_tkin"}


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


def _check_tail(path, parsed, until):
    """Refuse a file whose last line was cut short, unless only the records up to step
    until are read (the caller stops before it)."""
    if until is None and parsed.ends_cut():
        raise RecordError(f"{path}: last line is incomplete (file truncated while being "
                          "written?)")


def _complete(path, records):
    """The records of a parser (lammps_output) up to its first Defect, which raises
    RecordError naming the file and the line."""
    for record in records:
        if isinstance(record, Defect):
            raise RecordError(record.text(path))
        yield record


def _to_floats(path, number, tokens):
    values = [float(t) for t in tokens]
    if not all(math.isfinite(v) for v in values):
        text = " ".join(t.decode(errors="replace") for t in tokens)
        raise RecordError(f"{path}, line {number}: NaN or infinite value in {text!r}")
    return values


def header_columns(path, first):
    """Column names of a LAMMPS output file: the words of its comment line starting with first.

    first: "TimeStep" for fix ave/time, "Chunk" for the per-bin rows of fix ave/chunk.
    """
    parsed = AveTimeFile(path) if first == AveTimeFile.HEADER else AveChunkFile(path)
    words = parsed.columns()
    if words is None:
        raise RecordError(f"{path}: no header line '# {first} ...' (not written by a "
                          f"fix ave/{'time' if first == 'TimeStep' else 'chunk'} of the deck?)")
    return words


def column_indices(path, header, expected, ignored=()):
    """Index in header of each expected column, as name -> index.

    expected: name -> header word; ignored: header words that may be there and are not
    read.  Raises RecordError naming path and the first expected column missing from
    header, or the first column of header that is neither expected nor ignored.
    """
    for name, word in expected.items():
        if word not in header:
            raise RecordError(f"{path}: no column {word} ({name}) in its header "
                              f"'# {' '.join(header)}'")
    for word in header:
        if word not in expected.values() and word not in ignored:
            raise RecordError(f"{path}: unexpected column {word} in its header (the analysis "
                              f"reads {' '.join(expected.values())})")
    return {name: header.index(word) for name, word in expected.items()}


def read_table(path, columns, until=None, ignored=()):
    """Rows of an ave/time file, columns matched by its header line.

    columns: name -> header word (e.g. FLUX_COLUMNS); until: the step of the
    last row read (None: all rows); ignored: as column_indices.  Returns a dict name ->
    (nrows,) float array.
    """
    header = header_columns(path, "TimeStep")
    index = column_indices(path, header, columns, ignored)
    parsed = AveTimeFile(path)
    _check_tail(path, parsed, until)
    rows = []
    for record in _complete(path, parsed.records()):
        rows.append(_to_floats(path, record.line, record.rows[0]))
        if until is not None and record.step >= until:
            break
    table = np.array(rows, dtype=float).reshape(-1, len(header))
    return {name: table[:, j] for name, j in index.items()}


def read_chunks(path, values, until=None):
    """Blocks of an ave/chunk file: (steps, x, [nblocks, nbins, len(values)] values).

    Each block starts with 'step nchunks total', its rows are the columns of the
    '# Chunk Coord1 Ncount ...' header line; values: name -> header word of the
    per-bin values wanted, in the order returned.  until: the step of the last
    block read (None: all); an incomplete last block is then dropped instead of
    raising RecordError.
    """
    header = header_columns(path, "Chunk")
    index = column_indices(path, header, {"chunk": "Chunk", "x": "Coord1", "count": "Ncount",
                                          **values})
    wanted = [index[name] for name in values]
    parsed = AveChunkFile(path)
    _check_tail(path, parsed, until)
    steps, blocks, coords = [], [], None
    for record in parsed.records():
        if isinstance(record, Defect):
            if record.cut and until is not None:
                break
            raise RecordError(record.text(path))
        step = record.step
        table = np.array([_to_floats(path, record.line + 1 + k, row)
                          for k, row in enumerate(record.rows)])
        if coords is None:
            coords = table[:, index["x"]]
        elif table.shape[0] != coords.size or not np.allclose(table[:, index["x"]], coords):
            raise RecordError(f"{path}: bins of step {step} differ from the first block's")
        steps.append(step)
        blocks.append(table[:, wanted])
        if until is not None and step >= until:
            break
    if coords is None:
        return np.zeros(0, dtype=int), np.zeros(0), np.zeros((0, 0, len(values)))
    return np.array(steps), coords, np.array(blocks)


def _merged(folder, kind, reader):
    """The records of each <kind> segment that no later segment superseded.

    reader(path, until) returns (steps, per-record values, extra) up to step
    until (None: all); returns the list of (steps, per-record values, extra)
    kept by segments.kept.  Only the newest segment's file is read to its end:
    a superseded file is read up to the step the next segment resumed from.  The
    newest file may still be empty: LAMMPS writes its header with its first record,
    so a segment just resumed has written nothing yet and the earlier ones are what
    there is (a folder whose only file is empty is reported as such).
    """
    pieces = segments(folder, kind)
    if len(pieces) > 1 and pieces[-1][0].stat().st_size == 0:
        pieces = pieces[:-1]
    if not pieces:
        raise RecordError(f"{folder}: no {kind}.<step>.dat files")
    merged = []
    for path, start, end in pieces:
        steps, values, extra = reader(path, end)
        keep = kept(steps, start, end)
        merged.append((steps[keep], values[keep], extra))
    return merged


def _check_contiguous(folder, kind, steps, blocksteps):
    if steps.size == 0:
        raise RecordError(f"{folder}: the {kind} records hold no complete block")
    expected = np.arange(1, steps.size + 1) * blocksteps + (steps[0] - blocksteps)
    if steps[0] % blocksteps or not np.array_equal(steps, expected):
        gaps = np.flatnonzero(np.diff(steps) != blocksteps)
        where = f" after step {steps[gaps[0]]}" if gaps.size else ""
        raise RecordError(f"{folder}: {kind} records are not contiguous blocks of "
                          f"{blocksteps} steps{where}")


def read_series(folder, kind, columns, blocksteps, ignored=()):
    """Merged ave/time records of one kind: dict name -> (nblocks,) array.

    columns: name -> header word, including "step": "TimeStep"; the steps come
    back as int64; ignored: header words a segment may have and are not read (a column
    that a resumed run's later segments record and its first did not).
    """
    def reader(path, until):
        table = read_table(path, columns, until, ignored)
        return (table["step"].astype(np.int64),
                np.column_stack([table[name] for name in columns]), None)
    table = np.concatenate([piece[1] for piece in _merged(folder, kind, reader)])
    steps = table[:, list(columns).index("step")].astype(np.int64)
    _check_contiguous(folder, kind, steps, blocksteps)
    return {name: (steps if name == "step" else table[:, j]) for j, name in enumerate(columns)}


def read_series_as_recorded(folder, kind, columns, added, blocksteps):
    """read_series of columns and of those added columns (name -> header word) that the
    run recorded from its first segment on; an added column that only a resumed run's
    later segments record (the deck gained it meanwhile) is ignored."""
    pieces = segments(folder, kind)
    if not pieces:
        raise RecordError(f"{folder}: no {kind}.<step>.dat files")
    header = header_columns(pieces[0][0], "TimeStep")
    recorded = {name: word for name, word in added.items() if word in header}
    return read_series(folder, kind, {**columns, **recorded}, blocksteps,
                       ignored=tuple(added.values()))


def read_profile(folder, blocksteps):
    """Merged ave/chunk profile records as a Profile."""
    def reader(path, until):
        steps, x, values = read_chunks(path, PROFILE_COLUMNS, until)
        return steps, values, x
    pieces = [p for p in _merged(folder, "profile", reader) if p[0].size]
    if not pieces:
        raise RecordError(f"{folder}: the profile records hold no complete block")
    x = pieces[0][2]
    for p in pieces[1:]:
        if p[2].shape != x.shape or not np.allclose(p[2], x):
            raise RecordError(f"{folder}: profile bins differ between segments")
    steps = np.concatenate([p[0] for p in pieces]).astype(np.int64)
    values = np.concatenate([p[1] for p in pieces])
    _check_contiguous(folder, "profile", steps, blocksteps)
    return Profile(steps=steps, x=x, density=values[:, :, 0], temperature=values[:, :, 1])
