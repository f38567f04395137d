"""Equilibrium properties of the periodic 2d Lucy fluid in the canonical ensemble.

Input: the series that ``inputs/equilibrium.in`` writes to ``samples.dat`` (instantaneous
kinetic energy K, potential energy U and the virial part of the pressure, every few steps of a
Langevin run at temperature T).  Units: LAMMPS lj with m = k = 1; in 2d the "volume" V is the
box area.  Errors are one standard error from block averaging (``stats.block_mean``).

Two independent routes to the heat capacity per particle at constant volume:

- fluctuation: c_v = var(K + U) / (N k T^2), valid in the canonical ensemble only;
- slope: c_v = d<E>/dT / N, from a local polynomial fit of <E>/N across a temperature scan.

The mean-field values for a kernel of unit integral (pairs uncorrelated) are
U/N = (N - 1) / (2 V) and P_virial V = N (N - 1) / (2 V) (any dimension: the virial of
phi integrates to d times its integral).
"""

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .stats import MeanWithError, block_mean

DIMENSION = 2


@dataclass(frozen=True)
class Samples:
    """The series of one canonical run.

    kinetic, potential: total kinetic and potential energy (energy units), shape (n,).
    virial_pressure: virial part of the scalar pressure (energy / area), shape (n,).
    """

    kinetic: np.ndarray
    potential: np.ndarray
    virial_pressure: np.ndarray


@dataclass(frozen=True)
class EquilibriumPoint:
    """Canonical averages at one temperature, per particle or per area.

    T: bath temperature; n_atoms, area: system size (density n_atoms / area).
    energy, kinetic, potential: <E>/N, <K>/N, <U>/N.
    pressure, pressure_kinetic, pressure_virial: P = P_kin + P_virial, P_kin = 2 <K> / (d V).
    cv_fluctuation: var(E) / (N T^2); cv_kinetic_fluctuation: var(K) / (N T^2), which is
        d/2 = 1 exactly in a canonical ensemble (a check of the thermostat).
    drift_sigma: difference of <U>/N between the two halves of the series, in units of its
        error (an equilibration check; |drift_sigma| of a few or more means a transient).
    samples: number of samples.
    """

    T: float
    n_atoms: int
    area: float
    energy: MeanWithError
    kinetic: MeanWithError
    potential: MeanWithError
    pressure: MeanWithError
    pressure_kinetic: MeanWithError
    pressure_virial: MeanWithError
    cv_fluctuation: MeanWithError
    cv_kinetic_fluctuation: MeanWithError
    drift_sigma: float
    samples: int


@dataclass(frozen=True)
class Slope:
    """d y / d T at T0 from a weighted polynomial fit of y(T) over nearby scan points.

    value, error: the derivative and its standard error (from the fit's covariance, times
        sqrt(chi2 / dof) when that exceeds 1); chi2, dof: the fit's quality; temperatures:
        the points used.
    """

    T0: float
    value: float
    error: float
    chi2: float
    dof: int
    temperatures: tuple


def read_samples(path):
    """Read ``samples.dat`` of inputs/equilibrium.in (columns: step, K, U, P_virial)."""
    data = np.loadtxt(Path(path), comments="#", ndmin=2)
    if data.shape[1] != 4:
        raise ValueError(f"{path}: expected 4 columns (step, ke, pe, pvir), got {data.shape[1]}")
    return Samples(kinetic=data[:, 1], potential=data[:, 2], virial_pressure=data[:, 3])


def fluctuation_cv(energy, T, n_atoms):
    """var(energy) / (N k T^2) with the block-averaging error of the variance.

    energy: (n,) series of a canonical run (energy units); T: bath temperature.
    """
    e = np.asarray(energy, dtype=float)
    squared = (e - e.mean()) ** 2 / (n_atoms * T * T)
    return block_mean(squared)


def half_drift(series):
    """(mean of the second half - mean of the first half) / its block-averaging error."""
    x = np.asarray(series, dtype=float)
    n = x.size // 2
    first, second = block_mean(x[:n]), block_mean(x[n:2 * n])
    return float((second.value - first.value) / np.hypot(first.error, second.error))


def analyse(samples, T, n_atoms, area):
    """Canonical averages of one run: an EquilibriumPoint."""
    k, u = samples.kinetic, samples.potential
    p_kin = 2.0 * k / (DIMENSION * area)
    return EquilibriumPoint(
        T=float(T), n_atoms=int(n_atoms), area=float(area),
        energy=block_mean((k + u) / n_atoms),
        kinetic=block_mean(k / n_atoms),
        potential=block_mean(u / n_atoms),
        pressure=block_mean(p_kin + samples.virial_pressure),
        pressure_kinetic=block_mean(p_kin),
        pressure_virial=block_mean(samples.virial_pressure),
        cv_fluctuation=fluctuation_cv(k + u, T, n_atoms),
        cv_kinetic_fluctuation=fluctuation_cv(k, T, n_atoms),
        drift_sigma=half_drift(u / n_atoms),
        samples=int(k.size),
    )


def local_slope(temperatures, values, errors, T0, npoints=5, degree=3):
    """Derivative at T0 of a weighted polynomial fit to the npoints scan points nearest T0.

    Nearness is measured in ln T, since scans are roughly geometric.  The default cubic
    through five points fits E(T) of studies/equilibrium within its errors; a quadratic there
    gives chi2 19 for 2 at T = 0.07, whose curvature bias (+0.005 in c_v) the Birge factor
    sqrt(chi2 / dof) would only partly cover.  The scan variable may be another positive one
    (studies/equilibrium fits P(n) at fixed T for (dP/dn)_T); the Slope's T0 and temperatures
    are then that variable.  Returns a Slope.
    """
    t = np.asarray(temperatures, dtype=float)
    y = np.asarray(values, dtype=float)
    s = np.asarray(errors, dtype=float)
    if npoints > t.size or npoints <= degree:
        raise ValueError(f"need degree < npoints <= {t.size}, got npoints {npoints}, degree {degree}")
    near = np.sort(np.argsort(np.abs(np.log(t / T0)))[:npoints])
    coef, cov = np.polyfit(t[near] - T0, y[near], degree, w=1.0 / s[near], cov="unscaled")
    chi2 = float(np.sum(((np.polyval(coef, t[near] - T0) - y[near]) / s[near]) ** 2))
    dof = npoints - degree - 1
    birge = max(1.0, np.sqrt(chi2 / dof)) if dof > 0 else 1.0
    return Slope(T0=float(T0), value=float(coef[-2]), error=float(np.sqrt(cov[-2, -2]) * birge),
                 chi2=chi2, dof=dof, temperatures=tuple(float(x) for x in t[near]))


def mean_field_potential_energy(n_atoms, area):
    """U / N of uncorrelated pairs for a kernel of unit integral: (N - 1) / (2 V)."""
    return (n_atoms - 1) / (2.0 * area)


def mean_field_virial_pressure(n_atoms, area):
    """P_virial of uncorrelated pairs for a kernel of unit integral: N (N - 1) / (2 V^2)."""
    return n_atoms * (n_atoms - 1) / (2.0 * area * area)
