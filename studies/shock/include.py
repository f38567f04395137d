#!/usr/bin/env python3
"""Refresh the include blocks of docs/shock.md alone (studies/include_tables.py's rule), from
the repository root: .venv/bin/python studies/shock/include.py"""

import importlib.util
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent.parent
spec = importlib.util.spec_from_file_location("include_tables", REPO / "studies" / "include_tables.py")
include_tables = importlib.util.module_from_spec(spec)
spec.loader.exec_module(include_tables)
doc = REPO / "docs" / "shock.md"
text = doc.read_text()
new = include_tables.with_includes(text)
if new != text:
    doc.write_text(new)
    print(f"wrote {doc.relative_to(REPO)}")
