"""lucy_kappa.study: the points-file reader, a study's folders and a report's command line; no
LAMMPS."""

from pathlib import Path

import pytest

from lucy_kappa.plugin import REPO_ROOT
from lucy_kappa.study import REPO, Study, read_rows

from conftest import load_study_script


def test_comment_lines_and_blank_lines_are_skipped_wherever_they_are(tmp_path):
    path = tmp_path / "points.csv"
    path.write_text("# a comment before the header, T, L\n"
                    "T,L,note\n"
                    "0.07,24,first\n"
                    "\n"
                    "   # an indented comment between rows\n"
                    "0.54,36,\"a, quoted # inside\"\n"
                    "#0.9,9,commented out\n")
    assert read_rows(path) == [{"T": "0.07", "L": "24", "note": "first"},
                               {"T": "0.54", "L": "36", "note": "a, quoted # inside"}]


def test_a_file_of_comments_only_has_no_rows(tmp_path):
    path = tmp_path / "empty.csv"
    path.write_text("# nothing yet\n")
    assert read_rows(path) == []


def test_every_points_file_of_the_studies_reads():
    files = sorted((REPO_ROOT / "studies").glob("*/*.csv"))
    assert files
    for path in files:
        rows = read_rows(path)
        assert rows and all(not key.startswith("#") for key in rows[0]), path


def test_a_study_is_named_by_its_folder_and_lies_in_the_package_checkout():
    study = Study.of(REPO_ROOT / "studies" / "table1" / "report.py")
    assert REPO == REPO_ROOT
    assert study.name == "table1"
    assert study.points == REPO_ROOT / "studies" / "table1" / "points.csv"
    assert study.results == REPO_ROOT / "results" / "table1"
    assert study.runs == REPO_ROOT / "runs" / "table1"
    assert study.relative(study.results) == Path("results/table1")


def test_a_reports_command_line_has_runs_and_its_own_options():
    study = Study("table1")
    args = study.arguments("Table I.\n\nmore", [])
    assert args.runs is None
    args = study.arguments("Table I.", ["--runs", "runs/table1", "--L", "24"],
                           options=lambda p: p.add_argument("--L", type=int, default=36))
    assert args.runs == Path("runs/table1") and args.L == 24
    assert study.parser("Table I.\nmore").description == "Table I."
    with pytest.raises(SystemExit):
        study.arguments("One answer.", ["--runs", "x"], runs=False)


@pytest.mark.parametrize("name", ["equilibrium", "table1", "transport", "green_kubo",
                                  "long_strips", "width", "timestep", "error_vs_length",
                                  "performance", "stability"])
def test_every_study_has_a_run_entry_and_a_report(name):
    folder = REPO_ROOT / "studies" / name
    assert (folder / "run.py").is_file() and (folder / "report.py").is_file()
    assert not (folder / "run.sh").exists(), "run entries are run.py"


def test_the_run_entries_give_the_commands_of_their_study():
    table1 = load_study_script("studies/table1/run.py")
    command = table1.commands(table1.arguments([]))[0]
    assert "studies/table1/points.csv" in command and "--root" in command
    stability = load_study_script("studies/stability/run.py")
    scripts = [command[1] for command in stability.commands(stability.arguments([]))]
    assert "studies/stability/kill_resume.py" in scripts


def test_a_campaign_study_runs_its_campaign_then_saves_it():
    width = Study("width", repo=REPO_ROOT)
    assert width.campaign_arguments("Width.", ["--jobs", "1"]).jobs == "1"
    assert width.campaign_commands(1) == [
        ["python", "studies/width/campaign.py", "run", "--jobs", "1"],
        ["python", "studies/width/campaign.py", "save"]]
    green_kubo = load_study_script("studies/green_kubo/run.py")
    commands = green_kubo.commands(green_kubo.arguments([]))
    assert commands[0][:2] == ["bin/lucy-kappa", "sweep-fluid"]
    assert commands[1:3] == Study("green_kubo", repo=REPO_ROOT).campaign_commands(2)
