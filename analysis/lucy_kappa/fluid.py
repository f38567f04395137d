"""Shear viscosity and heat conductivity of the periodic Lucy fluid (inputs/fluid.in).

Units are LAMMPS lj with k = m = 1: the box area A = L^2, temperature T in energy units.

Green-Kubo (shear_rate = 0, NVE after equilibration), in two dimensions:

    eta   = A / T     integral_0^t_cut < P_xy(0) P_xy(t) > dt
    kappa = 1 / (2 A T^2) integral_0^t_cut < J(0) . J(t) > dt

P_xy is LAMMPS's pressure tensor (P_xy = -sigma_xy); in an isotropic 2d fluid
N_xy = (P_xx - P_yy) / 2 has the same autocorrelation, so eta uses both.  J is
compute heat/flux's total flux, sum_i e_i v_i - S_i v_i (energy x velocity, not
divided by the area); its two components both enter.  The run is cut into
independent segments; each gives its own running integral and the error is the
spread of the segments (Student-t for their number), so the error of the
integral at every t_cut is measured, not modelled.

Nonequilibrium (shear_rate > 0, fix deform with Lees-Edwards boundaries):
eta(rate) = -<P_xy> / rate with P_xy from the peculiar (streaming-free)
velocities, and its block-averaging error.  The heat balance (thermostat heat
over viscous heat) checks that the dynamics dissipate what the measured
stress says they should.
"""

import dataclasses
from pathlib import Path

import numpy as np

from . import records, runfolder, stats
from .fluid_params import FluidParams
from .results import Estimate, GreenKuboIntegral, TransportResult

# name -> column of the record file's header line: the fix ave/time arguments of inputs/fluid.in
SERIES_COLUMNS = {"step": "TimeStep", "pxy": "c_P[4]", "nxy": "v_nxy", "Jx": "c_flux[1]",
                  "Jy": "c_flux[2]", "Jconv_x": "c_flux[4]", "Jconv_y": "c_flux[5]",
                  "temp": "c_Tfluid"}
ENERGY_COLUMNS = {"step": "TimeStep", "etotal": "v_etotal", "temp": "c_Tfluid",
                  "E_thermostat": "v_ethermostat"}
SEGMENTS = 20          # Green-Kubo: independent pieces of the production run
MIN_SEGMENTS = 4
MAX_DRIFT_PER_ATOM = 0.01  # |change of the conserved energy| / (atoms * T) over the run
MAX_HEAT_IMBALANCE = 0.1   # |thermostat heat / viscous heat - 1| in a sheared run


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


def running_integrals(x, sample_time, max_lag, segments=SEGMENTS):
    """Running Green-Kubo integrals of x, one per segment of the series.

    x: (n,) or (n, k) samples every sample_time.  Returns (t, acf, integrals):
    t (max_lag + 1,), acf (segments, max_lag + 1) and integrals (segments,
    max_lag + 1), the trapezoidal integral of each segment's autocorrelation
    from 0 to t (units of x^2 times time).
    """
    x = np.asarray(x, dtype=float)
    length = len(x) // segments
    if segments < MIN_SEGMENTS or length <= max_lag:
        raise ValueError(f"{len(x)} samples in {segments} segments leave {length} per segment: "
                         f"need at least {MIN_SEGMENTS} segments longer than the "
                         f"{max_lag} lags of the integral (run longer or shorten t_max)")
    acf = np.array([autocorrelation(x[k * length:(k + 1) * length], max_lag)
                    for k in range(segments)])
    integrals = np.zeros_like(acf)
    integrals[:, 1:] = np.cumsum(0.5 * (acf[:, 1:] + acf[:, :-1]), axis=1) * sample_time
    return np.arange(max_lag + 1) * sample_time, acf, integrals


def segment_mean(values):
    """Mean over segments (axis 0) and its Student-t corrected standard error."""
    values = np.asarray(values, dtype=float)
    count = len(values)
    error = values.std(axis=0, ddof=1) / np.sqrt(count) * stats.student_factor(count)
    return values.mean(axis=0), error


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


def green_kubo(series, p, production, t_max, t_cut=None, segments=SEGMENTS):
    """eta and kappa from the stress and heat-flux series of an equilibrium run.

    series: dict of SERIES_COLUMNS arrays; production: boolean mask of the
    samples after equilibration; t_max: longest lag, time units; t_cut: upper
    limit of the integrals (None: plateau_time of each).  Returns a dict of
    TransportResult fields: T_mean, t_max, segments, segment_time and, for
    eta, kappa and kappa_convective, a GreenKuboIntegral.
    """
    sample_time = p.sample * p.dt
    max_lag = int(round(t_max / sample_time))
    area = float(p.L) ** 2
    temperature = float(series["temp"][production].mean())

    def components(*names):
        return np.column_stack([series[name][production] for name in names])

    result = {"T_mean": temperature, "t_max": t_max, "segments": segments,
              "segment_time": float(production.sum() // segments * sample_time)}
    scales = {"eta": area / temperature, "kappa": 1.0 / (area * temperature**2)}
    for name, x in (("eta", components("pxy", "nxy")), ("kappa", components("Jx", "Jy")),
                    ("kappa_convective", components("Jconv_x", "Jconv_y"))):
        t, acf, integrals = running_integrals(x, sample_time, max_lag, segments)
        scale = scales["eta" if name == "eta" else "kappa"]
        result[name] = cut_integral(t, acf, integrals * scale, sample_time, t_cut)
    return result


def cut_integral(t, acf, integrals, sample_time, t_cut=None):
    """The GreenKuboIntegral of per-segment running integrals, cut at t_cut or at the plateau.

    t, acf, integrals: as running_integrals returns them (integrals scaled to the
    coefficient); sample_time: the spacing of t.
    """
    max_lag = len(t) - 1
    integral, error = segment_mean(integrals)
    acf_mean, acf_error = segment_mean(acf)
    if t_cut is None:
        cut, reached = plateau_time(t, integral, error)
    else:
        cut, reached = float(t_cut), None
    i = min(int(round(cut / sample_time)), max_lag)
    # what the integral still gains from t_cut to 2 t_cut: the size of the cut's bias
    shift = float(integral[min(2 * i, max_lag)] - integral[i])
    stride = max(1, max_lag // 400)
    return GreenKuboIntegral(
        value=float(integral[i]), error=float(error[i]), t_cut=cut, plateau_reached=reached,
        cut_shift=shift,
        curve={"t": t[::stride].tolist(), "integral": integral[::stride].tolist(),
               "integral_err": error[::stride].tolist(), "acf": acf_mean[::stride].tolist(),
               "acf_err": acf_error[::stride].tolist()})


def sheared_viscosity(series, p, production):
    """eta(shear_rate) = -<P_xy> / shear_rate with its block-averaging error, as
    TransportResult fields."""
    rate = p.shear_rate
    stress = stats.block_mean(series["pxy"][production])
    return {"T_mean": float(series["temp"][production].mean()),
            "eta": Estimate(-stress.value / rate, stress.error / rate),
            "eta_error_converged": stress.converged,
            "normal_stress_difference": float(-2.0 * series["nxy"][production].mean())}


def heat_balance(energy, p, production_start, mean_pxy):
    """Heat the thermostat removes per time unit over the viscous heating -<P_xy> rate A.

    In a steady shear flow the two are equal; E_thermostat is the thermostat's cumulative
    energy, fitted against time over the production run.
    """
    keep = energy["step"] > production_start
    slope = np.polyfit(energy["step"][keep] * p.dt, energy["E_thermostat"][keep], 1)[0]
    return float(slope / (-mean_pxy * p.shear_rate * p.L ** 2))


def energy_drift(energy, p, production_start):
    """Change of the total energy per atom over an NVE production run, in units of T."""
    keep = energy["step"] > production_start
    conserved = energy["etotal"][keep]
    if conserved.size < 2:
        return 0.0
    return float((conserved[-1] - conserved[0]) / (p.L ** 2 * p.T))


def analyse(series, energy, p, t_max=None, t_cut=None):
    """Transport coefficients of one run folder's records, as a TransportResult.

    t_max (Green-Kubo only): longest lag, default a fifth of a segment (the plateau
    search reaches half of it); t_cut: see green_kubo.
    """
    d = p.derived
    production = series["step"] > d.equilsteps
    if production.sum() < MIN_SEGMENTS * 10:
        raise records.RecordError(f"only {production.sum()} production samples: run longer")
    fields = {name: getattr(p, name) for name in ("T", "L", "h", "dt", "shear_rate",
                                                  "shear_dynamics")}
    fields.update(atoms=d.atoms,
                  production_time=float(production.sum() * p.sample * p.dt))
    if p.shear_rate > 0:
        fields.update(method="nemd", **sheared_viscosity(series, p, production))
        fields["heat_balance"] = heat_balance(energy, p, d.equilsteps,
                                              -fields["eta"].value * p.shear_rate)
    else:
        if t_max is None:
            t_max = 0.2 * fields["production_time"] / SEGMENTS
        fields.update(method="green-kubo", **green_kubo(series, p, production, t_max, t_cut))
        # only NVE conserves energy: sheared runs take up the work of the shear
        fields["energy_drift_per_atom"] = energy_drift(energy, p, d.equilsteps)
    return TransportResult(warnings=tuple(checks(p, fields)), **fields)


def checks(p, r):
    """Warnings that the transport coefficients cannot be trusted as they stand.

    p: the run's parameters; r: the TransportResult's fields (a dict).
    """
    warnings = p.warnings()
    if r["method"] == "nemd" and abs(r["heat_balance"] - 1) > MAX_HEAT_IMBALANCE:
        warnings.append(f"the thermostat removes {r['heat_balance']:.3g} times the viscous heat "
                        "-<P_xy> rate A: the equations of motion do not produce the "
                        "imposed shear flow's dissipation, and eta is not the fluid's "
                        "(docs/transport.md)")
    if r["method"] == "green-kubo":
        for name in ("eta", "kappa"):
            if r[name].plateau_reached is False:
                warnings.append(
                    f"the Green-Kubo integral of {name} still rises at t = "
                    f"{r[name].t_cut:g}, half the longest lag: {name} is a lower "
                    "bound (run longer, or give t_max / t_cut)")
        drift = r["energy_drift_per_atom"]
        if abs(drift) > MAX_DRIFT_PER_ATOM:
            warnings.append(f"the conserved energy changed by {drift:.3g} T per atom over "
                            "the production run: the timestep is too large")
    if abs(r["T_mean"] / p.T - 1) > 0.05:
        warnings.append(f"mean temperature {r['T_mean']:.4g} is more than 5 % from "
                        f"T = {p.T:g}")
    return warnings


def load_folder(folder):
    """(series, energy, p, meta) of an inputs/fluid.in output folder."""
    p, meta = runfolder.read_params(folder, FluidParams, "fluid")
    d = p.derived
    series = records.read_series(folder, "series", SERIES_COLUMNS, p.sample)
    energy = records.read_series(folder, "energy", ENERGY_COLUMNS, d.blocksteps)
    return series, energy, p, meta


def analyse_folder(folder, write=False, t_max=None, t_cut=None):
    """Analyse an output folder; with write=True also write <folder>/transport.json."""
    series, energy, p, meta = load_folder(folder)
    result = dataclasses.replace(
        analyse(series, energy, p, t_max=t_max, t_cut=t_cut),
        wall_seconds=meta.get("wall_seconds"),
        mpi_ranks=tuple(sorted({s["mpi_ranks"] for s in meta.get("segments", [])})))
    if write:
        result.write(Path(folder) / runfolder.RESULT_FILES["fluid"])
    return result


def summary_line(result):
    """One line of a TransportResult: eta (and kappa for Green-Kubo) with errors."""
    r = result
    head = f"L={r.L} T={r.T:g} (measured {r.T_mean:.4g})"
    if r.method == "nemd":
        return (f"eta = {r.eta.value:.4g} +/- {r.eta.error:.2g} at shear rate "
                f"{r.shear_rate:g} ({r.shear_dynamics}; heat balance "
                f"{r.heat_balance:.3f}), {head}, {r.production_time:g} time units")
    parts = [f"{name} = {i.value:.4g} +/- {i.error:.2g} (t_cut {i.t_cut:.3g}; "
             f"{i.cut_shift:+.2g} more by 2 t_cut)"
             for name, i in (("eta", r.eta), ("kappa", r.kappa))]
    return f"Green-Kubo: {', '.join(parts)}, {head}, {r.production_time:g} time units"
