"""The analysis on synthetic records with a known kappa and known correlated noise.

No LAMMPS here: the records are made with numpy in the layout the deck writes,
so that the estimator and its error bars are tested against the truth.
"""

import dataclasses

import numpy as np
import pytest

from lucy_kappa import records, runfolder
from lucy_kappa.kappa import analyse, analyse_replicas
from lucy_kappa.params import KappaParams
from lucy_kappa.stats import block_mean, blocking_levels, ratio_of_means
from lucy_kappa.synthetic import ar1
from synthetic import write_ave_time


def synthetic_run(rng, kappa=1.3, nblocks=240, phi=0.6, N=18, M=18, gradient=0.002):
    """Records of a 4(N x M) run whose every estimator has expectation kappa."""
    p = KappaParams(N=N, M=M, dt=0.01, equil=0.0, run=nblocks * 10.0, seed=1, sample="10",
                    out="synthetic")
    steps = np.arange(1, nblocks + 1) * 1000
    x = np.arange(0.25, 4 * N, 0.5)
    base = np.where(x < N, 0.035, 0.105)
    base = np.where((x >= N) & (x < 2 * N), 0.05 + gradient * (x - N), base)
    base = np.where((x >= 2 * N) & (x < 3 * N), 0.105, base)
    base = np.where(x >= 3 * N, 0.09 - gradient * (x - 3 * N), base)
    temperature = base + ar1(rng, nblocks, phi, 0.004, shape=(x.size,))
    area, q = N * M, kappa * gradient
    flux = {"step": steps}
    for strip, sign in (("newt1", -1.0), ("newt2", 1.0)):
        j = (sign * q + ar1(rng, nblocks, phi, 0.6 * q)) * area
        flux[f"J_{strip}"] = j
        flux[f"Jconv_{strip}"] = 0.9 * j
        flux[f"Jkin_{strip}"] = 0.7 * j
    flux.update(T_cold=np.full(nblocks, 0.035), T_hot=np.full(nblocks, 0.105),
                T_newt1=np.full(nblocks, 0.07), T_newt2=np.full(nblocks, 0.07))
    heat = q * 2 * M * 10.0  # per block, each reservoir
    energy = {"step": steps, "etotal": np.zeros(nblocks),
              "E_tstat_hot": -np.cumsum(heat + ar1(rng, nblocks, phi, 0.3 * heat)),
              "E_tstat_cold": np.cumsum(heat + ar1(rng, nblocks, phi, 0.3 * heat))}
    for strip in ("cold", "newt1", "hot", "newt2"):  # wall collisions of an ideal gas
        rate = np.sqrt(flux[f"T_{strip}"][0] / (2 * np.pi)) * 2 * M
        energy[f"reflections_{strip}"] = np.round(rate * steps * 0.01)
    profile = records.Profile(steps=steps, x=x, density=np.ones((nblocks, x.size)),
                              temperature=temperature)
    return flux, energy, profile, p


def with_params(run, **changes):
    """A synthetic run's records with other parameters."""
    return (*run[:3], dataclasses.replace(run[3], **changes))


def test_block_mean_error_is_calibrated_for_ar1():
    rng = np.random.default_rng(1)
    phi, n, replicas = 0.9, 4096, 300
    covered, errors = 0, []
    for _ in range(replicas):
        estimate = block_mean(ar1(rng, n, phi, 1.0))
        covered += abs(estimate.value) <= estimate.error
        errors.append(estimate.error)
    exact = np.sqrt((1 + phi) / (1 - phi) / n)
    assert 0.60 <= covered / replicas <= 0.76
    assert np.median(errors) == pytest.approx(exact, rel=0.15)


def test_block_mean_of_white_noise_matches_naive_error():
    rng = np.random.default_rng(2)
    x = rng.normal(size=10000)
    estimate = block_mean(x)
    assert estimate.converged
    assert estimate.error == pytest.approx(1 / 100, rel=0.1)


def test_ratio_of_means_error_is_calibrated():
    rng = np.random.default_rng(3)
    covered = 0
    for _ in range(300):
        a = 2.0 + ar1(rng, 1000, 0.5, 1.0)
        b = 1.0 + ar1(rng, 1000, 0.5, 0.2)
        estimate = ratio_of_means(a, b)
        covered += abs(estimate.value - 2.0) <= estimate.error
    assert 0.60 <= covered / 300 <= 0.76


def test_analysis_recovers_kappa_with_calibrated_errors():
    rng = np.random.default_rng(4)
    truth, replicas = 1.3, 200
    results = [analyse(*synthetic_run(rng, kappa=truth)) for _ in range(replicas)]
    for key in ("kappa", "kappa_flux", "kappa_reservoir"):
        values = np.array([getattr(r, key).value for r in results])
        errors = np.array([getattr(r, key).error for r in results])
        coverage = np.mean(np.abs(values - truth) <= errors)
        assert 0.58 <= coverage <= 0.78, (key, coverage)
        assert values.mean() == pytest.approx(truth, abs=3 * values.std() / np.sqrt(replicas))
    one = results[0]
    assert one.strips["newt1"].fit_bins == 24
    assert one.potential_fraction.value == pytest.approx(0.3, abs=1e-9)
    assert one.virial_fraction.value == pytest.approx(0.1, abs=1e-9)
    assert one.kinetic_fraction.value == pytest.approx(0.7, abs=1e-9)


def test_block_mean_of_replicas_is_calibrated_and_never_spans_two():
    """Independent AR(1) replicas of unequal length, concatenated: the pooled blocking
    error covers the true mean 68 % of the time, and at the level used no block mixes
    replicas (a step between the replicas' means would otherwise leak into the error)."""
    rng = np.random.default_rng(11)
    phi, lengths, trials = 0.9, [2048, 1536, 1024], 300
    covered = 0
    for _ in range(trials):
        x = np.concatenate([ar1(rng, n, phi, 1.0) for n in lengths])
        estimate = block_mean(x, lengths)
        covered += abs(estimate.value) <= estimate.error
    assert 0.60 <= covered / trials <= 0.76
    # constant replicas at different levels: no block straddles them, so the spread is
    # that of the replicas' own blocks only
    steps = np.concatenate([np.full(8, 1.0), np.full(8, 3.0)])
    sizes, errors = blocking_levels(steps, [8, 8])
    assert list(sizes) == [1, 2, 4]
    assert errors[-1] == pytest.approx(np.std([1, 1, 3, 3], ddof=1) / 2)
    with pytest.raises(ValueError, match="do not add up"):
        block_mean(steps, [8, 9])


def test_replicas_merge_into_one_calibrated_kappa():
    """Two replicas of a synthetic run: the merged kappa's error covers the truth 68 % of
    the time and is about 1/sqrt(2) of one replica's; the replicas are listed with their
    own kappa and agree (chi-square)."""
    rng = np.random.default_rng(12)
    truth, trials = 1.3, 150
    merged, single = [], []
    for _ in range(trials):
        first = synthetic_run(rng, kappa=truth)
        second = with_params(synthetic_run(rng, kappa=truth), seed=2, out="synthetic2")
        merged.append(analyse_replicas([first, second]))
        single.append(analyse(*first))
    values = np.array([r.kappa.value for r in merged])
    errors = np.array([r.kappa.error for r in merged])
    assert 0.58 <= np.mean(np.abs(values - truth) <= errors) <= 0.78
    ratio = np.median(errors) / np.median([r.kappa.error for r in single])
    assert ratio == pytest.approx(1 / np.sqrt(2), rel=0.1)
    one = merged[0]
    assert one.production_blocks == 2 * 240
    assert one.replicas.count == 2 and one.replicas.seeds == (1, 2)
    assert one.replicas.kappa[0].value == pytest.approx(single[0].kappa.value)
    p_values = np.array([r.replicas.p_value for r in merged])
    assert 0.4 <= np.mean(p_values > 0.32) <= 0.8  # uniform for agreeing replicas


def test_replicas_of_different_state_points_are_refused():
    first = synthetic_run(np.random.default_rng(13))
    other = with_params(synthetic_run(np.random.default_rng(14), M=9), seed=2, out="synthetic2")
    with pytest.raises(records.RecordError, match="differ in M"):
        analyse_replicas([first, other])


def test_short_strip_narrows_the_excluded_band():
    result = analyse(*synthetic_run(np.random.default_rng(5), N=6, M=6))
    assert result.exclude_narrowed
    assert result.exclude == 2.0
    assert result.strips["newt1"].fit_bins == 4
    assert result.strips["newt1"].fit_range == (8.0, 10.0)


def test_equilibration_blocks_are_left_out():
    run = with_params(synthetic_run(np.random.default_rng(6)), equil=400.0)
    assert analyse(*run).production_blocks == 240 - 40


# ---- reading and merging the segment files


def write_flux(path, steps, value=1.0, last_line_complete=True):
    write_ave_time(path, records.FLUX_COLUMNS, [[s] + [value] * 10 for s in steps])
    if not last_line_complete:
        path.write_text(path.read_text()[:-7])


def test_segments_supersede_records_after_their_start(tmp_path):
    write_flux(tmp_path / "flux.0.dat", range(1000, 9001, 1000), value=1.0)
    write_flux(tmp_path / "flux.5000.dat", range(6000, 12001, 1000), value=2.0)
    series = records.read_series(tmp_path, "flux", records.FLUX_COLUMNS, 1000)
    assert list(series["step"]) == list(range(1000, 12001, 1000))
    assert list(series["J_newt1"]) == [1.0] * 5 + [2.0] * 7


def test_a_just_resumed_segment_that_wrote_nothing_yet_is_read_as_no_records(tmp_path):
    """LAMMPS writes a file's header with its first record: a live folder right after a
    resume has an empty newest file, and the records so far are still readable."""
    write_flux(tmp_path / "flux.0.dat", range(1000, 6001, 1000))
    (tmp_path / "flux.6000.dat").write_text("")
    series = records.read_series(tmp_path, "flux", records.FLUX_COLUMNS, 1000)
    assert list(series["step"]) == list(range(1000, 6001, 1000))
    # an empty file that a later segment follows is damage, not a segment in progress
    write_flux(tmp_path / "flux.7000.dat", range(8000, 9001, 1000))
    with pytest.raises(records.RecordError, match=r"flux\.6000\.dat: no header line"):
        records.read_series(tmp_path, "flux", records.FLUX_COLUMNS, 1000)


def test_columns_are_found_by_the_header_not_by_position(tmp_path):
    """A deck that lists its fix ave/time values in another order is read the same."""
    columns = dict(records.FLUX_COLUMNS)
    rows = [[s] + list(range(1, 11)) for s in range(1000, 4001, 1000)]
    write_ave_time(tmp_path / "flux.0.dat", columns, rows)
    straight = records.read_series(tmp_path, "flux", records.FLUX_COLUMNS, 1000)
    names = list(columns)
    order = names[:1] + names[:0:-1]  # the step first, as LAMMPS writes it
    reordered = {name: columns[name] for name in order}
    write_ave_time(tmp_path / "flux.0.dat", reordered,
                   [[row[names.index(name)] for name in order] for row in rows])
    swapped = records.read_series(tmp_path, "flux", records.FLUX_COLUMNS, 1000)
    assert all(np.array_equal(straight[name], swapped[name]) for name in names)
    assert list(swapped["T_newt2"]) == [10.0] * 4


def test_a_header_without_an_expected_column_names_file_and_column(tmp_path):
    columns = dict(records.FLUX_COLUMNS, T_hot="c_Thot_renamed")
    write_ave_time(tmp_path / "flux.0.dat", columns, [[1000] + [1.0] * 10])
    with pytest.raises(records.RecordError,
                       match=r"flux\.0\.dat: no column c_Thot \(T_hot\) in its header"):
        records.read_series(tmp_path, "flux", records.FLUX_COLUMNS, 1000)


def test_interrupted_segment_with_truncated_line_is_superseded(tmp_path):
    write_flux(tmp_path / "flux.0.dat", range(1000, 7001, 1000), last_line_complete=False)
    with pytest.raises(records.RecordError, match="incomplete"):
        records.read_series(tmp_path, "flux", records.FLUX_COLUMNS, 1000)
    assert runfolder.latest_record_step(tmp_path) == 6000
    # the resumed segment supersedes the half line (it lies after step 5000): dropped
    write_flux(tmp_path / "flux.5000.dat", range(6000, 9001, 1000))
    series = records.read_series(tmp_path, "flux", records.FLUX_COLUMNS, 1000)
    assert list(series["step"]) == list(range(1000, 9001, 1000))
    # ... but a half line in the newest segment is still an error
    write_flux(tmp_path / "flux.5000.dat", range(6000, 9001, 1000), last_line_complete=False)
    with pytest.raises(records.RecordError, match="flux.5000.dat: last line is incomplete"):
        records.read_series(tmp_path, "flux", records.FLUX_COLUMNS, 1000)


@pytest.mark.parametrize("bad, message", [
    ("nan", "NaN"), ("abc", "not a number"), ("1 2", "expected 11 columns")])
def test_malformed_records_name_the_file_and_line(tmp_path, bad, message):
    write_flux(tmp_path / "flux.0.dat", range(1000, 4001, 1000))
    text = (tmp_path / "flux.0.dat").read_text().splitlines()
    fields = text[3].split()
    text[3] = " ".join(fields[:-1] + [bad])
    (tmp_path / "flux.0.dat").write_text("\n".join(text) + "\n")
    with pytest.raises(records.RecordError, match=rf"flux\.0\.dat, line 4: .*{message}"):
        records.read_series(tmp_path, "flux", records.FLUX_COLUMNS, 1000)


def test_missing_blocks_are_reported(tmp_path):
    write_flux(tmp_path / "flux.0.dat", [1000, 2000, 4000])
    with pytest.raises(records.RecordError, match="not contiguous.*after step 2000"):
        records.read_series(tmp_path, "flux", records.FLUX_COLUMNS, 1000)


def test_no_records_is_reported(tmp_path):
    with pytest.raises(records.RecordError, match="no flux"):
        records.read_series(tmp_path, "flux", records.FLUX_COLUMNS, 1000)


def test_minimum_variance_weights_the_precise_estimate_and_is_calibrated():
    from lucy_kappa.stats import minimum_variance
    rng = np.random.default_rng(7)
    covered, weights = 0, []
    for _ in range(300):
        shared = ar1(rng, 800, 0.5, 1.0)
        precise = shared + ar1(rng, 800, 0.5, 0.5)
        noisy = shared + ar1(rng, 800, 0.5, 2.0)
        combined, w = minimum_variance([precise.mean(), noisy.mean()], [precise, noisy])
        covered += abs(combined.value) <= combined.error
        weights.append(w)
    assert np.mean(weights, axis=0)[0] == pytest.approx(16 / 17, abs=0.05)  # 1/0.25 vs 1/4
    assert 0.60 <= covered / 300 <= 0.76


def test_the_interior_state_is_that_of_the_fitted_bins():
    # the synthetic strips' lines, 0.05 + g (x - N) and 0.09 - g (x - 3N), averaged over
    # the fitted bins [N + h, 2N - h]: 0.05 + g N / 2 and 0.09 - g N / 2
    N, g = 18, 0.002
    r = analyse(*synthetic_run(np.random.default_rng(31), N=N, gradient=g))
    newt1, newt2 = (r.strips[s].interior for s in ("newt1", "newt2"))
    for state, line_mean in ((newt1, 0.05 + g * N / 2), (newt2, 0.09 - g * N / 2)):
        assert abs(state.temperature.value - line_mean) < 4 * state.temperature.error
        assert 0 < state.temperature.error < 0.002
        assert state.density.value == 1.0 and state.density_range == (1.0, 1.0)
    # the lowest and highest fitted bins, centres 0.25 inside the band's edges
    low, high = newt1.temperature_range
    assert abs(low - (0.05 + g * 3.25)) < 0.003 and abs(high - (0.05 + g * 14.75)) < 0.003
    pooled = r.interior
    assert pooled.temperature.value == pytest.approx(
        0.5 * (newt1.temperature.value + newt2.temperature.value))
    assert pooled.temperature_range == (min(newt1.temperature_range[0], newt2.temperature_range[0]),
                                        max(newt1.temperature_range[1], newt2.temperature_range[1]))


def test_the_per_block_series_are_typed():
    """production_series gives a RunSeries of numpy arrays, one value per production block."""
    from lucy_kappa.kappa import BlockSeries, RunSeries, StripSeries, exclusion_band, \
        production_series
    flux, energy, profile, p = synthetic_run(np.random.default_rng(30), nblocks=64)
    band, _ = exclusion_band(p)
    run = production_series(flux, energy, profile, p, band)
    assert isinstance(run, RunSeries) and isinstance(run.series, BlockSeries)
    assert run.nprod == 64 and set(run.strips) == {"newt1", "newt2"}
    for field in dataclasses.fields(BlockSeries):
        assert getattr(run.series, field.name).shape == (64,)
    strip = run.strips["newt1"]
    assert isinstance(strip, StripSeries) and strip.walls == ("cold", "hot")
    assert strip.interior_T.shape == strip.interior_n.shape == (64, strip.fit_bins)
    np.testing.assert_array_equal(run.series.G, 0.5 * (strip.g - run.strips["newt2"].g))
    joined = BlockSeries.joined([run.series, run.series])
    assert joined.q.shape == (128,)
    with pytest.raises(dataclasses.FrozenInstanceError):
        run.nprod = 1


def test_seed_mean_is_the_standard_error_of_the_seeds_and_keeps_a_single_runs_error():
    from lucy_kappa.stats import seed_mean
    e = seed_mean([1.0, None, 3.0, float("nan")], [0.5, 9.0, 0.5, 9.0])
    assert e.value == 2.0 and e.error == pytest.approx(1.0)
    assert seed_mean([None, 2.0], [9.0, 0.1]).error == 0.1  # the kept value's own error
    assert np.isnan(seed_mean([2.0]).error)
    assert seed_mean([None, float("nan")]) is None
