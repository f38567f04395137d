"""lucy_kappa.green_kubo: STACIE's spectral Green-Kubo estimate, as the fluid analysis calls it.

On synthetic series of known integral, two-exponential correlations like the heat flux and
stress of inputs/fluid.in (a fast decay and a slower one), cut into segments the way
fluid.green_kubo cuts a production run.
"""

import copy
import os
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context

import numpy as np
import pytest
from lucy_kappa.synthetic import two_exponential

from lucy_kappa import green_kubo
from lucy_kappa.fluid import SEGMENTS

# correlation times and weights in samples; 20 segments of 8000 samples each hold ~500
# of the slower correlation time, as the production runs of studies/green_kubo do
TIMES, WEIGHTS = (2.0, 15.0), (0.6, 0.4)
SAMPLES = SEGMENTS * 8000


def estimate(rng, samples=SAMPLES, times=TIMES):
    x, truth = two_exponential(rng, samples, 1.0, times, WEIGHTS, shape=(2,))
    pieces = green_kubo.segments(x, SEGMENTS)
    max_lag = min(int(20 * max(times)), pieces.shape[1] - 1)
    running = green_kubo.running_integral(pieces, 1.0, 1.0, max_lag)
    return green_kubo.spectral_integral(pieces, 1.0, 1.0, running), truth


def test_segments_cut_each_component_into_equal_pieces():
    x = np.arange(21 * 2, dtype=float).reshape(21, 2)
    pieces = green_kubo.segments(x, 4)
    assert pieces.shape == (4, 5, 2)
    assert pieces[1, 0].tolist() == x[5].tolist()  # the 21st sample is dropped


def test_spectral_integral_records_stacie_sanity_figures():
    result, truth = estimate(np.random.default_rng(3))
    assert result.sequences == 2 * SEGMENTS and result.sequence_time == 8000
    assert result.parameters == 3  # the Lorentz model
    assert abs(result.value - truth) < 4 * result.error
    assert result.corrtime_exp == pytest.approx(max(TIMES), rel=0.3)
    assert green_kubo.integral_warnings("kappa", result) == []
    assert green_kubo.stacie_version() == "1.3.0"


def test_too_short_sequences_are_flagged():
    result, _ = estimate(np.random.default_rng(4), samples=SEGMENTS * 200, times=(2.0, 40.0))
    warnings = " ".join(green_kubo.integral_warnings("kappa", result))
    assert "run longer" in warnings


def test_a_run_too_short_for_a_fit_gives_no_estimate_and_says_so():
    x, _ = two_exponential(np.random.default_rng(5), SEGMENTS * 50, 1.0, TIMES, WEIGHTS, (2,))
    pieces = green_kubo.segments(x, SEGMENTS)
    running = green_kubo.running_integral(pieces, 1.0, 1.0, max_lag=10)
    result = green_kubo.spectral_integral(pieces, 1.0, 1.0, running)
    assert result.fit_failure and result.value is None and result.error is None
    assert result.running is running and result.sequences == 2 * SEGMENTS
    (warning,) = green_kubo.integral_warnings("kappa", result)
    assert "no Green-Kubo estimate of kappa" in warning and "run longer" in warning


def z_scores(rng):
    """(z of STACIE's estimate, z of the plateau rule's) of one synthetic run drawn from rng."""
    result, truth = estimate(rng)
    return ((result.value - truth) / result.error,
            (result.running.value - truth) / result.running.error)


@pytest.mark.slow
def test_quoted_errors_cover_the_known_integral_about_68_percent_of_the_time():
    # the 40 runs are the draws of one generator, one after the other (a copy of it is taken
    # before each run's draw); each STACIE fit takes seconds of one core, so they are spread
    # over the cores in fresh interpreters (spawn: the tests' process may hold MPI and LAMMPS)
    rng = np.random.default_rng(11)
    generators = []
    for _ in range(40):
        generators.append(copy.deepcopy(rng))
        two_exponential(rng, SAMPLES, 1.0, TIMES, WEIGHTS, shape=(2,))  # the draw estimate makes
    with ProcessPoolExecutor(len(os.sched_getaffinity(0)), mp_context=get_context("spawn")) as pool:
        z_spectral, z_plateau = np.array(list(pool.map(z_scores, generators))).T
    assert 0.5 <= np.mean(abs(z_spectral) < 1) <= 0.88
    assert 0.7 <= z_spectral.std() <= 1.35 and abs(z_spectral.mean()) < 0.6
    # the plateau rule, kept as a diagnostic, is biased low and overconfident
    assert np.mean(abs(z_plateau) < 1) < 0.5 and z_plateau.mean() < -0.5


def test_the_running_integrals_are_named_arrays():
    """running_integrals and segment_mean give named tuples of numpy arrays (and unpack)."""
    pieces = green_kubo.segments(np.random.default_rng(5).normal(size=(400, 2)), 4)
    curves = green_kubo.running_integrals(pieces, 0.1, 10)
    assert isinstance(curves, green_kubo.RunningIntegrals)
    assert curves.t.shape == (11,) and curves.acf.shape == curves.integrals.shape == (4, 11)
    t, acf, integrals = curves
    mean = green_kubo.segment_mean(integrals)
    assert isinstance(mean, green_kubo.SegmentMean) and mean.mean.shape == mean.error.shape
    np.testing.assert_array_equal(mean.mean, integrals.mean(axis=0))
