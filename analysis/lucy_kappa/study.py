"""What the scripts of a study (studies/<name>/) share: the checkout, the study's folders, the
reader of points files, the command line of its reports and the commands of its run entry.

Every study has one shape: its points file where its parameters are a list of state points
(studies/<name>/points.csv), a run entry (studies/<name>/run.py) that puts its run folders in
runs/<name>/, and a report (studies/<name>/report.py) that writes only results/<name>/, from
the runs with --runs, else from what results/<name>/ holds.  A script names its study by the
folder it lies in::

    from lucy_kappa.study import REPO, Study
    STUDY = Study.of(__file__)          # STUDY.points, STUDY.results, STUDY.runs

The checkout is the one the package runs decks from (plugin.REPO_ROOT: $LUCY_KAPPA_REPO if
set, else the checkout the package is installed from).
"""

import argparse
import csv
import dataclasses
import json
import math
import os
import shlex
import subprocess
import sys
from pathlib import Path

from .plugin import REPO_ROOT

REPO = REPO_ROOT


def read_result_table(path, result_type, schema_version):
    """folder name -> result_type of a report's table of typed results (a JSON file
    {"schema_version": ..., "points": {folder name: the result's JSON}}); {} where there is
    none yet.  A table of another schema version stops the report (SystemExit)."""
    path = Path(path)
    if not path.exists():
        return {}
    data = json.loads(path.read_text())
    if data.get("schema_version") != schema_version:
        raise SystemExit(f"{path}: schema version {data.get('schema_version')}, this report "
                         f"reads {schema_version}")
    return {name: result_type.from_json(row) for name, row in data["points"].items()}


def to_json(value):
    """A report's typed rows as JSON values: dataclasses (Estimates among them) field by
    field, dicts, lists and tuples item by item, and a non-finite float (an error that could
    not be estimated) as None."""
    if dataclasses.is_dataclass(value):
        return {f.name: to_json(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, dict):
        return {k: to_json(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_json(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def write_result_table(path, table, schema_version, **extra):
    """Write the table of read_result_table (folder name -> typed result) to path, the points
    in folder order, with the JSON-ready entries extra beside them."""
    points = {name: result.to_json() for name, result in sorted(table.items())}
    Path(path).write_text(json.dumps({"schema_version": schema_version, "points": points,
                                      **extra}, indent=1) + "\n")


def read_rows(path):
    """The rows of a CSV file whose '#' lines are comments (points files, campaign tables), as
    dicts of text; blank lines are skipped."""
    with open(path, newline="") as handle:
        return list(csv.DictReader(line for line in handle
                                   if line.strip() and not line.lstrip().startswith("#")))


class Study:
    """The folders of one study: studies/<name>/, its points file, results/<name>/ and
    runs/<name>/ in the checkout repo."""

    def __init__(self, name, repo=REPO):
        self.name = name
        self.repo = Path(repo)
        self.folder = self.repo / "studies" / name
        self.points = self.folder / "points.csv"
        self.results = self.repo / "results" / name
        self.runs = self.repo / "runs" / name

    @classmethod
    def of(cls, script, repo=REPO):
        """The study of a script: the name of the folder it lies in."""
        return cls(Path(script).resolve().parent.name, repo)

    def __repr__(self):
        return f"Study({self.name!r}, repo={str(self.repo)!r})"

    def parser(self, doc, runs=True):
        """The argument parser of one of the study's scripts: its description is the first
        line of doc (the script's __doc__); with runs, --runs ROOT, the root of the study's
        run folders (runs/<name>/), default none: the results committed in results/<name>/
        stand."""
        parser = argparse.ArgumentParser(description=doc.strip().splitlines()[0])
        if runs:
            parser.add_argument("--runs", type=Path, default=None,
                                help=f"root of the run folders ({self.relative(self.runs)}; "
                                     f"default: the committed {self.relative(self.results)})")
        return parser

    def arguments(self, doc, argv=None, runs=True, options=None):
        """A report's command line parsed: parser(doc, runs), with options(parser) adding the
        report's own; argv as for argparse (default sys.argv[1:])."""
        parser = self.parser(doc, runs)
        if options:
            options(parser)
        return parser.parse_args(argv)

    def run_arguments(self, doc, argv=None, options=None):
        """A run entry's command line parsed: its description doc's first line, options(parser)
        adding its own; the words it does not know are kept, in order, as .extra (passed on
        to the command they belong to, as a shell script's "$@")."""
        parser = argparse.ArgumentParser(description=doc.strip().splitlines()[0],
                                         allow_abbrev=False)
        if options:
            options(parser)
        args, extra = parser.parse_known_args(argv)
        args.extra = extra
        return args

    def campaign_arguments(self, doc, argv=None):
        """The command line of a campaign study's run entry: --jobs (default 2)."""
        return self.run_arguments(doc, argv, lambda parser: parser.add_argument(
            "--jobs", default="2", help="runs at a time (default 2)"))

    def campaign_commands(self, jobs):
        """A campaign study's run: its campaign.py run (every point, resumed) and save (each
        folder's continuation and the ledger into results/<study>/state)."""
        campaign = str(self.relative(self.folder / "campaign.py"))
        return [["python", campaign, "run", "--jobs", str(jobs)], ["python", campaign, "save"]]

    def run_campaign(self, doc, argv=None):
        """A campaign study's run entry: campaign_commands with the command line's --jobs."""
        run_commands(self.campaign_commands(self.campaign_arguments(doc, argv).jobs), self.repo)

    def relative(self, path):
        """path relative to the checkout where it lies in it, for messages and tables."""
        path = Path(path)
        return path.relative_to(self.repo) if path.is_relative_to(self.repo) else path


def environ_default(name, default):
    """$name if set and not empty (the run entries' JOBS, NP, PLUGIN, ...), else default."""
    return os.environ.get(name) or default


def run_commands(commands, repo=REPO):
    """Run the commands of a study's run entry one after another from the checkout, each
    printed first; stop at the first that fails with its exit status.  A command is a list of
    words; a first word "python" is this interpreter (the run entry's own Python)."""
    for command in commands:
        command = [sys.executable if word == "python" and i == 0 else str(word)
                   for i, word in enumerate(command)]
        print("+ " + shlex.join(command), flush=True)
        code = subprocess.run(command, cwd=repo).returncode
        if code:
            raise SystemExit(code)
