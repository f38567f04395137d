"""Synthetic data for the tests: correlated noise and record files in the decks' layout.

No LAMMPS: numpy series with known statistics, and files written the way fix
ave/time and fix ave/chunk write them (header lines included), so that the
readers and estimators can be tested against the truth.
"""

import numpy as np
from scipy.signal import lfilter


def ar1(rng, n, phi, sigma, shape=()):
    """AR(1) series x[i] = phi x[i-1] + noise along axis 0, of shape (n,) + shape.

    Stationary from the first sample: standard deviation sigma, autocorrelation
    sigma^2 phi^k at lag k (an integrated correlation time (1 + phi) / (1 - phi)
    samples).
    """
    noise = rng.normal(size=(n,) + shape) * sigma * np.sqrt(1.0 - phi**2)
    noise[0] = rng.normal(size=shape) * sigma
    return lfilter([1.0], [1.0, -phi], noise, axis=0)


def two_exponential(rng, n, timestep, times, weights, shape=()):
    """A sum of two AR(1) series sampled every timestep, and its Green-Kubo integral.

    The autocorrelation is sum_i weights[i] exp(-t / times[i]) at the sampled
    lags; the integral returned is STACIE's discrete one, timestep (c_0 / 2 +
    sum_k>0 c_k), i.e. timestep sum_i weights[i] (1 + phi_i) / (2 (1 - phi_i)).
    """
    phis = [np.exp(-timestep / time) for time in times]
    x = sum(ar1(rng, n, phi, np.sqrt(weight), shape) for phi, weight in zip(phis, weights))
    integral = timestep * sum(w * (1 + phi) / (2 * (1 - phi)) for phi, w in zip(phis, weights))
    return x, integral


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
