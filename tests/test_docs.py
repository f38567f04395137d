"""The tables docs/*.md include from the studies' results are current (studies/include_tables.py);
no LAMMPS."""

from conftest import load_study_script


def load_include_tables():
    return load_study_script("studies/include_tables.py")


def test_docs_include_the_generated_tables_as_they_are():
    include_tables = load_include_tables()
    included = [doc for doc in include_tables.DOCS if "<!-- include " in doc.read_text()]
    assert len(included) >= 2  # docs/results.md and docs/performance.md at least
    stale = [doc.name for doc in include_tables.DOCS
             if include_tables.with_includes(doc.read_text()) != doc.read_text()]
    assert not stale, f"stale included tables in {stale}: run studies/include_tables.py"


def test_an_include_takes_the_file_as_it_is(tmp_path):
    include_tables = load_include_tables()
    (tmp_path / "table.md").write_text("| a |\n|---|\n| 2 |\n")
    text = "before\n<!-- include table.md -->\n| a |\n|---|\n| 1 |\n<!-- end include -->\nafter\n"
    assert include_tables.with_includes(text, tmp_path) == (
        "before\n<!-- include table.md -->\n| a |\n|---|\n| 2 |\n<!-- end include -->\nafter\n")
