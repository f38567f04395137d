#!/usr/bin/env python3
"""One rule for the Green-Kubo model of every box, from where the spectrum's slowest part lives.

Usage, from the repository root (after channel_fit.py --name square_fit):
    .venv/bin/python studies/green_kubo/model_rule.py

The rule (issue 34, item 3), the same for every box at every temperature and set by the
box's physics, not by a fit's score: the heat-current spectrum of a periodic L x L box holds,
beside the body that decays in the correlation time, the sound-sound part, a sum of
Lorentzians of rates 2 Gamma k^2 over the box's modes (lucy_kappa.theory.sound_tail_amplitude),
the slowest at k_min = 2 pi / L, of half-width f_s = Gamma k_min^2 / pi in frequency.  A
model's zero-frequency value counts that part only if its fitted window lies inside it:
a fit is admissible when its cutoff frequency f_cut <= f_s.  Gamma is the hydrodynamic
sound damping with zeta = 0 (lucy_kappa.theory.sound_damping: the smallest it can be with
the measured eta, kappa, c_p and c_v, so the rule is as permissive as hydrodynamics allows;
a viscoelastic Gamma(k) below it would admit fewer fits).  Of the box's fits at its whole
production and 20 segments (results/green_kubo/square_fit.json: STACIE's Lorentz, ExpPoly
(0), ExpPoly (0, 2) and Pade models), the admissible ones give the box's kappa: their mean,
its statistical error the median of theirs (one series: their errors are not independent),
its model error half their range, in quadrature the total.  A box with no admissible fit has
no kappa from this run; the production that would admit one is about production x f_cut /
f_s for the fit of the narrowest window (a window holds a fixed number of STACIE's
frequency points, whose spacing is 1 / production).  The thermodynamics of the nearest
temperature of results/equilibrium/equilibrium.json serve where a box's own is not there.

The sound modes measured in situ (results/sound/sound.json, lucy_kappa.sound) damp several
times less than hydrodynamics says: the same rule with the measured Gamma (that of the
measured shell nearest the box's k_min, at the box's temperature) is the strict one, given
beside it (f_s_measured, kappa_measured_rule) for the temperatures where modes were measured.

kappa(T) from the rule's values (issue 34, item 5: at T = 0.07 the ExpPoly-consistent values,
not the Lorentz ones of green_kubo.json): report.py's power law kappa = kappa(T_0) (T /
T_0)^alpha in the measured mean temperatures, at each box side with three or more
temperatures in one of its TEMPERATURE_WINDOWS, the rule's total errors as weights.

Writes results/green_kubo/model_rule.{json,md}.
"""

import dataclasses
import json
from dataclasses import asdict, dataclass
from typing import Optional

import numpy as np

from lucy_kappa import theory
from lucy_kappa.results import Estimate
from lucy_kappa.study import Study
from report import temperature_fits  # studies/green_kubo/report.py: kappa(T) power laws

STUDY = Study.of(__file__)
OUT = STUDY.results
SQUARE_FIT = OUT / "square_fit.json"
GREEN_KUBO = OUT / "green_kubo.json"
EQUILIBRIUM = Study("equilibrium").results / "equilibrium.json"
SOUND = Study("sound").results / "sound.json"
SEGMENTS = 20
SCHEMA_VERSION = 1


@dataclass(frozen=True)
class ModelFit:
    """One of STACIE's fits of a box: model, kappa (Estimate), cutoff frequency f_cut
    (cycles per time unit), STACIE's criterion Z-score, and whether the rule admits it."""

    model: str
    kappa: Estimate
    f_cut: float
    criterion_zscore: float
    admissible: bool


@dataclass(frozen=True)
class BoxKappa:
    """The rule's kappa of one box: T (set), T_mean (measured), L, production (time units);
    Gamma (area / time) and f_s (cycles per time unit) of its slowest sound mode; the fits;
    kappa (Estimate: total error) with its statistical and model errors, None if no fit is
    admissible; f_s_measured and kappa_measured_rule: the same with the measured Gamma
    (None where the sound modes at T were not measured)."""

    T: float
    T_mean: float
    L: int
    production: float
    Gamma: float
    f_s: float
    fits: tuple
    kappa: Optional[Estimate]
    statistical_error: Optional[float]
    model_error: Optional[float]
    f_s_measured: Optional[float] = None
    kappa_measured_rule: Optional[Estimate] = None


def thermodynamics(T, equilibrium):
    """(c_p, c_v, (dP/dn)_T) at the temperature of equilibrium.json's constant_pressure nearest
    T, and that temperature."""
    table = equilibrium["constant_pressure"]
    nearest = min(table, key=lambda t: abs(float(t) - T))
    row = table[nearest]
    return row["c_p"][0], row["c_v"][0], row["dP_dn"]["value"], float(nearest)


def transport(T, green_kubo):
    """(kappa, eta) of the temperature of green_kubo.json nearest T: the constant fits over
    the boxes where there are several, else the one box's values."""
    table = green_kubo["temperatures"]
    row = table[min(table, key=lambda t: abs(float(t) - T))]
    fits = row.get("fits", {})
    if "kappa" in fits and "eta" in fits:
        return fits["kappa"]["constant"]["value"], fits["eta"]["constant"]["value"]
    box = next(iter(row["kappa_by_L"]))
    return row["kappa_by_L"][box]["kappa"], row["eta_by_L"][box]["eta"]


def measured_damping(T, k, sound):
    """Gamma (area / time) of the measured sound shell nearest k at temperature T (the
    entries of sound.json), or None if no run there recorded modes."""
    shells = [shell for entry in sound.get("entries", ())
              if abs(entry["result"]["T"] - T) < 1e-9 for shell in entry["result"]["shells"]]
    if not shells:
        return None
    return min(shells, key=lambda shell: abs(shell["k"] - k))["Gamma"]["value"]


def admitted_kappa(fits):
    """(kappa: Estimate with the total error, statistical error, model error) of the
    admissible fits, or (None, None, None)."""
    admitted = [f for f in fits if f.admissible]
    if not admitted:
        return None, None, None
    values = np.array([f.kappa.value for f in admitted])
    statistical = float(np.median([f.kappa.error for f in admitted]))
    model = float(np.ptp(values) / 2.0)
    return (Estimate(float(values.mean()), float(np.hypot(statistical, model))), statistical,
            model)


def box_kappa(box, green_kubo, equilibrium, sound):
    """The BoxKappa of one square box of square_fit.json."""
    T, L = box["T"], box["Lx"]
    c_p, c_v, _, _ = thermodynamics(T, equilibrium)
    kappa, eta = transport(T, green_kubo)
    Gamma = float(theory.sound_damping(eta, 0.0, theory.thermal_diffusivity(kappa, 1.0, c_p),
                                       c_p, c_v, 1.0))
    k_min = 2.0 * np.pi / L
    f_s = Gamma * k_min**2 / np.pi
    production = max(f["production_time"] for f in box["fits"])
    fits = tuple(
        ModelFit(f["model"], Estimate(f["value"], f["error"]), f["cutoff_frequency"],
                 f["criterion_zscore"], f["cutoff_frequency"] <= f_s)
        for f in box["fits"] if f["production_time"] == production and f["segments"] == SEGMENTS)
    measured = measured_damping(T, k_min, sound)
    f_s_measured = None if measured is None else measured * k_min**2 / np.pi
    strict = None if measured is None else admitted_kappa(
        [dataclasses.replace(f, admissible=f.f_cut <= f_s_measured) for f in fits])[0]
    return BoxKappa(T, box["T_mean"], L, production, Gamma, f_s, fits, *admitted_kappa(fits),
                    f_s_measured=f_s_measured, kappa_measured_rule=strict)


def strict_text(box):
    """The measured-Gamma rule's kappa of a box, as a table cell."""
    if box.f_s_measured is None:
        return "no modes measured at this T"
    return "none admissible" if box.kappa_measured_rule is None else str(box.kappa_measured_rule)


def rule_kappa_of_T(boxes):
    """report.temperature_fits through the boxes' rule values (those with an admissible
    fit)."""
    return temperature_fits([{"T": b.T, "T_mean": b.T_mean, "L": b.L, "kappa": b.kappa.value,
                              "kappa_err": b.kappa.error, "Lx": None}
                             for b in boxes if b.kappa is not None])


def kappa_of_T_text(fits):
    """The kappa(T) fits as markdown lines."""
    return [f"kappa(T) at L = {name.split('_L')[1]} through the rule's values at T = "
            + ", ".join(f"{t:.4g}" for t in fit["temperatures"])
            + f": kappa = {fit['kappa_reference']:.4g} (T / {fit['reference_T']:g})^alpha, "
              f"alpha = {fit['alpha']:.3g} +/- {fit['alpha_err']:.2g} (chi2 {fit['chi2']:.2f} "
              f"/ {fit['dof']})" for name, fit in sorted(fits.items())]


def markdown(boxes, kappa_of_T):
    lines = ["# One Green-Kubo model rule for every box", "",
             "Written by studies/green_kubo/model_rule.py from results/green_kubo/square_fit.json "
             "(the rule is in its docstring): a fit counts when its cutoff frequency f_cut lies "
             "inside the half-width f_s = Gamma k_min^2 / pi of the box's slowest sound mode "
             "(hydrodynamic Gamma, zeta = 0). kappa = mean of the admissible fits; error = "
             "median statistical error and half their range in quadrature.", "",
             "| T (measured) | L | production | Gamma | f_s | fits: kappa (f_cut, criterion Z), "
             "admitted in bold | kappa | statistical | model | f_s, measured Gamma | kappa, "
             "measured Gamma |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for b in sorted(boxes, key=lambda b: (b.T, b.L)):
        fits = "; ".join((f"**{f.model} {f.kappa}**" if f.admissible else
                          f"{f.model} {f.kappa}") + f" ({f.f_cut:.2g}, {f.criterion_zscore:.1f})"
                         for f in b.fits)
        kappa = ("none admissible: about {:.1e} time units would admit one".format(
            min(f.f_cut for f in b.fits) / b.f_s * b.production) if b.kappa is None
            else str(b.kappa))
        lines.append(f"| {b.T:g} ({b.T_mean:.4g}) | {b.L} | {b.production:g} | {b.Gamma:.3g} | "
                     f"{b.f_s:.2g} | {fits} | {kappa} | "
                     f"{'' if b.statistical_error is None else f'{b.statistical_error:.2g}'} | "
                     f"{'' if b.model_error is None else f'{b.model_error:.2g}'} | "
                     f"{'' if b.f_s_measured is None else f'{b.f_s_measured:.2g}'} | "
                     f"{strict_text(b)} |")
    lines += [""] + [line + "\n" for line in kappa_of_T_text(kappa_of_T)]
    return "\n".join(lines)


def main():
    STUDY.arguments(__doc__, runs=False)
    sound = json.loads(SOUND.read_text()) if SOUND.exists() else {}
    boxes = [box_kappa(box, json.loads(GREEN_KUBO.read_text()),
                       json.loads(EQUILIBRIUM.read_text()), sound)
             for box in json.loads(SQUARE_FIT.read_text()) if box["Lx"] == box["Ly"]]
    kappa_of_T = rule_kappa_of_T(boxes)
    (OUT / "model_rule.json").write_text(json.dumps(
        {"schema_version": SCHEMA_VERSION, "segments": SEGMENTS,
         "boxes": [asdict(b) for b in boxes], "kappa_of_T": kappa_of_T}, indent=1) + "\n")
    (OUT / "model_rule.md").write_text(markdown(boxes, kappa_of_T))
    print((OUT / "model_rule.md").read_text())


if __name__ == "__main__":
    main()
