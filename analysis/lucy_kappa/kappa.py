"""kappa of the Lucy fluid from the block records of one 4(N x M) run.

Fourier's law in each Newtonian strip, kappa = -J_x / (dT/dx), with the flux
J_x measured two ways (method.md):
  flux:       the strip's microscopic heat flux (compute heat/flux) / (N M);
  reservoir:  the heat the thermostats put into the hot reservoir (hot-in) and
              take out of the cold one (cold-out) per unit time, / (2 M),
              since each reservoir feeds two strips through walls of height M.
The gradient dT/dx is the slope of a straight line fitted to the kinetic
temperature profile inside the strip, without the band next to each wall.

Strip newt1 (x in [N, 2N]) lies between cold and hot, so its gradient is
positive and its heat flows towards -x; strip newt2 (x in [3N, 4N]) is its
mirror image.  Combined values orient both strips "downhill": the gradient
G = (g1 - g2) / 2 and the flux (-J1 + J2) / 2.

All errors are block-averaging standard errors (stats.py) of the per-block
series after the equilibration stretch, propagated through ratios by
linearisation.  Units: Lucy-fluid reduced units, m = k = 1, density 1.
"""

import json
import math
from pathlib import Path

import numpy as np

from . import params as deck_params
from . import records, runfolder, theory
from .stats import block_mean, linearised_ratio, minimum_variance, ratio_of_means

MIN_FIT_BINS = 4  # fewest profile bins a strip's straight-line fit may use

# thresholds of the warnings in kappa.json (docs/stability.md)
MAX_DRIFT_FRACTION = 0.01     # |d(conserved energy)/dt| / heat current through the strips
MAX_DRIFT_PER_ATOM = 0.01     # |change of the conserved energy| / (atoms * T) over the run
SIGNIFICANT = 3.0             # standard errors that make a difference significant
WALL_RATE_RANGE = (0.5, 2.0)  # reflections / ideal-gas wall-collision rate
MAX_NH_TEMPERATURE_OFFSET = 0.02  # Nose-Hoover reservoir mean vs target, relative

STRIPS = ("newt1", "newt2")


def strip_bounds(N):
    """x intervals of the four strips (cold, newt1, hot, newt2) for strip length N."""
    return {"cold": (0.0, N), "newt1": (N, 2.0 * N), "hot": (2.0 * N, 3.0 * N),
            "newt2": (3.0 * N, 4.0 * N)}


def fit_mask(x, lo, hi, exclude, binwidth):
    """Bins lying wholly inside [lo + exclude, hi - exclude]."""
    tol = 1e-9 * max(1.0, hi)
    return (x - 0.5 * binwidth >= lo + exclude - tol) & (x + 0.5 * binwidth <= hi - exclude + tol)


def choose_exclude(N, h, binwidth, exclude, automatic):
    """Band to exclude next to each wall, and whether it had to be narrowed.

    With 'auto' the band is h, narrowed for strips too short to leave
    MIN_FIT_BINS bins (e.g. N = 6 with h = 3) to the largest band that
    does.  An explicit band is used as given.
    """
    if not automatic:
        return exclude, False
    widest = 0.5 * (N - MIN_FIT_BINS * binwidth)
    if exclude <= widest:
        return exclude, False
    return max(0.0, np.floor(widest / binwidth) * binwidth), True


def line_fits(x, temperature, mask):
    """Least-squares slope and intercept of T(x) over the masked bins, per block.

    temperature: (nblocks, nbins).  Returns (slopes, intercepts), each (nblocks,).
    """
    xs = x[mask]
    xc = xs - xs.mean()
    ts = temperature[:, mask]
    slopes = (ts - ts.mean(axis=1, keepdims=True)) @ xc / (xc @ xc)
    intercepts = ts.mean(axis=1) - slopes * xs.mean()
    return slopes, intercepts


def _value(estimate):
    return {"value": estimate.value, "error": estimate.error}


def _ratio_value(numerator, denominator):
    """_value(ratio_of_means(...)), or None values when the denominator's mean is zero."""
    if np.mean(denominator) == 0.0:
        return {"value": None, "error": None}
    return _value(ratio_of_means(numerator, denominator))


def conserved_energy(energy, dt, production):
    """Drift of the conserved quantity etotal + E_tstat_cold + E_tstat_hot.

    For fix temp/rescale the thermostat energy is the energy it removed, for
    fix nvt the thermostat's own energy: either way the sum is constant for
    exact dynamics, and its change measures the integration error.  Returns
    (times, values) of the production blocks and the least-squares slope.
    """
    t = energy["step"][production] * dt
    h = (energy["etotal"] + energy["E_tstat_cold"] + energy["E_tstat_hot"])[production]
    slope = float(np.polyfit(t - t.mean(), h, 1)[0]) if t.size >= 2 else 0.0
    return t, h, slope


def wall_collision_rates(flux, energy, p, production):
    """Reflections per unit time and wall length of each strip / ideal-gas estimate.

    A strip has two walls of height M; an ideal gas of density 1 at
    temperature T hits a wall at sqrt(T / (2 pi)) per unit length and time
    (m = k = 1).  Returns {strip: ratio}.
    """
    rates = {}
    M = p["M"]
    for strip in ("cold", "newt1", "hot", "newt2"):
        counts = energy[f"reflections_{strip}"][production]
        t = energy["step"][production] * p["dt"]
        observed = (counts[-1] - counts[0]) / (t[-1] - t[0]) / (2.0 * M)
        temperature = float(np.mean(flux[f"T_{strip}"][production]))
        expected = math.sqrt(max(temperature, 0.0) / (2.0 * math.pi))
        rates[strip] = observed / expected if expected > 0 else float("inf")
    return rates


def _significant(estimate, sigmas=SIGNIFICANT):
    return abs(estimate.value) > sigmas * estimate.error


def analyse(flux, energy, profile, p, exclude=None):
    """kappa and its companions from merged records.

    flux, energy: dicts of per-block arrays (records.read_series);
    profile: records.Profile; p: the run's parameters (params.parse).
    exclude: band next to each wall left out of the fit (None = the run's).
    Returns a JSON-ready dict.
    """
    N, M, dt, block = p["N"], p["M"], p["dt"], p["block"]
    if not (np.array_equal(flux["step"], energy["step"])
            and np.array_equal(flux["step"], profile.steps)):
        spans = ", ".join(f"{name} {len(s)} blocks to step {s[-1] if len(s) else '-'}"
                          for name, s in (("flux", flux["step"]), ("energy", energy["step"]),
                                          ("profile", profile.steps)))
        raise records.RecordError(f"flux, energy and profile records cover different blocks "
                                  f"({spans})")
    steps = flux["step"]
    t_end = steps * dt
    production = t_end - block >= p["equil"] - 1e-9 * block
    nprod = int(production.sum())
    if nprod < 2 * 4:
        raise records.RecordError(
            f"only {nprod} production blocks after equil = {p['equil']}: need at least 8")

    # reservoir heat per block from the thermostats' cumulative energy (energy removed)
    start_step = steps[0] - p["derived"]["blocksteps"]
    previous = {k: np.concatenate([[0.0 if start_step == 0 else np.nan], energy[k][:-1]])
                for k in ("E_tstat_cold", "E_tstat_hot")}
    q_hot = -(energy["E_tstat_hot"] - previous["E_tstat_hot"]) / block / (2.0 * M)
    q_cold = (energy["E_tstat_cold"] - previous["E_tstat_cold"]) / block / (2.0 * M)
    if np.isnan(q_hot[production]).any():
        raise records.RecordError("the first production block has no energy record before it")

    automatic = p.get("exclude", "auto") == "auto"
    band = p["h"] if automatic else float(p["exclude"])
    if exclude is not None:
        band, automatic = float(exclude), False
    band, narrowed = choose_exclude(N, p["h"], p["binwidth"], band, automatic)

    bounds = strip_bounds(N)
    temperature = profile.temperature[production]
    reservoir_T = {"cold": flux["T_cold"][production], "hot": flux["T_hot"][production]}
    area = N * M
    strips, slopes, fluxes = {}, {}, {}
    for strip, orientation, (left, right) in (("newt1", 1.0, ("cold", "hot")),
                                              ("newt2", -1.0, ("hot", "cold"))):
        lo, hi = bounds[strip]
        mask = fit_mask(profile.x, lo, hi, band, p["binwidth"])
        if mask.sum() < 2:
            raise records.RecordError(f"strip {strip}: fewer than 2 bins left after excluding "
                                      f"{band} next to each wall")
        g, c = line_fits(profile.x, temperature, mask)
        j = flux[f"J_{strip}"][production] / area
        slopes[strip], fluxes[strip] = g, j
        jump_lo = g * lo + c - reservoir_T[left]
        jump_hi = g * hi + c - reservoir_T[right]
        strips[strip] = {
            "gradient": _value(block_mean(g)),
            "flux": _value(block_mean(j)),
            "kappa_flux": _ratio_value(-j, g),
            "kappa_reservoir_hot": _ratio_value(orientation * q_hot[production], g),
            "kappa_reservoir_cold": _ratio_value(orientation * q_cold[production], g),
            "kappa_reservoir": _ratio_value(orientation * 0.5 * (q_hot + q_cold)[production], g),
            "temperature_jump_" + left: _value(block_mean(jump_lo)),
            "temperature_jump_" + right: _value(block_mean(jump_hi)),
            "fit_bins": int(mask.sum()),
            "fit_range": [lo + band, hi - band],
        }

    G = 0.5 * (slopes["newt1"] - slopes["newt2"])
    J = 0.5 * (-fluxes["newt1"] + fluxes["newt2"])
    q = 0.5 * (q_hot + q_cold)[production]
    parts = {}
    for part, column in (("kinetic", "Jkin"), ("convective", "Jconv")):
        parts[part] = 0.5 * (-flux[f"{column}_newt1"] + flux[f"{column}_newt2"])[production] / area
    potential_convective = parts["convective"] - parts["kinetic"]
    virial = J - parts["convective"]

    if G.mean() == 0.0:
        raise records.RecordError("the mean temperature gradient is exactly zero: no kappa")
    kappa_flux = ratio_of_means(J, G)
    kappa_reservoir = ratio_of_means(q, G)
    kappa = ratio_of_means(0.5 * (J + q), G)
    # the two estimators share the gradient's noise: their best combination, for comparison
    (flux_value, flux_series), (res_value, res_series) = (linearised_ratio(J, G),
                                                          linearised_ratio(q, G))
    kappa_mv, mv_weights = minimum_variance([flux_value, res_value], [flux_series, res_series])
    half = nprod // 2
    first, second = (ratio_of_means(0.5 * (J + q)[s], G[s])
                     for s in (slice(0, half), slice(half, None)))
    agreement = block_mean(J - q)
    hot_cold = block_mean(q_hot[production] - q_cold[production])

    halves_sigma = (float((second.value - first.value) / np.hypot(first.error, second.error))
                    if first.error > 0 or second.error > 0 else 0.0)

    # ---- checks that the numbers can be trusted (docs/stability.md)
    atoms = 4 * N * M
    heat_current = 2.0 * M * float(np.mean(q))  # energy per unit time through each reservoir
    _, h_values, drift = conserved_energy(energy, dt, production)
    drift_fraction = drift / heat_current if heat_current != 0 else float("inf")
    drift_per_atom = float(h_values[-1] - h_values[0]) / (atoms * p["T"])
    rates = wall_collision_rates(flux, energy, p, production)
    newtonian_T = {s: float(np.mean(flux[f"T_{s}"][production])) for s in STRIPS}
    warnings = list(deck_params.warnings(p))
    if abs(drift_fraction) > MAX_DRIFT_FRACTION:
        warnings.append(f"the conserved energy (etotal + thermostat energies) drifts at "
                        f"{drift:.3g} per time unit, {100 * drift_fraction:.3g} % of the heat "
                        f"current {heat_current:.3g}: the integration is not accurate enough "
                        f"(dt = {dt:g} too large?) and the reservoir estimate is biased")
    if abs(drift_per_atom) > MAX_DRIFT_PER_ATOM:
        warnings.append(f"the conserved energy changed by {drift_per_atom:.3g} k T per atom "
                        "over the production run (dt too large?)")
    for strip, ratio in rates.items():
        if not WALL_RATE_RANGE[0] <= ratio <= WALL_RATE_RANGE[1]:
            warnings.append(f"strip {strip}: {ratio:.3g} times the ideal-gas rate of wall "
                            "collisions; implausible for a fluid of density 1")
    if not kappa.converged:
        warnings.append("the block-averaging error of kappa did not converge (too few "
                        "blocks for the correlation time): kappa_err is a lower bound")
    if not _significant(block_mean(G), 2.0):
        warnings.append(f"the temperature gradient {G.mean():.3g} is within two standard "
                        "errors of zero: kappa and its error are unreliable (run longer)")
    if _significant(agreement):
        warnings.append(f"flux and reservoir estimates disagree by {agreement.value:.3g} +/- "
                        f"{agreement.error:.2g} (more than {SIGNIFICANT:g} sigma)")
    if _significant(hot_cold):
        warnings.append(f"heat into the hot reservoir and out of the cold one differ by "
                        f"{hot_cold.value:.3g} +/- {hot_cold.error:.2g} per unit wall length "
                        "and time: not a steady state, or energy not conserved")
    for k, values in reservoir_T.items():
        target = p["derived"]["T_" + k]
        # Gaussian: exact, up to the 6 digits fix ave/time prints
        if abs(values.mean() / target - 1) > (1e-5 if p["thermostat"] == "G"
                                              else MAX_NH_TEMPERATURE_OFFSET):
            warnings.append(f"{k} reservoir: mean temperature {values.mean():.4g} is not its "
                            f"target {target:.4g}")
    if abs(halves_sigma) > SIGNIFICANT:
        warnings.append(f"kappa of the first and second half of the production run differ "
                        f"by {halves_sigma:.2g} sigma: equilibration too short?")
    lo_T, hi_T = sorted((p["derived"]["T_cold"], p["derived"]["T_hot"]))
    for strip, value in newtonian_T.items():
        if not lo_T <= value <= hi_T:
            warnings.append(f"strip {strip}: mean temperature {value:.4g} lies outside the "
                            f"reservoirs' [{lo_T:.4g}, {hi_T:.4g}]")

    return {
        "kappa": kappa.value,
        "kappa_err": kappa.error,
        "kappa_flux": kappa_flux.value,
        "kappa_flux_err": kappa_flux.error,
        "kappa_reservoir": kappa_reservoir.value,
        "kappa_reservoir_err": kappa_reservoir.error,
        "kappa_reservoir_hot": _value(ratio_of_means(q_hot[production], G)),
        "kappa_reservoir_cold": _value(ratio_of_means(q_cold[production], G)),
        "kappa_minimum_variance": dict(_value(kappa_mv),
                                       weights_flux_reservoir=[float(w) for w in mv_weights]),
        "kappa_enskog": theory.kappa_enskog(p["T"], p["h"]),
        "error_converged": bool(kappa.converged),
        "error_block_size": kappa.block_size,
        "flux_minus_reservoir": _value(agreement),
        "hot_in_minus_cold_out": _value(hot_cold),
        "heat_in_hot": _value(block_mean(q_hot[production])),
        "heat_out_cold": _value(block_mean(q_cold[production])),
        "potential_fraction": _ratio_value(potential_convective + virial, J),
        "potential_convective_fraction": _ratio_value(potential_convective, J),
        "virial_fraction": _ratio_value(virial, J),
        "kinetic_fraction": _ratio_value(parts["kinetic"], J),
        "gradient": _value(block_mean(G)),
        "reservoir_temperature": {k: {"mean": float(v.mean()), "std": float(v.std()),
                                      "target": p["derived"]["T_" + k]}
                                  for k, v in reservoir_T.items()},
        "warnings": warnings,
        "conserved_energy": {"drift_rate": drift, "drift_fraction_of_heat_current":
                             drift_fraction, "change_per_atom_kT": drift_per_atom,
                             "heat_current": heat_current},
        "wall_collision_rate_vs_ideal_gas": rates,
        "strip_temperature": newtonian_T,
        "equilibration_check": {
            "kappa_first_half": _value(first), "kappa_second_half": _value(second),
            "difference_in_sigma": halves_sigma,
        },
        "strips": strips,
        "exclude": band,
        "exclude_narrowed": bool(narrowed),
        "production_blocks": nprod,
        "production_time": nprod * block,
        "N": N, "M": M, "thermostat": p["thermostat"], "T": p["T"], "ratio": p["ratio"],
        "h": p["h"], "dt": dt, "run": p["run"], "equil": p["equil"], "block": block,
    }


def load_folder(folder):
    """(flux, energy, profile, params) of an output folder of inputs/kappa.in."""
    p, meta = runfolder.read_params(folder, deck_params, "kappa")
    p["derived"] = deck_params.derived(p)
    blocksteps = p["derived"]["blocksteps"]
    flux = records.read_series(folder, "flux", records.FLUX_COLUMNS, blocksteps)
    energy = records.read_series(folder, "energy", records.ENERGY_COLUMNS, blocksteps)
    profile = records.read_profile(folder, blocksteps)
    return flux, energy, profile, p, meta


def analyse_folder(folder, write=False, exclude=None):
    """Analyse an output folder; with write=True also write <folder>/kappa.json."""
    flux, energy, profile, p, meta = load_folder(folder)
    try:
        result = analyse(flux, energy, profile, p, exclude=exclude)
    except records.RecordError as error:
        if str(error).startswith(str(folder)):
            raise
        raise records.RecordError(f"{folder}: {error}") from None
    result["wall_seconds"] = meta.get("wall_seconds")
    result["mpi_ranks"] = sorted({s["mpi_ranks"] for s in meta.get("segments", [])})
    result["segments"] = len(meta.get("segments", []))
    if write:
        path = Path(folder) / "kappa.json"
        path.write_text(json.dumps(result, indent=1) + "\n")
    return result


def summary_line(result):
    """One line: kappa with its error, both estimators and the Enskog value."""
    count = len(result.get("warnings", []))
    flag = f" [{count} warning{'s' if count > 1 else ''}: see kappa.json]" if count else ""
    return (f"kappa = {result['kappa']:.4g} +/- {result['kappa_err']:.2g}"
            f" (flux {result['kappa_flux']:.4g} +/- {result['kappa_flux_err']:.2g},"
            f" reservoir {result['kappa_reservoir']:.4g} +/- {result['kappa_reservoir_err']:.2g};"
            f" Enskog {result['kappa_enskog']:.3g}) 4({result['N']}x{result['M']})"
            f" {result['thermostat']} T={result['T']:g}, {result['production_time']:g} time units"
            + flag)
