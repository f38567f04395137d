"""Correlated Gaussian noise with known statistics, for checking the estimators.

Used by the tests and by studies/green_kubo/coverage.py: series whose autocorrelation,
and so whose Green-Kubo integral, is known exactly.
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
