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


def test_every_decimal_of_the_prose_is_a_number_of_the_file_it_cites():
    include_tables = load_include_tables()
    checked = [doc for doc in include_tables.DOCS if doc.name not in include_tables.GENERATED]
    # every document of docs/ but the generated ones
    assert {doc.name for doc in checked} >= {"method.md", "performance.md", "results.md",
                                            "stability.md", "transport.md"}
    unchecked = [f"{doc.name}:{line}: {printed}: {why}" for doc in checked
                 for line, printed, why in include_tables.unchecked_decimals(
                     doc.name, doc.read_text())]
    assert not unchecked, "numbers no source file holds:\n" + "\n".join(unchecked)


def test_every_source_comment_names_a_file():
    include_tables = load_include_tables()
    for doc in include_tables.DOCS:
        for line in doc.read_text().splitlines():
            source = include_tables.SOURCE.match(line)
            if source:
                for name in source.group(1).split():
                    assert (include_tables.REPO / name).is_file(), f"{doc.name}: {name}"


def _doc(tmp_path, prose):
    (tmp_path / "r.json").write_text(
        '{"kappa": 1.2042165, "kappa_err": 0.0592189, "chi2": 3.27, "drift_fraction": 0.00018404,'
        ' "note": "dt sqrt(T_hot) / h = 0.0108 is above 0.005"}')
    (tmp_path / "r.csv").write_text("T,kappa,kappa_err\n0.54,3.390,0.56\n")
    return "# A document\n\nno decimal here but 18 and 4(18x18)\n<!-- source: r.json r.csv -->\n" + prose


def test_the_checker_passes_the_numbers_of_the_source(tmp_path):
    include_tables = load_include_tables()
    text = _doc(tmp_path, "kappa = 1.204 +/- 0.059 (1.20 +/- 0.06), drift 0.018 %, dt sqrt(T_hot)/h"
                          " = 0.011, kappa 3.39 +/- 0.56 at -0.54\n"
                          "`-var dt 7.77` and\n\n```\n9.99\n```\n    8.88 indented\n")
    assert include_tables.unchecked_decimals("x.md", text, tmp_path) == []


def test_the_checker_fails_a_changed_number(tmp_path):
    include_tables = load_include_tables()
    cases = {"kappa = 1.21": "1.21",                     # the value changed
             "kappa = 1.2043": "1.2043",                  # its last digit changed
             "kappa = 1.204 +/- 0.07": "1.204 +/- 0.07",  # its error changed
             "kappa 3.27 +/- 0.059": "3.27 +/- 0.059",    # two numbers of the file, not a pair
             "drift 0.03 %": "0.03"}
    for prose, printed in cases.items():
        bad = include_tables.unchecked_decimals("x.md", _doc(tmp_path, prose + "\n"), tmp_path)
        assert [b[1] for b in bad] == [printed], (prose, bad)


def test_a_decimal_needs_a_source_and_a_heading_ends_one(tmp_path, monkeypatch):
    include_tables = load_include_tables()
    text = _doc(tmp_path, "kappa 1.204\n## Next section\nkappa 1.204\n")
    assert include_tables.unchecked_decimals("x.md", text, tmp_path) == [
        (7, "1.204", "no source comment names its file")]
    monkeypatch.setattr(include_tables, "CONSTANTS", {"x.md": {"1.204": "a constant"}})
    assert include_tables.unchecked_decimals("x.md", text, tmp_path) == []


def test_included_blocks_are_not_prose(tmp_path):
    include_tables = load_include_tables()
    (tmp_path / "t.md").write_text("| 5.55 |\n")
    text = "x\n<!-- include t.md -->\n| 5.55 |\n<!-- end include -->\n"
    assert include_tables.unchecked_decimals("x.md", text, tmp_path) == []
