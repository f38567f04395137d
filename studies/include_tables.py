#!/usr/bin/env python3
"""Put the generated tables into docs/*.md, so that no document copies a number by hand.

Usage, from the repository root (make reports runs it after the studies' reports):
    .venv/bin/python studies/include_tables.py            # rewrite the included tables
    .venv/bin/python studies/include_tables.py --check    # exit 1 if a document is stale, or
                                                          # holds a decimal its sources lack

A document includes a generated file between two marker lines (comments in Markdown, so
they do not show):

    <!-- include results/table1/table1.md -->
    ...the file's text, as the study's report wrote it...
    <!-- end include -->

Everything outside the markers is the document's own text.  Its decimals (numbers with a
decimal point or an exponent, in prose and tables, not in code blocks, inline code or
comments) are checked against the files a source comment names:

    <!-- source: results/stability/dt_scan.csv results/stability/hot_cases.csv -->

names the files of every decimal that follows, up to the next source comment or the next
heading (`#` line).  Each decimal must be, at its printed precision, one of the numbers of
those files (any number in their text, JSON, CSV or Markdown alike, sign ignored; a decimal
followed by `%` may also be a fraction printed in percent), or be one of the document's
CONSTANTS below.  Documents generated whole (GENERATED) are left to their own test.
"""

import argparse
import json
import re
import sys
from lucy_kappa.study import REPO

DOCS = sorted((REPO / "docs").glob("*.md"))
INCLUDE = re.compile(r"^(<!-- include (\S+) -->\n)(.*?)(^<!-- end include -->$)", re.M | re.S)
# documents written whole by a script, with their own staleness test
GENERATED = {"claims.md": "studies/claims/ledger.py (tests/test_claims.py)"}
# decimals that are no file's number, per document: value -> why
CONSTANTS = {
    "method.md": {
        "1.09": "Student-t one-sigma factor for 6 degrees of freedom, scipy.stats.t.ppf(0.8413, 6)",
    },
    "performance.md": {
        "14.1": "pi h^2 / 2 at h = 3, the interacting pairs per atom, worked out in the sentence",
        "0.35": "goal 4 of the throughput work (issue 11): time to 5 % at most 0.35 of e54dcec's",
    },
    "stability.md": {
        "4.4": "Nose-Hoover tau_hot / dt = 1/sqrt(648 x 0.81) / 0.01 of 4(36x18) at T = 0.54, "
               "worked out in the sentence",
    },
}
SOURCE = re.compile(r"^<!-- source: (.*?) -->$")
FENCE = re.compile(r"^(```|~~~)")
COMMENT = re.compile(r"<!--.*?-->", re.S)
INLINE_CODE = re.compile(r"(`+)(?:(?!\n\s*\n).)+?\1", re.S)
# a decimal of the prose: a decimal point or an exponent, not part of a name or a version
DECIMAL = re.compile(r"(?<![\w.])(\d+\.\d+(?:[eE][-+]?\d+)?|\d+[eE][-+]?\d+)(?![\w.]*\d)(\s?%)?")
# a value with its error, "1.23 +/- 0.05": both must be numbers of one record of a source
PAIR = re.compile(r"(?<![\w.])(\d+(?:\.\d+)?(?:[eE][-+]?\d+)?) \+/- (\d+(?:\.\d+)?(?:[eE][-+]?\d+)?)(?![\w.]*\d)")
# any number of a source file
NUMBER = re.compile(r"(?<![\w.])\d*\.?\d+(?:[eE][-+]?\d+)?")


def with_includes(text, repo=REPO):
    """text with every included block replaced by its file's current text."""
    def current(match):
        return match.group(1) + (repo / match.group(2)).read_text() + match.group(4)
    return INCLUDE.sub(current, text)


def prose_decimals(text):
    """(line number, decimal as printed, in percent?, source files) of every decimal of text
    outside include blocks, code blocks (fenced or indented), inline code and comments; a value
    with its error ("1.23 +/- 0.05", integers too) comes as one item, its decimal the pair
    ("1.23", "0.05")."""
    text = INCLUDE.sub(lambda m: m.group(1) + "\n" * m.group(3).count("\n") + m.group(4), text)
    lines, fenced = text.split("\n"), False
    for i, line in enumerate(lines):
        fence = FENCE.match(line)
        if fence or fenced or line.startswith("    ") or line.startswith("<!-- include"):
            lines[i] = ""
        fenced = fenced != bool(fence)
    text = "\n".join(lines)
    blank = lambda m: re.sub(r"[^\n]", " ", m.group(0))  # noqa: E731 (keeps the line numbers)
    text = INLINE_CODE.sub(blank, text)
    found, sources = [], ()
    for number, line in enumerate(text.split("\n"), 1):
        source = SOURCE.match(line)
        if source:
            sources = tuple(source.group(1).split())
            continue
        if line.startswith("#"):
            sources = ()
        prose = COMMENT.sub(" ", line)
        for match in PAIR.finditer(prose):
            found.append((number, match.groups(), False, sources))
        for match in DECIMAL.finditer(PAIR.sub(" ", prose)):
            found.append((number, match.group(1), bool(match.group(2)), sources))
    return found


def precision(printed):
    """Half the value of the last printed digit of a decimal ('1.23' -> 0.005, '7.5e-4' ->
    0.5e-5)."""
    mantissa, _, exponent = printed.lower().partition("e")
    digits = len(mantissa.partition(".")[2])
    return 0.5 * 10.0 ** min(int(exponent or 0) - digits, 300)


def file_records(path):
    """The numbers of a file by record: each line of a text file (CSV, Markdown, a deck,
    Python), each object or array of a JSON file (its numbers, and those written in its
    strings).  Returns (the set of numbers as written, the records as lists of values)."""
    text = path.read_text()
    written = set(NUMBER.findall(text))
    if path.suffix != ".json":
        return written, [[float(n) for n in NUMBER.findall(line)] for line in text.splitlines()]
    records = []

    def walk(node):
        children = node.values() if isinstance(node, dict) else node
        record = []
        for child in children:
            if isinstance(child, (dict, list)):
                walk(child)
            elif isinstance(child, bool) or child is None:
                continue
            elif isinstance(child, (int, float)):
                record.append(float(child))
            else:
                record.extend(float(n) for n in NUMBER.findall(str(child)))
        records.append(record)
    walk(json.loads(text))
    return written, records


def matches(printed, values, percent=False):
    """printed is one of values at its printed precision (or, percent, of 100 x values)."""
    value, tol = float(printed), precision(printed) * (1 + 1e-9)
    scales = (1.0, 100.0) if percent else (1.0,)
    return any(abs(abs(n) * k - value) <= tol for n in values for k in scales)


def unchecked_decimals(doc, text, repo=REPO):
    """The decimals of a document (named doc, e.g. 'stability.md') that neither a named
    source file holds at their printed precision nor CONSTANTS lists, and the values with
    errors that no record of a named file holds side by side (value, then error): (line, as
    printed, why)."""
    constants = CONSTANTS.get(doc, {})
    cache, bad = {}, []
    for line, printed, percent, sources in prose_decimals(text):
        shown = " +/- ".join(printed) if isinstance(printed, tuple) else printed
        if shown in constants:
            continue
        if not sources:
            bad.append((line, shown, "no source comment names its file"))
            continue
        missing = [s for s in sources if not (repo / s).is_file()]
        if missing:
            bad.append((line, shown, f"source {missing[0]} is no file"))
            continue
        files = [cache.setdefault(s, file_records(repo / s)) for s in sources]
        if isinstance(printed, tuple):
            value, error = printed
            found = any(matches(value, record[i:i + 1]) and matches(error, record[i + 1:i + 2])
                        for _, records in files for record in records
                        for i in range(len(record) - 1))
        else:
            found = any(printed in written or any(matches(printed, r, percent) for r in records)
                        for written, records in files)
        if not found:
            bad.append((line, shown, "not in " + " ".join(sources)
                        + (" (value, then its error, in one record)" if isinstance(printed, tuple) else "")))
    return bad


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true",
                        help="rewrite nothing; exit 1 if a document is not current")
    args = parser.parse_args()
    stale = [doc for doc in DOCS if with_includes(doc.read_text()) != doc.read_text()]
    if args.check:
        for doc in stale:
            print(f"{doc.relative_to(REPO)}: an included table is stale; run "
                  "studies/include_tables.py", file=sys.stderr)
        unchecked = [(doc, *item) for doc in DOCS if doc.name not in GENERATED
                     for item in unchecked_decimals(doc.name, doc.read_text())]
        for doc, line, printed, why in unchecked:
            print(f"{doc.relative_to(REPO)}:{line}: {printed}: {why}", file=sys.stderr)
        sys.exit(1 if stale or unchecked else 0)
    for doc in stale:
        doc.write_text(with_includes(doc.read_text()))
        print(f"wrote {doc.relative_to(REPO)}")


if __name__ == "__main__":
    main()
