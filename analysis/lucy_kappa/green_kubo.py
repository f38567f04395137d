"""Green-Kubo integrals of equilibrium time series.

The estimate is STACIE's (G. Toraman and T. Verstraelen, molmod.github.io/stacie):
the power spectrum of the sequences, fitted near zero frequency with a Lorentz
model (one exponential correlation time) over a cutoff that STACIE chooses and
marginalises, so the error includes the uncertainty of the cutoff.  The running
integral of the autocorrelation function, cut where it stops rising (the
plateau rule), is kept as a diagnostic: on series of known integral it is
biased low and its error covers the truth far less often than 68 %
(tests/test_green_kubo.py, studies/green_kubo/coverage.py).

Units follow the caller: sequences in their own units sampled every timestep,
times a prefactor, give the integral prefactor * integral_0^inf <x(0) x(t)> dt.
"""

import importlib
import importlib.metadata
import math
from typing import NamedTuple

import numpy as np

from . import stats
from .results import GreenKuboIntegral, RunningIntegral

# STACIE's own sanity thresholds (stacie.estimate.summarize_results and the
# Lorentz model's recommended simulation time)
MIN_NEFF_PER_PARAMETER = 20
SEQUENCE_TIMES_PER_CORRTIME = 20 * math.pi
MAX_ZSCORE = 2.0
MIN_SEGMENTS = 4
# where the quick start installs it (README): the site folder of Debian's Python, which the
# venv, the tests and the decks' embedded Python all see
STACIE_INSTALL = ("pip install --no-deps --target /usr/local/lib/python3.11/dist-packages "
                  "stacie==1.3.0 (Debian's Python) or pip install stacie==1.3.0")
# GreenKuboIntegral's fields that STACIE's fit gives (None when it finds none)
STACIE_FIELDS = ("value", "error", "corrtime_exp", "corrtime_exp_err", "cutoff_frequency",
                 "neff", "parameters", "cost_zscore", "criterion_zscore")


def import_stacie():
    """The stacie module, a dependency of the package like numpy (pyproject.toml)."""
    try:
        return importlib.import_module("stacie")
    except ImportError as error:
        raise ImportError(f"the Green-Kubo analysis needs STACIE ({error}); install it with "
                          f"{STACIE_INSTALL}") from None


def stacie_version():
    """The installed STACIE's version string."""
    import_stacie()
    return importlib.metadata.version("stacie")


def segments(x, count):
    """x (n,) or (n, k) cut into count consecutive pieces of equal length.

    Returns (count, length, k); the last n - count * length samples are dropped.
    """
    x = np.asarray(x, dtype=float)
    x = x.reshape(len(x), -1)
    length = len(x) // count
    if count < MIN_SEGMENTS or length < 2:
        raise ValueError(f"{len(x)} samples cannot be cut into {count} segments: need at "
                         f"least {MIN_SEGMENTS} segments of 2 samples or more")
    return x[:count * length].reshape(count, length, x.shape[1])


def spectral_integral(pieces, prefactor, timestep, running, model=None):
    """STACIE's estimate of the autocorrelation integral, as a GreenKuboIntegral.

    pieces: (segments, length, components) as segments() returns; every
    component of every segment is one independent sequence; prefactor: turns
    integral_0^inf <x(0) x(t)> dt into the coefficient; timestep: spacing of
    the samples (time units); running: the plateau rule's RunningIntegral of the
    same pieces, kept as a diagnostic (None: not computed); model: STACIE's
    spectrum model, its Lorentz model by default (the analysis's; a model
    without a correlation time leaves corrtime_exp None).
    """
    stacie = import_stacie()
    sequences = np.ascontiguousarray(np.moveaxis(np.asarray(pieces, dtype=float), 2, 1)
                                     ).reshape(-1, pieces.shape[1])
    layout = {"sequences": len(sequences), "sequence_time": float(pieces.shape[1] * timestep),
              "running": running}
    spectrum = stacie.compute_spectrum(sequences, prefactors=prefactor, timestep=timestep)
    try:
        result = stacie.estimate_acint(spectrum, model or stacie.LorentzModel(),
                                       rng=np.random.default_rng(0))
    except ValueError as failure:  # no cutoff frequency with a usable fit
        return GreenKuboIntegral(**dict.fromkeys(STACIE_FIELDS), fit_failure=str(failure),
                                 **layout)
    props = result.props
    return GreenKuboIntegral(
        value=float(result.acint), error=float(result.acint_std),
        corrtime_exp=float(props["corrtime_exp"]) if "corrtime_exp" in props else None,
        corrtime_exp_err=float(props["corrtime_exp_std"]) if "corrtime_exp" in props else None,
        cutoff_frequency=float(result.fcut), neff=float(result.neff),
        parameters=len(props["pars"]), cost_zscore=float(props["cost_zscore"]),
        criterion_zscore=float(props["criterion_zscore"]), fit_failure=None, **layout)


def integral_warnings(name, integral):
    """What STACIE's sanity checks say against the integral `name` (a list of sentences)."""
    if integral.fit_failure:
        r = integral.running
        return [f"STACIE found no Green-Kubo estimate of {name} ({integral.fit_failure}): "
                f"run longer; the plateau rule gives {r.value:.4g} +/- {r.error:.2g}"]
    found = []
    needed = MIN_NEFF_PER_PARAMETER * integral.parameters
    if integral.neff < needed:
        found.append(f"the Green-Kubo fit of {name} rests on {integral.neff:.0f} spectrum "
                     f"points, fewer than STACIE's {needed}: run longer")
    needed_time = SEQUENCE_TIMES_PER_CORRTIME * integral.corrtime_exp
    if integral.sequence_time < needed_time:
        found.append(f"the sequences of {name} last {integral.sequence_time:.3g} time units, "
                     f"less than 20 pi times its correlation time ({needed_time:.3g}): "
                     "run longer")
    for label, zscore in (("regression cost", integral.cost_zscore),
                          ("cutoff criterion", integral.criterion_zscore)):
        if zscore > MAX_ZSCORE:
            found.append(f"the {label} Z-score of {name}'s spectrum fit is {zscore:.2g} "
                         f"(> {MAX_ZSCORE:g}): the Lorentz model does not describe its "
                         "spectrum")
    return found


# ---------------------------------------------------------------- running integral (diagnostic)

class RunningIntegrals(NamedTuple):
    """Running integrals of every segment (running_integrals): t (max_lag + 1,), time
    units; acf, integrals (segments, max_lag + 1): the autocorrelation (units of x^2) and
    its trapezoidal integral from 0 to t (x^2 times time)."""

    t: np.ndarray
    acf: np.ndarray
    integrals: np.ndarray


class SegmentMean(NamedTuple):
    """The mean over segments and its Student-t corrected standard error (segment_mean):
    arrays of the shape of one segment's values, in their units."""

    mean: np.ndarray
    error: np.ndarray


def autocorrelation(x, max_lag):
    """Time autocorrelation <x(0) x(t)> for lags 0..max_lag, averaged over columns.

    x: (n,) or (n, k) samples at equal spacing.  Each lag is normalised by the
    number of pairs it has (n - lag), by FFT with zero padding.  Returns (max_lag + 1,).
    """
    x = np.asarray(x, dtype=float)
    x = x.reshape(len(x), -1)
    n = len(x)
    if not 0 <= max_lag < n:
        raise ValueError(f"max_lag {max_lag} must be in [0, {n}) for {n} samples")
    size = 1 << int(np.ceil(np.log2(2 * n)))
    spectrum = np.fft.rfft(x, size, axis=0)
    products = np.fft.irfft(spectrum * np.conj(spectrum), size, axis=0)[:max_lag + 1]
    return products.mean(axis=1) / (n - np.arange(max_lag + 1))


def running_integrals(pieces, sample_time, max_lag):
    """Running integrals of the autocorrelation of each segment.

    pieces: (segments, length, components); returns RunningIntegrals (t, acf,
    integrals): t (max_lag + 1,), acf and integrals (segments, max_lag + 1), the
    trapezoidal integral of each segment's autocorrelation from 0 to t (units of x^2
    times time).
    """
    if pieces.shape[1] <= max_lag:
        raise ValueError(f"segments of {pieces.shape[1]} samples are not longer than the "
                         f"{max_lag} lags of the integral (run longer or shorten t_max)")
    acf = np.array([autocorrelation(piece, max_lag) for piece in pieces])
    integrals = np.zeros_like(acf)
    integrals[:, 1:] = np.cumsum(0.5 * (acf[:, 1:] + acf[:, :-1]), axis=1) * sample_time
    return RunningIntegrals(np.arange(max_lag + 1) * sample_time, acf, integrals)


def segment_mean(values):
    """SegmentMean: the mean over segments (axis 0) and its Student-t corrected standard
    error."""
    values = np.asarray(values, dtype=float)
    count = len(values)
    error = values.std(axis=0, ddof=1) / np.sqrt(count) * stats.student_factor(count)
    return SegmentMean(values.mean(axis=0), error)


def plateau_time(t, integral, error):
    """First t at which the running integral stops rising beyond its own error.

    The integral over [t, 2t] must change by less than the integral's error at 2t:
    from there on the autocorrelation is lost in its noise.  Returns (t, True), or
    (the last t with a partner 2t in range, False) if no such t exists: then the
    integral is still rising at the longest lag and the cut gives a lower bound.
    """
    half = (len(t) - 1) // 2
    for i in range(1, half + 1):
        if abs(integral[2 * i] - integral[i]) < error[2 * i]:
            return float(t[i]), True
    return float(t[half]), False


def running_integral(pieces, prefactor, sample_time, max_lag, t_cut=None):
    """The plateau rule's RunningIntegral: the segments' mean running integral cut at t_cut
    (None: plateau_time), with the segments' spread as its error and the curve."""
    t, acf, integrals = running_integrals(pieces, sample_time, max_lag)
    integral, error = segment_mean(integrals * prefactor)
    acf_mean, acf_error = segment_mean(acf * prefactor)
    if t_cut is None:
        cut, reached = plateau_time(t, integral, error)
    else:
        cut, reached = float(t_cut), None
    i = min(int(round(cut / sample_time)), max_lag)
    # what the integral still gains from t_cut to 2 t_cut: the size of the cut's bias
    shift = float(integral[min(2 * i, max_lag)] - integral[i])
    stride = max(1, max_lag // 400)
    return RunningIntegral(
        value=float(integral[i]), error=float(error[i]), t_cut=cut, plateau_reached=reached,
        cut_shift=shift,
        curve={"t": t[::stride].tolist(), "integral": integral[::stride].tolist(),
               "integral_err": error[::stride].tolist(), "acf": acf_mean[::stride].tolist(),
               "acf_err": acf_error[::stride].tolist()})
