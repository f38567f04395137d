#!/usr/bin/env python3
"""Does recording block averages of the series change the Green-Kubo estimates?

inputs/fluid.in records the mean of `average` samples (fix ave/time Nrepeat) so that a long
run's records are small enough to commit between sessions.  This script takes runs recorded
at every sample (average = 1), forms the block averages the deck would have recorded for
larger `average`, and analyses each exactly as lucy_kappa.fluid analyses a run folder.

    .venv/bin/python studies/green_kubo/block_averages.py runs/green_kubo/T0.54_L36_rate0_dt0.01 \
        runs/green_kubo/T0.07_L36_rate0_dt0.02 --average 1 10 20 40

Writes results/green_kubo/block_averages.{json,md}.
"""

import argparse
import dataclasses
import json
from pathlib import Path

from lucy_kappa import fluid
from lucy_kappa.params import ParameterError
from lucy_kappa.study import Study

OUT = Study.of(__file__).results


def block_averaged(series, average):
    """The records fix ave/time would write with Nrepeat = average: each the mean of the
    `average` samples up to and including its step (the step-0 sample opens no block)."""
    blocks = (len(series["step"]) - 1) // average
    out = {name: values[1:1 + blocks * average].reshape(blocks, average).mean(axis=1)
           for name, values in series.items() if name != "step"}
    out["step"] = series["step"][average:1 + blocks * average:average]
    return out


def estimates(folder, averages):
    """Rows of (folder, average, record time, eta, kappa with errors) for one run folder."""
    series, _, p, _ = fluid.load_folder(folder)
    if p.average != 1:
        raise SystemExit(f"{folder} records averages of {p.average} samples already")
    rows = []
    for average in averages:
        try:
            q = dataclasses.replace(p, average=average)
        except ParameterError as refused:  # records must tile the blocks
            print(f"{folder}: average {average} skipped: {refused}")
            continue
        records = block_averaged(series, average)
        production = records["step"] > q.derived.equilsteps
        t_max = 0.2 * production.sum() * q.derived.recordsteps * q.dt / fluid.SEGMENTS
        result = fluid.green_kubo(records, q, production, t_max)
        rows.append({"folder": Path(folder).name, "average": average,
                     "record_time": q.derived.recordsteps * q.dt,
                     **{f"{name}{suffix}": getattr(getattr(result, name), field)
                        for name in ("eta", "kappa")
                        for suffix, field in (("", "value"), ("_err", "error"))}})
    return rows


def markdown(rows):
    lines = ["| run | samples per record | record time | eta | kappa | kappa shift / error |",
             "|---|---|---|---|---|---|"]
    for row in rows:
        base = next(r for r in rows if r["folder"] == row["folder"] and r["average"] == 1)
        shift = (row["kappa"] - base["kappa"]) / base["kappa_err"]
        lines.append(f"| {row['folder']} | {row['average']} | {row['record_time']:g} | "
                     f"{row['eta']:.4g} +/- {row['eta_err']:.2g} | "
                     f"{row['kappa']:.4g} +/- {row['kappa_err']:.2g} | {shift:+.2f} |")
    return "\n".join(lines) + "\n"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folders", nargs="+", help="fluid run folders recorded with average = 1")
    parser.add_argument("--average", type=int, nargs="+", default=[1, 10, 20, 40],
                        help="samples per record to compare (include 1)")
    args = parser.parse_args(argv)
    averages = sorted(set(args.average) | {1})
    rows = [row for folder in args.folders for row in estimates(folder, averages)]
    OUT.mkdir(parents=True, exist_ok=True)
    (OUT / "block_averages.json").write_text(json.dumps(rows, indent=1) + "\n")
    (OUT / "block_averages.md").write_text(markdown(rows))
    print(markdown(rows))


if __name__ == "__main__":
    main()
