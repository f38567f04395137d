"""Campaigns: deck runs that outlive a working session, their saved states and ledger.

A campaign is a list of run folders in runs/<study>/ (not committed), one per point of a
study's points file (studies/long_strips, studies/green_kubo).  A folder outlives a
session through results/<study>/state/<folder>/, which `save` writes: meta.json, and
xz-compressed every record file and the newest restart file that find_restart would resume
from (a record file of an earlier segment never changes, so the saves of later sessions add
only what is new).  The study keeps that small by its choice of blocks and bins (the long
strips) or of block averages of the series (Green-Kubo).  `run` first restores a folder
that runs/ lacks from its state, then resumes it (the deck's own resume: records after the
restart's step are superseded), so what a killed session computed up to its last `save` is
kept.  `save` also writes to results/<study>/ledger.csv, one row per point and day, the
production time and core-hours of each folder (meta.json's segments,
meta.core_seconds), kappa so far, and the production and core-hours at which kappa's
error would reach the campaign's target: the campaign's ledger and plan.

A study's campaign.py builds its Campaign from its points file and deck kind
(study_campaign: the kind's points rule reads the rows) and calls main(campaign).
"""

import argparse
import csv
import datetime
import lzma
import shutil
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

from . import runfolder
from .deck_run import is_finished
from .kinds import deck_kind
from .lammps_output import RecordError
from .meta import CHECKSUMS, META, core_seconds, read_meta, write_meta
from .plugin import REPO_ROOT
from .segments import RECORD_KINDS, segment_files
from .stats import Estimate
from .study import read_rows

LEDGER_TAIL = ("production_time", "core_hours", "kappa", "kappa_err",
               "projected_time_to_target", "projected_core_hours_to_target")


@dataclass(frozen=True)
class Point:
    """One run of a campaign.

    name: what `--only` selects (e.g. T0.54_N288_M9); variables: deck variables, with run
    (the production to reach, time units) and out (the run folder, relative to the
    repository); labels: the ledger's columns naming the point (e.g. T, N, M).
    """

    name: str
    variables: dict
    labels: dict


@dataclass(frozen=True)
class Projection:
    """kappa so far (an Estimate, kappa's units) and where its error reaches the target,
    the error falling as 1 / sqrt(production): production time (time units) and core-hours."""

    kappa: Estimate
    time_to_target: float
    core_hours_to_target: Optional[float]


@dataclass(frozen=True)
class Campaign:
    """The points of one study's campaign.

    points: Points; results: the study's results folder (state/ and ledger.csv go
    there); kind: the deck kind (kinds.KINDS);
    target: relative error of kappa each point is planned to; repo: repository root.
    """

    points: tuple
    results: Path
    kind: str
    target: float
    repo: Path = REPO_ROOT

    @property
    def state(self):
        return self.results / "state"

    @property
    def ledger(self):
        return self.results / "ledger.csv"

    def folder(self, point):
        return self.repo / point.variables["out"]

    def state_of(self, folder):
        """The folder of folder's saved state: results/<study>/state/<folder name>/."""
        return self.state / Path(folder).name

    def restore(self, folder):
        """Unpack the saved state of folder if runs/ lacks it; True if it did.

        A state saved before restart checksums were recorded (its meta.json has none)
        gets them here: xz's own check (CRC64) of each compressed file has just vouched
        for the bytes unpacked, so the restored restart file resumes verified.
        """
        folder, saved = self.repo / folder, self.state_of(folder)
        if (folder / META).exists() or not (saved / META).exists():
            return False
        files = sorted(saved.iterdir())
        # save() writes plain files only; anything else is not a state of this campaign
        if any(path.is_symlink() or not path.is_file() for path in files):
            raise SystemExit(f"{saved}: not a saved state of this campaign (links or folders)")
        folder.mkdir(parents=True, exist_ok=True)
        for path in files:
            if path.suffix == ".xz":
                (folder / path.stem).write_bytes(lzma.decompress(path.read_bytes()))
            else:
                shutil.copyfile(path, folder / path.name)
        meta = read_meta(folder)
        if CHECKSUMS not in meta:
            meta[CHECKSUMS] = {
                path.name: runfolder.file_sha256(path)
                for _, path in segment_files(folder, "restart")}
            write_meta(folder, meta)
        return True

    def save(self, folder):
        """Write folder's continuation to its state folder: meta.json, every record file
        and the newest usable restart file, each xz-compressed.  Returns the restart's
        step (None: nothing to save yet).

        A record file of an earlier segment no longer changes, so its compressed copy
        stays the same bytes (and the same git object).  The order keeps a save that is
        cut short usable: records first (longer records beside an older restart are
        superseded on resume), then the restart, then meta.json, then the old restart
        goes.
        """
        folder = self.repo / folder
        restart = runfolder.find_restart(folder)
        if restart is None:
            return None
        saved = self.state_of(folder)
        saved.mkdir(parents=True, exist_ok=True)
        records = [path for kind in RECORD_KINDS
                   for _, path in segment_files(folder, kind)]
        for path in records + [restart[1]]:
            _write_if_changed(saved / f"{path.name}.xz",
                              lzma.compress(path.read_bytes(), preset=6))
        _write_if_changed(saved / META, (folder / META).read_bytes())
        kept = {META} | {f"{path.name}.xz" for path in records + [restart[1]]}
        for path in saved.iterdir():
            if path.name not in kept:  # an older restart, or a record file the deck dropped
                path.unlink()
        return restart[0]

    def cost(self, folder):
        """(production time units reached, core-hours) of a run folder, from meta.json."""
        meta = read_meta(self.repo / folder)
        p = meta["params"]
        restart = runfolder.find_restart(self.repo / folder)
        reached = (restart[0] * float(p["dt"]) - float(p["equil"])) if restart else 0.0
        return max(reached, 0.0), core_seconds(meta) / 3600.0

    def kappa(self, folder):
        """kappa's Estimate so far, or None if the records cannot be analysed yet (or
        STACIE finds no estimate in them)."""
        try:
            kappa = deck_kind(self.kind).analysis.analyse_folder(self.repo / folder).kappa
        except (RecordError, ValueError):  # too few blocks, samples or segments so far
            return None
        return kappa.estimate()  # a GreenKuboIntegral's is None without STACIE's estimate

    def projection(self, folder, reached, core_hours):
        """The Projection of folder, None if it cannot be analysed yet; reached and
        core_hours as cost(folder) gives them."""
        kappa = self.kappa(folder)
        if kappa is None:
            return None
        needed = reached * (kappa.relative_error() / self.target) ** 2
        return Projection(kappa, needed,
                          core_hours / reached * needed if reached else None)

    def run_point(self, point, ranks=1):
        """Restore, then run or resume one point to its run length: its lammps_command.Job of
        `ranks` MPI ranks on the LAMMPS of $LUCY_KAPPA_LMP (else lmp), through the launcher
        of lucy-kappa run (deck_run.run_deck; the folders are relative to the repository
        root, where a campaign runs).  Returns 0, or 1 if the run failed (its error
        printed); a stop asked for by SIGINT or SIGTERM (`run` holds
        stopping.stop_on_signals) goes up as stopping.Stopped."""
        from .deck_run import run_deck
        from .lammps_command import Job, RunError, check_job
        from .stopping import STOPPING
        STOPPING.check()  # a point queued behind a stopped one neither starts nor says so
        folder = point.variables["out"]
        restored = self.restore(folder)
        origin = f", restored from {self.state_of(folder)}" if restored else ""
        print(f"{point.name}: running {folder}{origin}", flush=True)
        try:
            result = run_deck(check_job(Job(kind=self.kind, variables=point.variables,
                                            ranks=ranks), repo=self.repo), label=point.name)
        except (RunError, ValueError, OSError) as error:
            print(f"{point.name}: {error}", flush=True)
            return 1
        print(f"{point.name}: {deck_kind(self.kind).analysis.summary_line(result)}", flush=True)
        return 0

    def ledger_row(self, point, date):
        """The ledger's row of a point that has a folder in runs/."""
        folder = point.variables["out"]
        reached, core_hours = self.cost(folder)
        plan = self.projection(folder, reached, core_hours)
        row = {"date": date, "folder": Path(folder).name, **point.labels,
               "production_time": f"{reached:g}", "core_hours": f"{core_hours:.3f}"}
        if plan:
            row.update(kappa=f"{plan.kappa.value:.5g}", kappa_err=f"{plan.kappa.error:.3g}",
                       projected_time_to_target=f"{plan.time_to_target:.3g}")
            if plan.core_hours_to_target:
                row["projected_core_hours_to_target"] = f"{plan.core_hours_to_target:.3g}"
        return row

    def write_ledger(self, rows):
        """Add rows to the ledger; a later save of the same point and day replaces the
        earlier row."""
        replaced = {(row["date"], row["folder"]) for row in rows}
        kept = []
        if self.ledger.exists():
            with open(self.ledger, newline="") as handle:
                kept = [row for row in csv.DictReader(handle)
                        if (row["date"], row["folder"]) not in replaced]
        columns = ("date", "folder", *self.points[0].labels, *LEDGER_TAIL)
        self.results.mkdir(parents=True, exist_ok=True)
        with open(self.ledger, "w", newline="") as handle:
            writer = csv.DictWriter(handle, columns)
            writer.writeheader()
            writer.writerows(kept + rows)

    def status_line(self, point):
        """One line on how far a point has come."""
        folder = point.variables["out"]
        if not (self.repo / folder / META).exists():
            where = ("saved state" if (self.state_of(folder) / META).exists()
                     else "not started")
            return f"{point.name}: {where}"
        reached, core_hours = self.cost(folder)
        line = (f"{point.name}: {reached:g} of {point.variables['run']} time units, "
                f"{core_hours:.2f} core-hours")
        plan = self.projection(folder, reached, core_hours)
        if plan:
            line += (f"; kappa {plan.kappa.value:.4g} +/- {plan.kappa.error:.2g}: "
                     f"{self.target:.0%} at about {plan.time_to_target:.3g} time units")
            if plan.core_hours_to_target:
                line += f", {plan.core_hours_to_target:.3g} core-hours"
        return line


def kind_points(path, kind, runs, repo=REPO_ROOT):
    """The Points of a campaign of deck kind: one per row of the points file at path, as the
    kind's points rule reads it (kinds.DeckKind.point), its folder in runs."""
    points = []
    for row in read_rows(path):
        spec = deck_kind(kind).point(row)
        out = str((Path(runs) / spec.folder).relative_to(repo))
        points.append(Point(spec.name, dict(spec.variables, out=out), spec.labels))
    return _distinct(points, path)


def finished_points(path, kind, runs, repo=REPO_ROOT):
    """(Point, row) of each row of the points file at path whose folder in runs holds a
    finished run (deck_run.is_finished: its result file, its parameters, its last step)."""
    return [(point, row) for point, row in zip(kind_points(path, kind, runs, repo),
                                               read_rows(path))
            if is_finished(Path(repo) / point.variables["out"], point.variables, kind)]


def study_campaign(points_file, kind, target, repo=REPO_ROOT):
    """The Campaign of studies/<study>/<points_file>: its folders in runs/<study>/, its state
    and ledger in results/<study>/; kind: the deck kind (kinds.KINDS), whose points rule
    reads the rows; target: relative error of kappa each point is planned to."""
    study = Path(points_file).parent.name
    return Campaign(kind_points(points_file, kind, Path(repo) / "runs" / study, repo),
                    Path(repo) / "results" / study, kind=kind, target=target, repo=repo)


def merge_table(path, rows, columns, order=None):
    """Write rows into the CSV at path, replacing its rows of the same folder and keeping the
    others (the points of folders that this session did not restore); returns all rows, in
    the order of the key function order (default: by folder)."""
    kept = {row["folder"]: row for row in read_rows(path)} if Path(path).exists() else {}
    kept.update((row["folder"], row) for row in rows)
    merged = sorted(kept.values(), key=order or (lambda row: row["folder"]))
    with open(path, "w", newline="") as handle:
        writer = csv.DictWriter(handle, columns)
        writer.writeheader()
        writer.writerows(merged)
    return merged


def _distinct(points, path):
    """points, refused when two share a name or a folder."""
    for what in ("name", "folder"):
        keys = [p.name if what == "name" else p.variables["out"] for p in points]
        repeated = sorted({key for key in keys if keys.count(key) > 1})
        if repeated:
            raise SystemExit(f"{path}: two rows of one {what}: {', '.join(repeated)}")
    return tuple(points)


def _write_if_changed(path, data):
    """Write data to path through a temporary file, unless path holds it already."""
    if path.exists() and path.read_bytes() == data:
        return
    partial = path.with_name(path.name + ".partial")
    partial.write_bytes(data)
    partial.replace(path)


def cmd_run(campaign, args):
    points = [p for p in campaign.points if not args.only or p.name in args.only]
    unknown = set(args.only or ()) - {p.name for p in campaign.points}
    if unknown:
        raise SystemExit(f"no such point: {', '.join(sorted(unknown))} (points: "
                         f"{', '.join(p.name for p in campaign.points)})")
    from .stopping import stop_on_signals
    with stop_on_signals(), ThreadPoolExecutor(args.jobs) as pool:
        codes = pool.map(lambda point: campaign.run_point(point, args.np), points)
        for point, code in zip(points, codes):
            print(f"{point.name}: {'finished' if code == 0 else 'failed'}", flush=True)


def cmd_save(campaign, args):
    today = datetime.date.today().isoformat()
    rows = []
    for point in campaign.points:
        folder = point.variables["out"]
        if not (campaign.repo / folder / META).exists():
            continue
        step = campaign.save(folder)
        rows.append(campaign.ledger_row(point, today))
        print(f"{point.name}: saved at step {step}: {rows[-1]['production_time']} time units "
              f"of production, {rows[-1]['core_hours']} core-hours so far")
    campaign.write_ledger(rows)


def cmd_status(campaign, args):
    for point in campaign.points:
        print(campaign.status_line(point))


def main(campaign, argv=None, description=None):
    """The command line of a study's campaign.py: run, save, status."""
    parser = argparse.ArgumentParser(description=description)
    commands = parser.add_subparsers(dest="command", required=True)
    run = commands.add_parser("run", help="restore and run or resume the points")
    run.add_argument("--jobs", type=int, default=2, help="points at a time")
    run.add_argument("--np", type=int, default=1, help="MPI ranks of each point (default 1)")
    run.add_argument("--only", nargs="*", help="point names, e.g. T0.54_N288_M9")
    run.set_defaults(handler=cmd_run)
    commands.add_parser("save", help="write each folder's continuation and the ledger"
                        ).set_defaults(handler=cmd_save)
    commands.add_parser("status", help="production reached per point"
                        ).set_defaults(handler=cmd_status)
    args = parser.parse_args(argv)
    args.handler(campaign, args)
