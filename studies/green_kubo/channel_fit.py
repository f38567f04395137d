#!/usr/bin/env python3
"""Why the 216 x 9 channel's STACIE error grew with more data: its fit against run length,
segment count and spectrum model, and the running integral of the heat current along the
channel to long lags, beside the square box of the same number of particles.

Usage, from the repository root:
    .venv/bin/python studies/green_kubo/channel_fit.py [--folders F [F ...]]
        [--scratch /tmp/channel_fit] [--name channel_fit]

The saved states (results/green_kubo/state/<folder>/) are unpacked into --scratch (never into
runs/, where a campaign runs). For each folder's kappa along x (J_x alone in a channel, J_x
and J_y pooled in a square box, as the analysis does) it fits, on the first t of the
production for each t of LENGTHS shorter than the run (and all of it) and each segment count
of SEGMENT_COUNTS, STACIE's Lorentz model as lucy_kappa.green_kubo.spectral_integral does, and
on the whole production also STACIE's ExpPoly model of degrees 0 and 0, 2 (a polynomial in
frequency near zero: no correlation time assumed) and a Pade model of two poles (two
correlation times, whole_run_models). Each fit: value, error, cutoff frequency,
effective points, exponential correlation time and Z-scores (the analysis warns above 2).
The running integral of the autocorrelation (mean over SEGMENTS_RUNNING segments, with their
Student-t error) is given at the lags of LAGS, with the sound crossing time Lx / c_s
(c_s^2 = (c_p / c_v) (dP/dn)_T from results/equilibrium/equilibrium.json at the run's T), and
its growth in each window [t1, t2] of GROWTH_WINDOWS, (I(t2) - I(t1)) / ln(t2 / t1) per
segment with the segments' error: the mean of t C(t) over ln t, which is A if the
autocorrelation decays like A / t there and zero on a plateau.

Writes results/green_kubo/<name>.{json,md,png} (name: channel_fit).
"""

import argparse
import json
import math

import numpy as np

from lucy_kappa import fluid
from lucy_kappa import green_kubo as gk
from lucy_kappa.study import Study
from tail import restore  # studies/green_kubo/tail.py: a saved state unpacked into scratch

STUDY = Study.of(__file__)
OUT = STUDY.results
EQUILIBRIUM = Study("equilibrium").results / "equilibrium.json"
FOLDERS = ("T0.07_L216x9_rate0_dt0.02", "T0.07_L864x9_rate0_dt0.02", "T0.07_L44_rate0_dt0.02")
LENGTHS = (30000.0, 63580.0)      # production prefixes, time units (63 580: an earlier save)
SEGMENT_COUNTS = (10, 20, 40)
SEGMENTS_RUNNING = 20
LAGS = (10, 30, 100, 200, 400, 800, 1600)   # time units
GROWTH_WINDOWS = ((100, 400), (400, 1600))   # lags between which the growth is measured


def sound_speed(T):
    """Adiabatic sound speed at density 1 and temperature T (string key of the equilibrium
    study's constant_pressure), None where that study has no entry."""
    entry = json.loads(EQUILIBRIUM.read_text())["constant_pressure"].get(f"{T:g}")
    if entry is None:
        return None
    return math.sqrt(entry["c_p"][0] / entry["c_v"][0] * entry["dP_dn"]["value"])


def whole_run_models(stacie):
    """(name, STACIE model) fitted to the whole production beside the Lorentz fits: ExpPoly of
    degrees 0 and 0, 2, and the Pade model (p0 + p2 f^2) / (1 + q2 f^2 + q4 f^4), two
    Lorentzian poles without a white-noise floor (two correlation times)."""
    return [("exppoly_0", stacie.ExpPolyModel([0])),
            ("exppoly_0_2", stacie.ExpPolyModel([0, 2])),
            ("pade_0_2_over_2_4", stacie.PadeModel([0, 2], [2, 4]))]


def fit(pieces, prefactor, sample_time, model):
    """STACIE's estimate (green_kubo.spectral_integral) of the integral of pieces (segments,
    length, components) with `model`: a dict of its figures (the failure's message where it
    found none; corrtime_exp NaN for a model without one)."""
    integral = gk.spectral_integral(pieces, prefactor, sample_time, None, model)
    if integral.fit_failure:
        return {"failure": integral.fit_failure}
    return {"value": integral.value, "error": integral.error,
            "cutoff_frequency": integral.cutoff_frequency, "neff": integral.neff,
            "corrtime_exp": (math.nan if integral.corrtime_exp is None
                             else integral.corrtime_exp),
            "cost_zscore": integral.cost_zscore, "criterion_zscore": integral.criterion_zscore}


def examine(folder, scratch):
    """The fits and running integral of one saved run (a dict, see the module's text)."""
    stacie = gk.import_stacie()
    series, _, p, _ = fluid.load_folder(restore(folder, scratch))
    d = p.derived
    sample_time = d.recordsteps * p.dt
    production = series["step"] > d.equilsteps
    components = ("Jx", "Jy") if d.square else ("Jx",)
    flux = np.column_stack([series[c][production] for c in components])
    temperature = float(series["temp"][production].mean())
    prefactor = 1.0 / (d.volume * temperature**2)
    total = len(flux) * sample_time
    fits = []
    for length in (*(t for t in LENGTHS if t < total), total):
        n = int(round(length / sample_time))
        for count in SEGMENT_COUNTS:
            fits.append({"production_time": n * sample_time, "segments": count,
                         "model": "lorentz", **fit(gk.segments(flux[:n], count), prefactor,
                                                   sample_time, stacie.LorentzModel())})
            print(folder, json.dumps(fits[-1]), flush=True)
    for name, model in whole_run_models(stacie):
        fits.append({"production_time": total, "segments": SEGMENTS_RUNNING, "model": name,
                     **fit(gk.segments(flux, SEGMENTS_RUNNING), prefactor, sample_time,
                           model)})
        print(folder, json.dumps(fits[-1]), flush=True)
    pieces = gk.segments(flux, SEGMENTS_RUNNING)
    running = gk.running_integrals(pieces, sample_time, int(round(max(LAGS) / sample_time)))
    integral, error = gk.segment_mean(running.integrals * prefactor)
    growth = []
    for t1, t2 in GROWTH_WINDOWS:
        rise = (running.integrals[:, round(t2 / sample_time)]
                - running.integrals[:, round(t1 / sample_time)]) * prefactor
        value, err = gk.segment_mean(rise / math.log(t2 / t1))
        growth.append({"t1": t1, "t2": t2, "growth": float(value), "error": float(err)})
    c_s = sound_speed(p.T)
    return {"folder": folder, "Lx": d.Lx, "Ly": d.Ly, "atoms": d.atoms, "T": p.T,
            "T_mean": temperature, "components": list(components), "production_time": total,
            "sound_speed": c_s, "sound_crossing_time": d.Lx / c_s if c_s else None,
            "fits": fits,
            "running_integral": [{"t": t, "integral": float(integral[round(t / sample_time)]),
                                  "error": float(error[round(t / sample_time)])}
                                 for t in LAGS],
            "growth_per_e_fold": growth,
            "curve": {"t": running.t.tolist(), "integral": integral.tolist(),
                      "error": error.tolist()}}


def column(run):
    """A run's column head: its sides and temperature."""
    return f"{run['Lx']:g} x {run['Ly']:g}, T = {run['T']:g}"


def markdown(runs, name):
    sides = ", ".join(f"{r['Lx']:g} x {r['Ly']:g}" for r in runs)
    lines = [f"# STACIE's fit of kappa along x against the running integral: {sides}", "",
             "Written by studies/green_kubo/channel_fit.py "
             f"--name {name} from results/green_kubo/state.", ""]
    for r in runs:
        crossing = (f", sound crossing time Lx / c_s = {r['sound_crossing_time']:.0f}"
                    if r["sound_crossing_time"] else "")
        lines += [f"## {r['Lx']:g} x {r['Ly']:g} ({r['atoms']} particles, T = {r['T']:g}, "
                  f"measured {r['T_mean']:.4g}; {'+'.join(r['components'])}{crossing})", "",
                  "| production | segments | model | kappa | error | f_cut | neff | tau_exp | "
                  "cost Z | criterion Z |", "|---|---|---|---|---|---|---|---|---|---|"]
        for f in r["fits"]:
            head = f"| {f['production_time']:.0f} | {f['segments']} | {f['model']} |"
            if "failure" in f:
                lines.append(f"{head} no fit: {f['failure']} | | | | | | |")
                continue
            lines.append(f"{head} {f['value']:.3f} | {f['error']:.2g} | "
                         f"{f['cutoff_frequency']:.3g} | {f['neff']:.0f} | "
                         f"{f['corrtime_exp']:.3g} | {f['cost_zscore']:.2g} | "
                         f"{f['criterion_zscore']:.2g} |")
        lines.append("")
    lines += [f"Running integrals of the autocorrelation ({SEGMENTS_RUNNING} segments, "
              "Student-t errors):", "",
              "| lag | " + " | ".join(map(column, runs)) + " |",
              "|---|" + "---|" * len(runs)]
    for k, t in enumerate(LAGS):
        lines.append(f"| {t:g} | " + " | ".join(
            f"{r['running_integral'][k]['integral']:.3f} +/- "
            f"{r['running_integral'][k]['error']:.2g}" for r in runs) + " |")
    lines += ["", "Growth of the running integral per e-fold of the lag, (I(t2) - I(t1)) / "
              "ln(t2 / t1) (the mean of t C(t) over ln t):", "",
              "| window | " + " | ".join(map(column, runs)) + " |",
              "|---|" + "---|" * len(runs)]
    for k, (t1, t2) in enumerate(GROWTH_WINDOWS):
        lines.append(f"| {t1:g} to {t2:g} | " + " | ".join(
            f"{r['growth_per_e_fold'][k]['growth']:.3f} +/- "
            f"{r['growth_per_e_fold'][k]['error']:.2g}" for r in runs) + " |")
    return "\n".join(lines) + "\n"


def figure(runs, path):
    """Each run's running integral over its STACIE Lorentz value (20 segments, all the run)
    against lag: 1 where the two agree, above 1 where the fit is low."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 4))
    for r, color in zip(runs, [f"C{k}" for k in range(10)]):
        lorentz = next((f for f in r["fits"] if f["production_time"] == r["production_time"]
                        and f["model"] == "lorentz" and f["segments"] == SEGMENTS_RUNNING
                        and "value" in f), None)
        if lorentz is None:
            continue
        t, integral, error = (np.asarray(r["curve"][k])[1:] for k in ("t", "integral", "error"))
        ratio, spread = integral / lorentz["value"], error / lorentz["value"]
        ax.plot(t, ratio, color=color, lw=1, label=f"{column(r)}")
        ax.fill_between(t, ratio - spread, ratio + spread, color=color, alpha=0.15, lw=0)
    ax.axhline(1.0, color="k", lw=0.8)
    ax.set_xscale("log")
    ax.set_xlabel("lag t (time units)")
    ax.set_ylabel("running integral / STACIE Lorentz value")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--folders", nargs="+", default=list(FOLDERS))
    parser.add_argument("--scratch", default="/tmp/channel_fit")
    parser.add_argument("--name", default="channel_fit", help="of the files written")
    args = parser.parse_args()
    runs = [examine(folder, args.scratch) for folder in args.folders]
    OUT.mkdir(parents=True, exist_ok=True)
    (OUT / f"{args.name}.json").write_text(
        json.dumps([{k: v for k, v in r.items() if k != "curve"} for r in runs], indent=1)
        + "\n")
    (OUT / f"{args.name}.md").write_text(markdown(runs, args.name))
    figure(runs, OUT / f"{args.name}.png")


if __name__ == "__main__":
    main()
