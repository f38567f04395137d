#!/usr/bin/env python3
"""Put the generated tables into docs/*.md, so that no document copies a number by hand.

Usage, from the repository root (make reports runs it after the studies' reports):
    .venv/bin/python studies/include_tables.py            # rewrite the included tables
    .venv/bin/python studies/include_tables.py --check    # exit 1 if a document is stale

A document includes a generated file between two marker lines (comments in Markdown, so
they do not show):

    <!-- include results/table1/table1.md -->
    ...the file's text, as the study's report wrote it...
    <!-- end include -->

Everything outside the markers is the document's own text.
"""

import argparse
import re
import sys
from lucy_kappa.study import REPO

DOCS = sorted((REPO / "docs").glob("*.md"))
INCLUDE = re.compile(r"^(<!-- include (\S+) -->\n)(.*?)(^<!-- end include -->$)", re.M | re.S)


def with_includes(text, repo=REPO):
    """text with every included block replaced by its file's current text."""
    def current(match):
        return match.group(1) + (repo / match.group(2)).read_text() + match.group(4)
    return INCLUDE.sub(current, text)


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
        sys.exit(1 if stale else 0)
    for doc in stale:
        doc.write_text(with_includes(doc.read_text()))
        print(f"wrote {doc.relative_to(REPO)}")


if __name__ == "__main__":
    main()
