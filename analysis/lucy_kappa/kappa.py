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
from pathlib import Path

import numpy as np

from . import records, theory
from .stats import block_mean, ratio_of_means

MIN_FIT_BINS = 4  # fewest profile bins a strip's straight-line fit may use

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
        raise records.RecordError("flux, energy and profile records cover different blocks")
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
            "kappa_flux": _value(ratio_of_means(-j, g)),
            "kappa_reservoir_hot": _value(ratio_of_means(orientation * q_hot[production], g)),
            "kappa_reservoir_cold": _value(ratio_of_means(orientation * q_cold[production], g)),
            "kappa_reservoir": _value(ratio_of_means(
                orientation * 0.5 * (q_hot + q_cold)[production], g)),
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

    kappa_flux = ratio_of_means(J, G)
    kappa_reservoir = ratio_of_means(q, G)
    kappa = ratio_of_means(0.5 * (J + q), G)
    half = nprod // 2
    first, second = (ratio_of_means(0.5 * (J + q)[s], G[s])
                     for s in (slice(0, half), slice(half, None)))
    agreement = block_mean(J - q)
    hot_cold = block_mean(q_hot[production] - q_cold[production])

    return {
        "kappa": kappa.value,
        "kappa_err": kappa.error,
        "kappa_flux": kappa_flux.value,
        "kappa_flux_err": kappa_flux.error,
        "kappa_reservoir": kappa_reservoir.value,
        "kappa_reservoir_err": kappa_reservoir.error,
        "kappa_reservoir_hot": _value(ratio_of_means(q_hot[production], G)),
        "kappa_reservoir_cold": _value(ratio_of_means(q_cold[production], G)),
        "kappa_enskog": theory.kappa_enskog(p["T"], p["h"]),
        "error_converged": bool(kappa.converged),
        "error_block_size": kappa.block_size,
        "flux_minus_reservoir": _value(agreement),
        "hot_in_minus_cold_out": _value(hot_cold),
        "heat_in_hot": _value(block_mean(q_hot[production])),
        "heat_out_cold": _value(block_mean(q_cold[production])),
        "potential_fraction": _value(ratio_of_means(potential_convective + virial, J)),
        "potential_convective_fraction": _value(ratio_of_means(potential_convective, J)),
        "virial_fraction": _value(ratio_of_means(virial, J)),
        "kinetic_fraction": _value(ratio_of_means(parts["kinetic"], J)),
        "gradient": _value(block_mean(G)),
        "reservoir_temperature": {k: {"mean": float(v.mean()), "std": float(v.std()),
                                      "target": p["derived"]["T_" + k]}
                                  for k, v in reservoir_T.items()},
        "equilibration_check": {
            "kappa_first_half": _value(first), "kappa_second_half": _value(second),
            "difference_in_sigma": float((second.value - first.value)
                                         / np.hypot(first.error, second.error))
            if first.error > 0 or second.error > 0 else 0.0,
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
    folder = Path(folder)
    meta_path = folder / "meta.json"
    if not meta_path.is_file():
        raise records.RecordError(f"{folder}: no meta.json (not an output folder of inputs/kappa.in?)")
    try:
        meta = json.loads(meta_path.read_text())
        p = dict(meta["params"], derived=meta["derived"])
    except (json.JSONDecodeError, KeyError) as error:
        raise records.RecordError(f"{meta_path}: unreadable ({error})") from None
    blocksteps = p["derived"]["blocksteps"]
    flux = records.read_series(folder, "flux", records.FLUX_COLUMNS, blocksteps)
    energy = records.read_series(folder, "energy", records.ENERGY_COLUMNS, blocksteps)
    profile = records.read_profile(folder, blocksteps)
    return flux, energy, profile, p, meta


def analyse_folder(folder, write=False, exclude=None):
    """Analyse an output folder; with write=True also write <folder>/kappa.json."""
    flux, energy, profile, p, meta = load_folder(folder)
    result = analyse(flux, energy, profile, p, exclude=exclude)
    result["wall_seconds"] = meta.get("wall_seconds")
    result["mpi_ranks"] = sorted({s["mpi_ranks"] for s in meta.get("segments", [])})
    result["segments"] = len(meta.get("segments", []))
    if write:
        path = Path(folder) / "kappa.json"
        path.write_text(json.dumps(result, indent=1) + "\n")
    return result


def summary_line(result):
    """One line: kappa with its error, both estimators and the Enskog value."""
    return (f"kappa = {result['kappa']:.4g} +/- {result['kappa_err']:.2g}"
            f" (flux {result['kappa_flux']:.4g} +/- {result['kappa_flux_err']:.2g},"
            f" reservoir {result['kappa_reservoir']:.4g} +/- {result['kappa_reservoir_err']:.2g};"
            f" Enskog {result['kappa_enskog']:.3g}) 4({result['N']}x{result['M']})"
            f" {result['thermostat']} T={result['T']:g}, {result['production_time']:g} time units")
