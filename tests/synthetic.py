"""Synthetic record files for the tests, in the decks' layout.

No LAMMPS: files written the way fix ave/time and fix ave/chunk write them
(header lines included), so that the readers and estimators can be tested
against the truth.  Correlated noise with known statistics is lucy_kappa.synthetic.
"""

import numpy as np


def write_ave_time(path, columns, rows, fix="records"):
    """Write an ave/time file: its two header lines, then one line per row.

    columns: name -> header word (e.g. records.FLUX_COLUMNS), in file order;
    rows: (nrows, len(columns)) numbers, the step first.
    """
    lines = [f"# Time-averaged data for fix {fix}", "# " + " ".join(columns.values())]
    lines += [" ".join(f"{int(row[0])}" if j == 0 else repr(float(v)) for j, v in enumerate(row))
              for row in np.atleast_2d(rows)]
    path.write_text("\n".join(lines) + "\n")


def write_ave_chunk(path, steps, x, values, count, columns=("density/number", "v_tkin")):
    """Write an ave/chunk file of bins along x: header lines, then a block per step.

    steps: (nblocks,); x: (nbins,) bin centres; values: (nblocks, nbins, len(columns))
    per-bin values named by columns (header words); count: atoms per bin.
    """
    lines = ["# Chunk-averaged data for fix profile_blocks and group all",
             "# Timestep Number-of-chunks Total-count",
             "# Chunk Coord1 Ncount " + " ".join(columns)]
    for step, block in zip(steps, values):
        lines.append(f"{int(step)} {len(x)} {count * len(x)}")
        lines += [f"  {c} {xc} {count} " + " ".join(repr(float(v)) for v in row)
                  for c, (xc, row) in enumerate(zip(x, block), start=1)]
    path.write_text("\n".join(lines) + "\n")
