#!/usr/bin/env python3
"""The 2d long-time tail of the heat current: predicted from the measured transport
coefficients, and measured in the largest Green-Kubo boxes.

Usage, from the repository root (after studies/equilibrium/report.py has c_p):
    .venv/bin/python studies/green_kubo/tail.py [--scratch /tmp/tail]

Prediction (theory notes, lucy_kappa.theory; m = k_B = 1, n = 1): per Cartesian component
C(t) = <J_x(0) J_x(t)> / (k_B T^2 V) -> A / t with A = T c_p / (8 pi (D_T + nu)), D_T =
kappa / (n c_p), nu = eta / (m n); a periodic box's kappa(L) grows like A' ln L, A' = 2 A.
kappa and eta are the constant fits over the box sides of results/green_kubo/green_kubo.json
(their errors times sqrt(chi2 / dof) where that exceeds 1), c_p that of
results/equilibrium/equilibrium.json [constant_pressure]; errors are propagated to first order
(stats.propagate, inputs independent).  Also the crossover scales of a channel of width W:
t_x = W^2 / (4 pi^2 X) for X = nu and D_T + nu, k_y l = 2 pi l / W (l: the heat mean free
path of green_kubo.json), and the box time L^2 / (D_T + nu).

Measurement: the saved states (results/green_kubo/state/<folder>/) of FOLDERS are unpacked into
--scratch (never into runs/, where a campaign runs), their production series cut into SEGMENTS
pieces; in each, C(t) pools J_x and J_y of the square box (lucy_kappa.green_kubo
.running_integrals).  Over lags from START_CORRELATION_TIMES exponential correlation times
(STACIE's, of the box's kappa, results/green_kubo/runs.csv) to the box time L^2 / (D_T + nu)
or half a segment, whichever is shorter, two averages of t C(t): the plain mean over lags,
and the mean over ln t (= integral of C over the window / ln(t2 / t1)), each with the
segments' Student-t error (green_kubo.segment_mean).  Either equals A if the tail is A / t.
The exponential decay of the correlation's body still contributes in the window: at most
kappa e^(-t1 / tau) in the integral (if all of kappa decayed with the slowest time tau), given
as a bound beside each average.

Writes results/green_kubo/tail.{json,md,png}.
"""

import argparse
import csv
import json
import math
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Optional

import numpy as np

from lucy_kappa import fluid, stats, theory
from lucy_kappa import green_kubo as gk
from lucy_kappa.campaign import Campaign
from lucy_kappa.results import Estimate
from lucy_kappa.study import Study

STUDY = Study.of(__file__)
OUT = STUDY.results
EQUILIBRIUM = Study("equilibrium").results / "equilibrium.json"
FOLDERS = ("T0.07_L144_rate0_dt0.02", "T0.54_L144_rate0_dt0.01", "T0.54_L72_rate0_dt0.01")
DENSITY = 1.0
CHANNEL_WIDTH = 9.0            # the strips' M
SEGMENTS = 8                   # independent pieces of each run, for the error
START_CORRELATION_TIMES = 5.0  # window start, in exponential correlation times of kappa
CURVE_BINS = 40                # log-spaced lag bins of the figure's t C(t)


@dataclass(frozen=True)
class Prediction:
    """The tail and crossover scales at one temperature from the measured coefficients.

    T: temperature; c_p (k_B per particle), kappa (k_B / time), eta (mass / time): inputs;
    D_T, nu (area / time); A (units of kappa), A_prime = 2 A: tail amplitude and the box's
    ln L coefficient; channel_time_nu, channel_time_both: W^2 / (4 pi^2 X) for X = nu and
    D_T + nu (time units), W = channel_width; box_times: L^2 / (D_T + nu) by box side (time
    units); mean_free_path: the heat mean free path l (length); k_y_l: 2 pi l / W.
    """

    T: float
    c_p: Estimate
    kappa: Estimate
    eta: Estimate
    D_T: Estimate
    nu: Estimate
    A: Estimate
    A_prime: Estimate
    channel_width: float
    channel_time_nu: Estimate
    channel_time_both: Estimate
    box_times: dict
    mean_free_path: float
    k_y_l: float
    sources: str


@dataclass(frozen=True)
class TailMeasurement:
    """t C(t) of one Green-Kubo box averaged over the window [t_start, t_end] (time units).

    C(t) = <J(0) J(t)> / (k_B T^2 V) per component (x and y pooled), T the run's mean
    temperature.  mean_tC: the plain mean over lags; log_mean_tC: the mean over ln t; both
    None when the window is empty (t_start >= t_end).  remainder_bound_mean,
    remainder_bound_log: what an exponential body kappa e^(-t/tau) / tau would add to each at
    most (tau = tau_exp).  A: the prediction.  window_end_by: "box time" or "segment length".
    curve: t, t C(t) and its error in log-spaced lag bins.
    """

    folder: str
    T: float
    L: int
    T_mean: float
    production_time: float
    segments: int
    segment_time: float
    tau_exp: float
    t_start: float
    t_end: float
    window_end_by: str
    A: Estimate
    mean_tC: Optional[Estimate]
    log_mean_tC: Optional[Estimate]
    remainder_bound_mean: Optional[float]
    remainder_bound_log: Optional[float]
    curve: dict


def birge_scaled(fit):
    """(value, error) of a constant fit, its error times sqrt(chi2 / dof) where that exceeds 1."""
    return fit["value"], fit["error"] * max(1.0, math.sqrt(fit["chi2"] / fit["dof"]))


def predict(T, entry, c_p, box_sides):
    """Prediction at T from green_kubo.json's entry of T and c_p (value, error)."""
    kappa = birge_scaled(entry["fits"]["kappa"]["constant"])
    eta = birge_scaled(entry["fits"]["eta"]["constant"])
    inputs = ([c_p[0], kappa[0], eta[0]], [c_p[1], kappa[1], eta[1]])

    def D_T(cp, k, e):
        return theory.thermal_diffusivity(k, DENSITY, cp)

    def nu(cp, k, e):
        return theory.kinematic_viscosity(e, DENSITY)

    def both(cp, k, e):
        return D_T(cp, k, e) + nu(cp, k, e)

    def estimate(function):
        return Estimate(*stats.propagate(function, *inputs))

    mean_free_path = entry["heat_mean_free_path"]
    return Prediction(
        T=T, c_p=Estimate(*c_p), kappa=Estimate(*kappa), eta=Estimate(*eta),
        D_T=estimate(D_T), nu=estimate(nu),
        A=estimate(lambda cp, k, e: theory.tail_amplitude(T, cp, D_T(cp, k, e), nu(cp, k, e))),
        A_prime=estimate(lambda cp, k, e: theory.periodic_box_log_coefficient(
            T, cp, D_T(cp, k, e), nu(cp, k, e))),
        channel_width=CHANNEL_WIDTH,
        channel_time_nu=estimate(lambda cp, k, e: theory.channel_crossover_time(
            CHANNEL_WIDTH, nu(cp, k, e))),
        channel_time_both=estimate(lambda cp, k, e: theory.channel_crossover_time(
            CHANNEL_WIDTH, both(cp, k, e))),
        box_times={str(L): estimate(lambda cp, k, e, L=L: theory.box_time(L, both(cp, k, e)))
                   for L in box_sides},
        mean_free_path=mean_free_path,
        k_y_l=float(theory.transverse_wavenumber_times_path(CHANNEL_WIDTH, mean_free_path)),
        sources="kappa, eta: constant fits over L of results/green_kubo/green_kubo.json "
                "(error times sqrt(chi2/dof) if > 1); c_p: results/equilibrium/equilibrium.json "
                "[constant_pressure]; l: green_kubo.json [heat_mean_free_path]")


def predictions(green_kubo, equilibrium):
    """Prediction by temperature, for every temperature with both Green-Kubo fits and c_p."""
    cp = equilibrium["constant_pressure"]
    out = {}
    for T, entry in green_kubo["temperatures"].items():
        if T in cp and "fits" in entry:
            sides = sorted(int(L) for L in entry["kappa_by_L"])
            out[T] = predict(float(T), entry, cp[T]["c_p"], sides)
    return out


def restore(folder, scratch):
    """Unpack results/green_kubo/state/<folder> into scratch/<folder> (kept if there already)."""
    Campaign(points=(), results=OUT, kind="fluid", target=0.0, repo=Path(scratch)).restore(folder)
    return Path(scratch) / folder


def exponential_remainder(kappa, tau, t1, t2):
    """Plain and ln t means of t C(t) over [t1, t2] for C(t) = (kappa / tau) e^(-t / tau)."""
    plain = kappa / (t2 - t1) * ((t1 + tau) * math.exp(-t1 / tau)
                                 - (t2 + tau) * math.exp(-t2 / tau))
    log = kappa * (math.exp(-t1 / tau) - math.exp(-t2 / tau)) / math.log(t2 / t1)
    return plain, log


def binned_curve(t, tC):
    """t C(t) of each segment (segments, lags) averaged in log-spaced lag bins: the bins'
    centres, the segments' mean and its error."""
    edges = np.unique(np.geomspace(1, len(t) - 1, CURVE_BINS + 1).astype(int))
    centres, means, errors = [], [], []
    for lo, hi in zip(edges[:-1], edges[1:]):
        mean, error = gk.segment_mean(tC[:, lo:hi].mean(axis=1))
        centres.append(float(t[lo:hi].mean()))
        means.append(float(mean))
        errors.append(float(error))
    return {"t": centres, "tC": means, "tC_err": errors}


def measure(folder, prediction, tau_exp, kappa_box):
    """TailMeasurement of one restored run folder."""
    series, _, p, _ = fluid.load_folder(folder)
    d = p.derived
    if not d.square:
        raise SystemExit(f"{folder}: not a square box; the tail pools J_x and J_y")
    production = series["step"] > d.equilsteps
    sample_time = d.recordsteps * p.dt
    T_mean = float(series["temp"][production].mean())
    pieces = gk.segments(np.column_stack([series["Jx"][production], series["Jy"][production]]),
                         SEGMENTS)
    max_lag = pieces.shape[1] // 2
    t, acf, integrals = gk.running_integrals(pieces, sample_time, max_lag)
    prefactor = 1.0 / (d.volume * T_mean ** 2)
    tC = t * acf * prefactor
    box_time = prediction.box_times[str(p.L)].value
    t_start = START_CORRELATION_TIMES * tau_exp
    t_end, end_by = ((box_time, "box time") if box_time < t[-1]
                     else (float(t[-1]), "segment length"))
    i1, i2 = int(math.ceil(t_start / sample_time)), int(t_end / sample_time)
    measured = {"mean_tC": None, "log_mean_tC": None, "remainder_bound_mean": None,
                "remainder_bound_log": None}
    if i1 < i2:
        plain = gk.segment_mean(tC[:, i1:i2 + 1].mean(axis=1))
        log = gk.segment_mean((integrals[:, i2] - integrals[:, i1]) * prefactor
                              / math.log(t[i2] / t[i1]))
        bound_plain, bound_log = exponential_remainder(kappa_box, tau_exp, t[i1], t[i2])
        measured = {"mean_tC": Estimate(float(plain[0]), float(plain[1])),
                    "log_mean_tC": Estimate(float(log[0]), float(log[1])),
                    "remainder_bound_mean": bound_plain, "remainder_bound_log": bound_log}
    return TailMeasurement(
        folder=Path(folder).name, T=p.T, L=int(p.L), T_mean=T_mean,
        production_time=float(production.sum() * sample_time), segments=SEGMENTS,
        segment_time=float(pieces.shape[1] * sample_time), tau_exp=tau_exp,
        t_start=float(t_start), t_end=float(t_end), window_end_by=end_by, A=prediction.A,
        curve=binned_curve(t, tC), **measured)


def box_rows(path=OUT / "runs.csv"):
    """The rows of the committed runs.csv by folder name."""
    with open(path) as f:
        return {row["folder"]: row for row in csv.DictReader(f)}


def fmt(e, digits=3):
    """An Estimate as 'value +/- error' with `digits` significant digits."""
    return f"{e.value:.{digits}g} +/- {e.error:.2g}"


def verdict(m):
    """One sentence: is t C(t) resolved in the window, and against A."""
    if m.mean_tC is None:
        return (f"no window: {START_CORRELATION_TIMES:g} correlation times ({m.t_start:.0f}) "
                f"come after the box time ({m.t_end:.0f})")
    log = m.log_mean_tC
    resolved = abs(log.value) > 2.0 * log.error
    return (f"{'resolved' if resolved else 'not resolved above noise'}: the ln t mean is "
            f"{log.value / log.error:+.2f} sigma from zero and its error is "
            f"{log.error / m.A.value:.0f} times A")


def markdown(preds, measurements):
    """tail.md as a string."""
    lines = [
        "# The 2d heat-current tail: predicted and measured",
        "",
        "Generated by `studies/green_kubo/tail.py`. Units m = k_B = 1, n = 1; C(t) = <J_x(0) "
        "J_x(t)> / (k_B T^2 V) per component.",
        "",
        "## Predicted from the measured coefficients (estimates from theory)",
        "",
        "A = T c_p / (8 pi (D_T + nu)), A' = 2 A (ln L coefficient of a periodic box), "
        f"channel W = {CHANNEL_WIDTH:g}. Inputs: kappa, eta the constant fits over box sides "
        "(errors times sqrt(chi2/dof) if > 1), c_p from results/equilibrium. The formulas are "
        "mode-coupling asymptotics: the numbers below are what they give, not measurements.",
        "",
        "| T | c_p | kappa | eta | D_T | nu | A | A' | t_x (nu) | t_x (D_T + nu) | box time "
        "L^2/(D_T+nu) | l | k_y l |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for T, p in preds.items():
        boxes = ", ".join(f"L = {L}: {e.value:.3g}" for L, e in p.box_times.items())
        lines.append(f"| {T} | {fmt(p.c_p, 4)} | {fmt(p.kappa)} | {fmt(p.eta)} | {fmt(p.D_T)} "
                     f"| {fmt(p.nu)} | {fmt(p.A)} | {fmt(p.A_prime)} | {fmt(p.channel_time_nu)} "
                     f"| {fmt(p.channel_time_both)} | {boxes} | {p.mean_free_path:.3g} "
                     f"| {p.k_y_l:.2f} |")
    lines += [
        "",
        "## Measured in the largest boxes",
        "",
        f"Window: from {START_CORRELATION_TIMES:g} exponential correlation times tau (STACIE's, "
        "of the box's kappa) to the box time or half a segment; "
        f"{SEGMENTS} segments, Student-t errors. `mean t C`: plain mean over lags; `ln t mean`: "
        "mean over ln t (the integral of C over the window / ln(t2/t1)). `body bound`: the "
        "most the exponential body kappa e^(-t/tau)/tau can add to that mean.",
        "",
        "| box | production | tau | window | mean t C | body bound | ln t mean | body bound "
        "| A predicted | verdict |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for m in measurements:
        window = f"{m.t_start:.0f}-{m.t_end:.0f} ({m.window_end_by})"
        if m.mean_tC is None:
            cells = "- | - | - | -"
        else:
            cells = (f"{fmt(m.mean_tC, 2)} | {m.remainder_bound_mean:.2g} | "
                     f"{fmt(m.log_mean_tC, 2)} | {m.remainder_bound_log:.2g}")
        lines.append(f"| T = {m.T:g}, L = {m.L} | {m.production_time:.0f} | {m.tau_exp:.3g} | "
                     f"{window} | {cells} | {fmt(m.A, 2)} | {verdict(m)} |")
    lines += ["", "## What is established and what is estimated", ""]
    lines += statements(preds, measurements)
    return "\n".join(lines) + "\n"


def statements(preds, measurements):
    """The closing bullets, from the numbers."""
    out = ["- Established (measured, with errors): kappa, eta (Green-Kubo), c_v and the "
           "equation of state (canonical runs), hence c_p, D_T and nu; and the window averages "
           "of t C(t) in the table above, each with its segments' error."]
    out.append("- Estimated (theory applied to the measured values): A, A' and the crossover "
               "scales. They assume the hydrodynamic mode-coupling form holds at these scales; "
               "where k_y l or the mean free path over the box side is not small it need not.")
    for m in measurements:
        if m.mean_tC is None:
            out.append(f"- T = {m.T:g}, L = {m.L}: {verdict(m)}.")
            continue
        out.append(f"- T = {m.T:g}, L = {m.L}: {verdict(m)} (ln t mean {fmt(m.log_mean_tC, 2)}, "
                   f"A = {fmt(m.A, 2)}); the exponential body could add up to "
                   f"{m.remainder_bound_log:.2g} to it, {m.remainder_bound_log / m.A.value:.2g} "
                   "times A. The tail amplitude is not measured here: the data say only that "
                   f"A < {m.log_mean_tC.value + 2 * m.log_mean_tC.error:.2g} (ln t mean + 2 "
                   "sigma). An error of A / 2 would take a run (2 error / A)^2 = "
                   f"{(2 * m.log_mean_tC.error / m.A.value) ** 2:.1g} times longer.")
    return out


def figure(measurements, path):
    """t C(t) against t of each box, with the window and the predicted A."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(len(measurements), 1, figsize=(6, 3 * len(measurements)))
    for axis, m in zip(np.atleast_1d(axes), measurements):
        c = m.curve
        t, y, e = (np.array(c[k]) for k in ("t", "tC", "tC_err"))
        axis.fill_between(t, y - e, y + e, alpha=0.3)
        axis.plot(t, y, lw=1, label="t C(t), segments' mean +/- error")
        axis.axhline(m.A.value, color="C3", lw=1, label=f"predicted A = {m.A.value:.2g}")
        axis.axhline(0.0, color="grey", lw=0.5)
        axis.axvspan(m.t_start, m.t_end, color="grey", alpha=0.15, label="window")
        axis.set_xscale("log")
        inside = (t >= m.t_start / 3) & (t <= m.t_end)
        span = np.max(np.abs(y[inside]) + e[inside]) if inside.any() else 1.0
        axis.set_ylim(-1.5 * span, 1.5 * span)
        axis.set_title(f"T = {m.T:g}, L = {m.L}", fontsize=9)
        axis.set_ylabel("t C(t)")
        axis.legend(fontsize=7)
    np.atleast_1d(axes)[-1].set_xlabel("t (time units)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scratch", type=Path, default=Path("/tmp/tail"),
                        help="where the saved states are unpacked (not runs/green_kubo)")
    args = parser.parse_args()
    green_kubo = json.loads((OUT / "green_kubo.json").read_text())
    preds = predictions(green_kubo, json.loads(EQUILIBRIUM.read_text()))
    rows = box_rows()
    measurements = []
    for name in FOLDERS:
        row = rows[name]
        measurements.append(measure(restore(name, args.scratch), preds[row["T"]],
                                    float(row["kappa_corrtime_exp"]), float(row["kappa"])))
    summary = {"settings": {"segments": SEGMENTS, "start_correlation_times":
                            START_CORRELATION_TIMES, "channel_width": CHANNEL_WIDTH,
                            "density": DENSITY},
               "predictions": {T: asdict(p) for T, p in preds.items()},
               "measurements": [asdict(m) for m in measurements]}
    (OUT / "tail.json").write_text(json.dumps(summary, indent=1) + "\n")
    (OUT / "tail.md").write_text(markdown(preds, measurements))
    figure([m for m in measurements if m.mean_tC is not None], OUT / "tail.png")
    for m in measurements:
        print(f"T = {m.T:g}, L = {m.L}: {verdict(m)}")


if __name__ == "__main__":
    main()
