"""One parser per LAMMPS output format the decks write, read without LAMMPS.

AveTimeFile   fix ave/time: comment lines, then a line 'step value ...' per record;
AveChunkFile  fix ave/chunk: comment lines, then per record a line 'step nchunks total'
              and a row per chunk (bin);
DumpFile      dump custom: per frame nine ITEM lines, then a row per atom;
ThermoLog     log.lammps: the thermo lines among LAMMPS's other output.

records(offset) reads a file from a byte offset (its start by default) up to its last
newline and yields its complete records in order; at the first record that is malformed
or cut short it yields a Defect instead and stops: LAMMPS goes on writing after a failed
write (a kill, a full disk), so what follows is not contiguous.  The completeness checks
(runfolder) take the records' steps and end offsets, the data readers (records, audit) their
rows, and a Defect's text is the RecordError they raise; neither parses a file itself.
"""

from pathlib import Path
from typing import NamedTuple, Optional


class RecordError(ValueError):
    """A file of an output folder is missing, truncated, malformed or inconsistent."""


class Record(NamedTuple):
    """One complete record of a LAMMPS output file.

    step: its time step; line: the line number of its first line (1-based, counted from
    the line at the offset read from); end: the byte offset just past its last line; head:
    the tokens of its header line (ave/chunk) or its nine ITEM lines (dump), else None;
    rows: the tokens (bytes) of its data lines: the record's line (ave/time), the chunks'
    rows (ave/chunk), the atoms' rows (dump), the thermo line (log).
    """

    step: int
    line: int
    end: int
    head: Optional[list]
    rows: list


class Defect(NamedTuple):
    """Where a file stops holding complete records, and why.

    line: the line number of the offending line (None: the file as a whole); message: what
    is wrong there; cut: True if the file ends within the record (a kill, or a run that is
    still writing it), False if the record is malformed.
    """

    line: Optional[int]
    message: str
    cut: bool = False

    def text(self, path):
        """The defect as the message of a RecordError naming the file (and the line)."""
        where = f"{path}, line {self.line}" if self.line is not None else f"{path}"
        return f"{where}: {self.message}"


def is_number(token):
    """True if a token (str or bytes) is a number that float() reads (nan and inf too)."""
    try:
        float(token)
    except ValueError:
        return False
    return True


def _text(tokens):
    return " ".join(token.decode(errors="replace") for token in tokens)


def _row_defect(tokens, width, number, what=""):
    """Why the tokens of a data line are no row of width numbers (a Defect), or None."""
    if len(tokens) != width:
        return Defect(number, f"expected {width} columns{what}, found {len(tokens)}")
    for token in tokens:
        if not is_number(token):
            return Defect(number, f"not a number in {_text(tokens)!r}")
    return None


class LammpsFile:
    """A LAMMPS output file: the base of the parsers, which read it line by line."""

    # the first word of the comment line that names the columns ('# TimeStep ...'), or None
    HEADER = None
    # lines that are no part of a record (fix ave/* comments), skipped where they occur
    SKIP_COMMENTS = True

    def __init__(self, path):
        self.path = Path(path)

    def columns(self):
        """The words of the file's comment line '# <HEADER> ...' (its columns), or None
        if its leading comment lines hold none (or the format has no such line)."""
        if self.HEADER is None:
            return None
        first = self.HEADER.encode()
        with open(self.path, "rb") as handle:
            for line in handle:
                if not line.startswith(b"#"):
                    return None
                words = line[1:].split()
                if words[:1] == [first]:
                    return [word.decode(errors="replace") for word in words]
        return None

    def ends_cut(self):
        """True if the file's last line lacks its newline (cut short while being written)."""
        with open(self.path, "rb") as handle:
            handle.seek(0, 2)
            if handle.tell() == 0:
                return False
            handle.seek(-1, 2)
            return handle.read(1) != b"\n"

    def lines(self, offset=0):
        """(line number, byte offset past it, tokens) of each complete line from offset on,
        comment and blank lines left out where SKIP_COMMENTS says so."""
        with open(self.path, "rb") as handle:
            handle.seek(offset)
            data = handle.read()
        end = offset
        for number, line in enumerate(data[:data.rfind(b"\n") + 1].split(b"\n")[:-1], start=1):
            end += len(line) + 1
            if self.SKIP_COMMENTS and (not line.strip() or line.lstrip().startswith(b"#")):
                continue
            yield number, end, line

    def records(self, offset=0):
        """The complete records from byte offset on (Record), ending with a Defect at the
        first one that is malformed or cut short."""
        raise NotImplementedError

    def steps(self, offset=0):
        """(steps, end): the steps of the complete records from offset on, up to the first
        Defect, and the byte offset past the last of them (offset if there is none)."""
        steps, end = [], offset
        if self.HEADER is not None and self.columns() is None:
            return steps, end
        for record in self.records(offset):
            if isinstance(record, Defect):
                break
            steps.append(record.step)
            end = record.end
        return steps, end


class AveTimeFile(LammpsFile):
    """fix ave/time output: a line per record, its first value the step."""

    HEADER = "TimeStep"

    def records(self, offset=0):
        columns = self.columns()
        width = len(columns) if columns else 0
        for number, end, line in self.lines(offset):
            tokens = line.split()
            defect = _row_defect(tokens, width, number)
            if defect is None and not tokens[0].isdigit():
                defect = Defect(number, f"not a time step in {_text(tokens)!r}")
            if defect is not None:
                yield defect
                return
            yield Record(int(tokens[0]), number, end, None, [tokens])


class AveChunkFile(LammpsFile):
    """fix ave/chunk output: per record a line 'step nchunks total-count', then a row per
    chunk with the columns of the '# Chunk ...' comment line."""

    HEADER = "Chunk"

    def records(self, offset=0):
        columns = self.columns()
        width = len(columns) if columns else 0
        what = f" '{' '.join(columns)}'" if columns else ""
        lines = self.lines(offset)
        for number, end, line in lines:
            # LAMMPS 2025 prints the total count as a float (1295.9999999999998)
            head = line.split()
            if len(head) != 3 or not (head[0].isdigit() and head[1].isdigit()
                                      and is_number(head[2])):
                yield Defect(number, "expected a block header 'step nchunks total', found "
                             f"{_text(head)!r}")
                return
            step, nchunks = int(head[0]), int(head[1])
            if nchunks < 1:
                yield Defect(number, f"block of step {step} has no bins")
                return
            rows = []
            for row_number, end, row in lines:
                tokens = row.split()
                defect = _row_defect(tokens, width, row_number, what)
                if defect is not None:
                    yield defect
                    return
                rows.append(tokens)
                if len(rows) == nchunks:
                    break
            if len(rows) < nchunks:
                yield Defect(None, f"block of step {step} has {len(rows)} of {nchunks} bins",
                             cut=True)
                return
            yield Record(step, number, end, head, rows)


class DumpFile(LammpsFile):
    """dump custom output: per frame the lines ITEM: TIMESTEP, the step, ITEM: NUMBER OF
    ATOMS, the count, ITEM: BOX BOUNDS and its three lines, ITEM: ATOMS and the column names,
    then a row per atom."""

    SKIP_COMMENTS = False
    ITEMS = 9

    @staticmethod
    def _head_defect(item, number):
        if item[0] != b"ITEM: TIMESTEP" or item[2] != b"ITEM: NUMBER OF ATOMS":
            return Defect(number, "no 'ITEM: TIMESTEP' / 'ITEM: NUMBER OF ATOMS' header where "
                          "a frame begins")
        if not (item[1].strip().isdigit() and item[3].strip().isdigit()):
            return Defect(number, "a frame header has a malformed step or atom count")
        if not (item[4].startswith(b"ITEM: BOX BOUNDS") and item[8].startswith(b"ITEM: ATOMS")):
            return Defect(number, "the frame lacks the 'ITEM: BOX BOUNDS' / 'ITEM: ATOMS' "
                          "lines of a LAMMPS dump")
        return None

    def records(self, offset=0):
        lines = list(self.lines(offset))
        i = 0
        while i < len(lines):
            item = [line for _, _, line in lines[i:i + self.ITEMS]]
            number = lines[i][0]
            if len(item) < self.ITEMS:
                complete = b"ITEM: TIMESTEP".startswith(item[0][:14])
                yield (Defect(None, "the last frame is incomplete", cut=True) if complete
                       else self._head_defect(item + [b""] * self.ITEMS, number))
                return
            defect = self._head_defect(item, number)
            if defect is not None:
                yield defect
                return
            step, natoms = int(item[1]), int(item[3])
            width = len(item[8].split()) - 2
            body = lines[i + self.ITEMS:i + self.ITEMS + natoms]
            for row_number, _, row in body:
                tokens = row.split()
                if row == b"ITEM: TIMESTEP" or _row_defect(tokens, width, row_number):
                    found = next((k for k, (_, _, line) in enumerate(lines[i + self.ITEMS:])
                                  if line == b"ITEM: TIMESTEP"), len(lines) - i - self.ITEMS)
                    yield Defect(row_number, f"the frame of step {step} has {found} atom lines "
                                 f"where its header says {natoms}")
                    return
            if len(body) < natoms:
                yield Defect(None, "the last frame is incomplete", cut=True)
                return
            i += self.ITEMS + natoms
            yield Record(step, number, lines[i - 1][1], item, [line.split() for _, _, line in body])
            if i < len(lines) and lines[i][2] != b"ITEM: TIMESTEP":
                found = next((k for k, (_, _, line) in enumerate(lines[i:])
                              if line == b"ITEM: TIMESTEP"), len(lines) - i)
                yield Defect(lines[i][0], f"the frame of step {step} has {natoms + found} atom "
                             f"lines where its header says {natoms}")
                return


class ThermoLog(LammpsFile):
    """log.lammps: a thermo line is all numbers, two or more, the first a step.

    The run's header, warnings and summary are other lines, passed over: a thermo line that
    was lost or cut short is seen as a gap in the steps (runfolder.contiguous_reach), not
    as the end of the records, so this parser yields no Defect.
    """

    SKIP_COMMENTS = False

    def records(self, offset=0):
        for number, end, line in self.lines(offset):
            tokens = line.split()
            if len(tokens) >= 2 and tokens[0].isdigit() and all(map(is_number, tokens)):
                yield Record(int(tokens[0]), number, end, None, [tokens])
