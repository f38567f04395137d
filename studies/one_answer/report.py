#!/usr/bin/env python3
"""One conductivity of the 2d Lucy fluid per temperature: every method, geometry and size side
by side, each with the state it was measured at and the size law it follows.

Usage, from the repository root (after the reports of long_strips, width, green_kubo and
equilibrium):
    .venv/bin/python studies/one_answer/report.py

Reads only committed results: results/long_strips/{kappa_vs_N.csv, fits.json},
results/width/width.json, results/green_kubo/{green_kubo.json, tail.json, channel_fit.json,
square_fit.json, model_rule.json} (the mode-coupling estimate A', the measured tail, the
channels' and square boxes' running integrals, the model rule's kappa(T)) and the Enskog formula of lucy_kappa.theory.  The strips' kappa belongs to their fitted interior's
temperature, not to the reservoirs' mean T: the periodic fluid is set against them at that
temperature, from the power law kappa(T) through the Green-Kubo model rule's values of the box
side where it was measured (studies/green_kubo/model_rule.py: ExpPoly-consistent at T = 0.07,
so that the exponent and the values it scales come from the same fits), both as measured there and scaled to the boxes' size-independent value
at T (the constant over L, its error widened by sqrt(chi2 / dof) where that exceeds 1) by
the same power law.  Writes results/one_answer/one_answer.{json,md}.
"""

import dataclasses
import json
import math
from dataclasses import asdict, dataclass
from typing import Optional

from lucy_kappa import theory
from lucy_kappa.stats import bracketing_fit, constant_fit
from lucy_kappa.study import Study, read_rows

STUDY = Study.of(__file__)
OUT = STUDY.results
LONG_STRIPS = Study("long_strips").results
WIDTH = Study("width").results / "width.json"
GREEN_KUBO = Study("green_kubo").results / "green_kubo.json"
TAIL = Study("green_kubo").results / "tail.json"
RUNS = Study("green_kubo").results / "runs.csv"
CHANNEL_FIT = Study("green_kubo").results / "channel_fit.json"
SQUARE_FIT = Study("green_kubo").results / "square_fit.json"
MODEL_RULE = Study("green_kubo").results / "model_rule.json"
LORENTZ_CHECK_LAG = 200   # time units: past the square boxes' correlation times (11-43)
LOW_FREQUENCY_MODEL = "exppoly_0_2"   # of channel_fit.py's whole-run fits
WHOLE_RUN_SEGMENTS = 20   # channel_fit.py's SEGMENTS_RUNNING: the segments of its whole-run fits
CRITERION_Z = 2.0         # STACIE warns of a cutoff criterion Z-score above 2
H = 3.0
PAPER = {0.07: 2.0, 0.54: 8.0}  # the paper's extrapolations to an infinite strip
LONGEST = 2        # the strips quoted for a temperature: its longest LONGEST lengths of M = 9
FORMS = {"inverse_N": "kappa_inf + b / N", "log_N": "a + c ln N",
         "series": "1 / kappa = 1 / kappa_inf + r / N", "power_N": "a N^alpha"}


def _pm(value, error, digits=3):
    return f"{value:.{digits}g} +/- {error:.2g}"


def _as_printed(T):
    """A temperature to the three digits the table prints it with."""
    return float(f"{T:.3g}")


@dataclass(frozen=True, kw_only=True)
class Row:
    """One line of the table.  Shown: method, geometry, size, kappa and kappa_err (None:
    no error; units of kappa, or the size column's quantity), state, law.  Read by the
    sentences: kind (one of KINDS), T_state (the temperature the row belongs to: a strip's
    fitted interior, the state a fluid value is moved to, a box's measured mean), N and M
    (a strip's length and width), slope ((value, error) of a + c ln L), boxes and
    lorentz_failures (how many boxes a mean holds, and on how many STACIE's Lorentz model
    fails its cutoff criterion)."""

    kind: str
    method: str
    geometry: str
    size: str
    kappa: float
    kappa_err: Optional[float]
    state: str
    law: str
    T_state: Optional[float] = None
    N: Optional[int] = None
    M: Optional[int] = None
    slope: Optional[tuple] = None
    boxes: Optional[int] = None
    lorentz_failures: Optional[int] = None


KINDS = ("strip", "width", "wide_strip", "boxes", "boxes_low_frequency", "channel",
         "fluid_in_box", "fluid_scaled", "enskog", "mode_coupling", "tail", "growth")


def longest_strips(T):
    """The LONGEST longest 4(N x 9) strips at T (results/long_strips/kappa_vs_N.csv)."""
    rows = [r for r in read_rows(LONG_STRIPS / "kappa_vs_N.csv")
            if float(r["T"]) == T and int(r["M"]) == 9 and r["interior_T"]]
    return sorted(rows, key=lambda r: int(r["N"]))[-LONGEST:]


def strip_law(T):
    """The size laws of the M = 9 strips at T that fit (p >= 0.05), best first."""
    fits = json.loads((LONG_STRIPS / "fits.json").read_text())[f"{T:g}"]["fits"]
    laws = [(name, f) for name, f in fits.items()
            if name in FORMS and f["p_value"] is not None and f["p_value"] >= 0.05]
    return sorted(laws, key=lambda item: -item[1]["p_value"])


def law_text(name, fit):
    parameter = {"inverse_N": "kappa_inf", "log_N": "c", "series": "kappa_inf",
                 "power_N": "alpha"}[name]
    if name == "series":
        value, error = fit["kappa_infinite"], fit["kappa_infinite_err"]
    elif name == "inverse_N":
        value, error = fit["intercept"], fit["intercept_err"]
    else:
        value, error = fit["slope"], fit["slope_err"]
    return (f"{FORMS[name]}: {parameter} = {_pm(value, error)} (chi2 {fit['chi2']:.1f} / "
            f"{fit['dof']}, p = {fit['p_value']:.2g})")


def birge_factor(fit):
    """sqrt(chi2 / dof) of a constant fit where the points scatter more than their errors,
    else 1 (Birge)."""
    return math.sqrt(max(1.0, fit["chi2"] / max(fit["dof"], 1)))


def widened_error(fit):
    """The error of a constant fit, times birge_factor."""
    return fit["error"] * birge_factor(fit)


def finished_boxes(T):
    """The runs.csv rows of the square Green-Kubo boxes set to T that reached their run
    length (those the fits over L use)."""
    return [r for r in read_rows(RUNS) if float(r["T"]) == T and r["finished"] != "no"
            and r.get("Lx", "") in ("", r.get("Ly", ""))]


def boxes_temperature(T):
    """The mean measured temperature of the finished square boxes set to T (NVE after a
    thermostatted equilibration ends a little off the set T)."""
    rows = finished_boxes(T)
    return sum(float(r["T_mean"]) for r in rows) / len(rows)


def kappa_of_T_fit(T_interior, kappa_of_T):
    """(box side, fit) of the power law kappa(T) of model_rule.json's kappa_of_T whose
    temperatures bracket T_interior, None if there is none."""
    found = bracketing_fit(kappa_of_T, T_interior)
    return (found[0].split("_L")[1], found[1]) if found else None


def scaled_to(value, error, T_from, T_interior, fit):
    """(value, error) of a kappa measured at T_from moved to T_interior by the power law
    fit's (T_interior / T_from)^alpha, the exponent's error included."""
    x = math.log(T_interior / T_from)
    scaled = value * math.exp(fit["alpha"] * x)
    return scaled, scaled * math.hypot(error / value, abs(x) * fit["alpha_err"])


def fluid_at(T_interior, T, green_kubo, kappa_of_T):
    """The periodic fluid's kappa at T_interior: (as measured in the box of the kappa(T) fit,
    scaled to the boxes' constant over L at T) by their Row kinds fluid_in_box and
    fluid_scaled, each (value, error, label); None without a kappa(T) fit whose temperatures
    bracket T_interior."""
    found = kappa_of_T_fit(T_interior, kappa_of_T)
    if found is None:
        return None
    L, fit = found
    x = math.log(T_interior / fit["reference_T"])
    cov = fit["covariance_ln_k0_alpha"]
    box = fit["kappa_reference"] * math.exp(fit["alpha"] * x)
    box_err = box * math.sqrt(cov[0][0] + 2 * x * cov[0][1] + x * x * cov[1][1])
    constant = green_kubo["temperatures"][f"{T:g}"]["fits"]["kappa"]["constant"]
    scaled = scaled_to(constant["value"], widened_error(constant), boxes_temperature(T),
                       T_interior, fit)
    return {"fluid_in_box": (box, box_err, f"L = {L}, kappa ~ T^{fit['alpha']:.2f}"),
            "fluid_scaled": (*scaled, f"constant over L at T = {T:g} (measured "
                                      f"{boxes_temperature(T):.3g}), x (T_int / T)^alpha")}


def whole_run_fits(run):
    """{model name: fit} of a square_fit.json run's fits on its whole production with
    WHOLE_RUN_SEGMENTS segments, those that found a value."""
    return {f["model"]: f for f in run["fits"] if "value" in f
            and f["segments"] == WHOLE_RUN_SEGMENTS
            and f["production_time"] == run["production_time"]}


def low_frequency_boxes(T, square_fits):
    """The square boxes set to T whose whole run (square_fit.json) STACIE's ExpPoly model of
    degrees 0, 2 fitted: dicts of L, the measured T, the ExpPoly fit, the Lorentz fit of the
    same segments and whether ExpPoly passes its cutoff criterion (|Z| <= CRITERION_Z).
    ExpPoly assumes no correlation time, only a spectrum flat at zero frequency (STACIE's
    advice for such spectra), so it also holds where the Lorentz model's single time does
    not."""
    boxes = []
    for run in square_fits:
        if run["T"] != T or run["Lx"] != run["Ly"]:
            continue
        whole = whole_run_fits(run)
        exppoly = whole.get(LOW_FREQUENCY_MODEL)
        if exppoly:
            boxes.append({"L": run["Lx"], "T_mean": run["T_mean"], "fit": exppoly,
                          "lorentz": whole.get("lorentz"),
                          "production_time": run["production_time"],
                          "passes": abs(exppoly["criterion_zscore"]) <= CRITERION_Z})
    return sorted(boxes, key=lambda box: box["L"])


def low_frequency_row(T, square_fits):
    """The row of the boxes of low_frequency_boxes that pass the criterion: their weighted
    mean (its error widened as widened_error does), with each box's ExpPoly and Lorentz
    values and the boxes left out with their Z-score; None where none passes."""
    tried = low_frequency_boxes(T, square_fits)
    boxes = [box for box in tried if box["passes"]]
    if not boxes:
        return None
    mean = constant_fit([box["fit"]["value"] for box in boxes],
                        [box["fit"]["error"] for box in boxes])
    each = "; ".join(
        f"L = {box['L']:g} ({box['production_time']:.0f} time units): "
        f"{_pm(box['fit']['value'], box['fit']['error'])}"
        + (f", Lorentz {_pm(box['lorentz']['value'], box['lorentz']['error'])} with "
           f"criterion Z {box['lorentz']['criterion_zscore']:.2g}" if box["lorentz"] else "")
        for box in boxes)
    left_out = "; ".join(
        f"L = {box['L']:g}: {_pm(box['fit']['value'], box['fit']['error'])}, criterion Z "
        f"{box['fit']['criterion_zscore']:.3g}" for box in tried if not box["passes"])
    return Row(kind="boxes_low_frequency", method="Green-Kubo (STACIE ExpPoly 0, 2)",
               geometry="periodic L x L", size="L = " + ", ".join(f"{box['L']:g}" for box in boxes),
               kappa=mean["value"], kappa_err=widened_error(mean), boxes=len(boxes),
               T_state=sum(box["T_mean"] for box in boxes) / len(boxes),
               lorentz_failures=sum(1 for box in boxes if box["lorentz"] and
                                    box["lorentz"]["criterion_zscore"] > CRITERION_Z),
               state=f"T = {T:g}, density 1",
               law=f"weighted mean over the boxes whose series are committed and whose "
                   f"ExpPoly fit passes STACIE's cutoff criterion (results/green_kubo/"
                   f"square_fit.md): {each}"
                   + (f"; left out, ExpPoly failing the criterion: {left_out}"
                      if left_out else ""))


def channel_row(channel, channel_fits):
    """The row of a periodic channel: STACIE's kappa_xx, or, where channel_fit.py found its
    running integral still growing by more than 2 sigma over a window of lags, that integral
    at the window's end (a lower bound: no plateau), with the growth and STACIE's fit beside
    it."""
    row = Row(kind="channel", method="Green-Kubo (STACIE)", geometry="periodic channel",
              size=f"{channel['Lx']} x {channel['Ly']}", kappa=channel["kappa_xx"],
              kappa_err=channel["kappa_xx_err"], state=f"T = {channel['T']:g}, density 1",
              law="kappa_xx, along it", T_state=channel["T"])
    fit = next((f for f in channel_fits if (f["T"], f["Lx"], f["Ly"]) ==
                (channel["T"], channel["Lx"], channel["Ly"])), None)
    growing = [w for w in (fit["growth_per_e_fold"] if fit else ())
               if w["growth"] > 2 * w["error"]]
    if not growing:
        return row
    window = max(growing, key=lambda w: w["growth"] / w["error"])
    at_end = next(lag for lag in fit["running_integral"] if lag["t"] == window["t2"])
    lorentz = [f for f in fit["fits"] if f["model"] == "lorentz" and "value" in f
               and f["production_time"] == fit["production_time"]]
    zscores = ", ".join(f"{f['criterion_zscore']:.2g}" for f in lorentz)
    return dataclasses.replace(row, method="Green-Kubo (running integral)",
                size=f"{channel['Lx']} x {channel['Ly']}, lag {window['t2']:g}",
                kappa=at_end["integral"], kappa_err=at_end["error"],
                law=(f"kappa_xx along it has no plateau: the running integral grows by "
                     f"{_pm(window['growth'], window['error'])} per e-fold of the lag from "
                     f"{window['t1']:g} to {window['t2']:g} (results/green_kubo/"
                     f"channel_fit.md), so this is a lower bound; STACIE's Lorentz fit, "
                     f"{_pm(channel['kappa_xx'], channel['kappa_xx_err'])}, has cutoff "
                     f"criterion Z-scores {zscores} over {len(lorentz)} segmentations "
                     "(STACIE warns above 2)"))


def temperature_rows(T, green_kubo, width, tail, kappa_of_T, channel_fits=(), square_fits=()):
    """The one-answer Rows of temperature T; channel_fits, square_fits: the runs of
    results/green_kubo/channel_fit.json and square_fit.json."""
    entry = green_kubo["temperatures"][f"{T:g}"]
    rows = []
    strips = longest_strips(T)
    laws = strip_law(T)
    for index, strip in enumerate(strips):
        rows.append(Row(kind="strip", method="NEMD, Gaussian reservoirs",
                        geometry="4(N x 9) strip", size=f"N = {strip['N']}",
                        kappa=float(strip["kappa"]), kappa_err=float(strip["kappa_err"]),
                        state=f"interior T {float(strip['interior_T']):.3g} "
                              f"({float(strip['interior_T_min']):.3g}-"
                              f"{float(strip['interior_T_max']):.3g}), density 1.00",
                        law=("; ".join(law_text(*law) for law in laws) or "none fits"
                             if index == 0 else "as above"),
                        T_state=float(strip["interior_T"]), N=int(strip["N"]), M=9))
    for key, fits in width.get("width_fits", {}).items():
        if key.startswith(f"T{T:g}_") and fits["narrowest_minus_widest"]["M"][0] == 9:
            d = fits["narrowest_minus_widest"]
            N = int(key.split("_N")[1])  # width.json names its fits T<T>_N<N>
            rows.append(Row(kind="width", method="NEMD, Gaussian reservoirs",
                            geometry="4(N x M) strips", size=f"N = {N}, M = {d['M'][0]}-{d['M'][1]}",
                            kappa=fits["constant"]["value"], kappa_err=fits["constant"]["error"],
                            state="as the strips",
                            law=f"M = {d['M'][0]} minus M = {d['M'][1]}: "
                                f"{d['difference']:.3g} ({d['sigma']:.1f} sigma)", N=N))
    wide, wide_fit = width.get("wide_strips", []), width.get("wide_strips_log_N")
    wide = [p for p in wide if p["T"] == T]
    compared = [float(strip["interior_T"]) for strip in strips]
    if wide and wide[-1]["interior_T"] is not None:
        longest = wide[-1]
        compared.append(longest["interior_T"])
        rows.append(Row(kind="wide_strip", method="NEMD, Gaussian reservoirs",
                        geometry="4(N x M) strip, M >= N / 2",
                        size=f"N = {longest['N']}, M = {longest['M']}",
                        kappa=longest["kappa"], kappa_err=longest["kappa_err"],
                        state=f"interior T {longest['interior_T']:.3g} "
                              f"({longest['interior_T_min']:.3g}-{longest['interior_T_max']:.3g})",
                        law=(f"a + c ln N over N = {', '.join(map(str, wide_fit['N']))}: "
                             f"c = {_pm(wide_fit['slope'], wide_fit['slope_err'])} (chi2 "
                             f"{wide_fit['chi2']:.1f} / {wide_fit['dof']})" if wide_fit else ""),
                        T_state=longest["interior_T"], N=longest["N"], M=longest["M"]))
    constant, log_L = entry["fits"]["kappa"]["constant"], entry["fits"]["kappa"].get("log_L")
    sides = ", ".join(f"{L:g}" for L in sorted(
        {float(r["L"]) for r in finished_boxes(T)}))
    rows.append(Row(kind="boxes", method="Green-Kubo (STACIE)", geometry="periodic L x L",
                    size=f"L = {sides}", kappa=constant["value"],
                    kappa_err=widened_error(constant), state=f"T = {T:g}, density 1",
                    law=(f"constant (chi2 {constant['chi2']:.1f} / {constant['dof']}, p = "
                         f"{constant['p_value']:.2g}"
                         + ("; error times sqrt(chi2 / dof) > 1"
                            if birge_factor(constant) > 1 else "") + ")"
                         + (f"; a + c ln L: c = {_pm(log_L['slope'], log_L['slope_err'])}"
                            if log_L else "")),
                    T_state=boxes_temperature(T),
                    slope=(log_L["slope"], log_L["slope_err"]) if log_L else None))
    low_frequency = low_frequency_row(T, square_fits)
    if low_frequency:
        rows.append(low_frequency)
    for channel in green_kubo.get("channels", []):
        if channel["T"] == T and channel["finished"] != "no":
            rows.append(channel_row(channel, channel_fits))
    interiors = sorted({_as_printed(T_interior) for T_interior in compared})
    for T_interior in interiors:
        state = f"T = {T_interior:.3g} (the strips' interior), density 1"
        fluid = fluid_at(T_interior, T, green_kubo, kappa_of_T)
        for kind, (value, error, how) in (fluid or {}).items():
            rows.append(Row(kind=kind, method={"fluid_in_box": "Green-Kubo (model rule)"}.get(
                                kind, "Green-Kubo (STACIE)"), geometry="periodic L x L",
                            size=how, kappa=value, kappa_err=error, state=state,
                            law="kappa(T) power law through the model rule's values (results/green_kubo/model_rule.md)",
                            T_state=T_interior))
        found = kappa_of_T_fit(T_interior, kappa_of_T)
        if low_frequency and found:
            value, error = scaled_to(low_frequency.kappa, low_frequency.kappa_err,
                                     low_frequency.T_state, T_interior, found[1])
            rows.append(Row(kind="fluid_scaled", method=low_frequency.method,
                            geometry="periodic L x L",
                            size=f"{low_frequency.size} (measured "
                                 f"{low_frequency.T_state:.3g}), x (T_int / T)^alpha",
                            kappa=value, kappa_err=error, state=state,
                            law="kappa(T) power law through the model rule's values (results/green_kubo/model_rule.md)",
                            T_state=T_interior))
    for T_state in [T] + interiors:
        rows.append(Row(kind="enskog", method="Enskog (kinetic theory)", geometry="bulk",
                        size="", kappa=theory.kappa_enskog(T_state, H), kappa_err=None,
                        state=f"T = {T_state:.3g}", law="", T_state=T_state))
    prediction = tail.get("predictions", {}).get(f"{T:g}")
    if prediction:
        A_prime = prediction["A_prime"]
        rows.append(Row(kind="mode_coupling", method="mode coupling (estimate)",
                        geometry="periodic L x L", size="d kappa / d ln L",
                        kappa=A_prime["value"], kappa_err=A_prime["error"], state=f"T = {T:g}",
                        law="A' = k^2 T c_p / (4 pi m (D_T + nu)), from the measured "
                            "kappa, eta, c_p", T_state=T))
    for measured in tail.get("measurements", []):
        if measured["T"] == T and measured.get("log_mean_tC"):
            tC = measured["log_mean_tC"]
            rows.append(Row(kind="tail", method="tail of <J(0) J(t)> (measured)",
                            geometry="periodic L x L", size=f"L = {measured['L']}",
                            kappa=tC["value"], kappa_err=tC["error"], state=f"T = {T:g}",
                            law=f"mean of t C(t) over ln t, t = {measured['t_start']:.3g}-"
                                f"{measured['t_end']:.3g}, against A = "
                                f"{measured['A']['value']:.2g}: not resolved"
                                if abs(tC["value"]) < 2 * tC["error"] else
                                f"mean of t C(t) over ln t against A = "
                                f"{measured['A']['value']:.2g}", T_state=T))
    for run in square_fits:
        if run["T"] == T and run["Lx"] == run["Ly"]:
            rows.append(growth_row(run, prediction))
    return rows


def growth_row(run, prediction):
    """The row of a square box's measured growth of the running integral per e-fold of the
    lag over its first window (square_fit.json), with what the exponential body of its
    Lorentz fit, kappa e^(-t / tau), can add over that window in the same units, and the
    mode-coupling A where predicted."""
    window = run["growth_per_e_fold"][0]
    lorentz = whole_run_fits(run).get("lorentz")
    law = (f"growth of the running integral per e-fold of the lag, {window['t1']:g} to "
           f"{window['t2']:g} (results/green_kubo/square_fit.md)")
    if lorentz:
        body = (lorentz["value"] * (math.exp(-window["t1"] / lorentz["corrtime_exp"])
                                    - math.exp(-window["t2"] / lorentz["corrtime_exp"]))
                / math.log(window["t2"] / window["t1"]))
        law += f"; the Lorentz body (tau = {lorentz['corrtime_exp']:.3g}) gives {body:.2g}"
    if prediction:
        law += f"; mode coupling A = {prediction['A']['value']:.2g}"
    return Row(kind="growth", method="tail of <J(0) J(t)> (measured)",
               geometry="periodic L x L",
               size=f"L = {run['Lx']:g}, {run['production_time']:.0f} time units",
               kappa=window["growth"], kappa_err=window["error"],
               state=f"T = {run['T_mean']:.3g}", law=law, T_state=run["T_mean"])


def against_fluid(name, strip, rows, method="Green-Kubo (STACIE)"):
    """'name gives kappa at its interior temperature ..., where the fluid's kappa is ...: the
    strip reaches ... of the fluid at its own state' for a strip Row of the table, the fluid's
    kappa from the fluid_scaled Rows of `method` (a size-independent value moved to that
    state)."""
    fluid = next((r for r in rows if r.kind == "fluid_scaled" and r.method == method
                  and r.T_state == _as_printed(strip.T_state)), None)
    text = (f"{name} gives {_pm(strip.kappa, strip.kappa_err)} at its interior "
            f"temperature {strip.T_state:.3g}")
    if not fluid:
        return text + " (the fluid's kappa(T) is not measured around that temperature yet)"
    share = strip.kappa / fluid.kappa
    share_err = share * math.hypot(strip.kappa_err / strip.kappa,
                                   fluid.kappa_err / fluid.kappa)
    return (text + f", where the fluid's kappa is {_pm(fluid.kappa, fluid.kappa_err)}: "
            f"the strip reaches {_pm(share, share_err, 2)} of the fluid at its own state")


def lorentz_caveat(T, square_fits):
    """A sentence where the running integral of a square box at T (square_fit.json) lies above
    STACIE's Lorentz value by more than its error at the lag LORENTZ_CHECK_LAG, else ''."""
    above = []
    for run in square_fits:
        if run["T"] != T:
            continue
        lorentz = whole_run_fits(run).get("lorentz")
        lag = next((r for r in run["running_integral"] if r["t"] == LORENTZ_CHECK_LAG), None)
        if lorentz and lag and lag["integral"] - lorentz["value"] > lag["error"]:
            above.append(f"L = {run['Lx']:g}: {_pm(lag['integral'], lag['error'])} against "
                         f"{_pm(lorentz['value'], lorentz['error'])}")
    if not above:
        return ""
    return (f" STACIE's Lorentz values of the boxes may be low: the running integral at a lag "
            f"of {LORENTZ_CHECK_LAG:g} lies above them ({'; '.join(above)}; "
            "results/green_kubo/square_fit.md), which is not settled.")


def sentence(T, rows, square_fits=()):
    """The sentences a reader can quote for temperature T: the fluid's kappa, the strips' at
    their interior state against it, and the paper's extrapolation against both; with the
    caveat of lorentz_caveat where square_fits (square_fit.json) give one."""
    strips = [r for r in rows if r.kind == "strip"]
    lorentz = next(r for r in rows if r.kind == "boxes")
    low_frequency = next((r for r in rows if r.kind == "boxes_low_frequency"), None)
    slope = _pm(*lorentz.slope) if lorentz.slope else None
    A_prime = next((r for r in rows if r.kind == "mode_coupling"), None)
    if low_frequency:
        boxes = low_frequency
        text = (f"At T = {T:g} (density 1, h = 3) the periodic 2d Lucy fluid conducts kappa = "
                f"{_pm(boxes.kappa, boxes.kappa_err)} (Green-Kubo, STACIE's ExpPoly "
                f"model of degrees 0, 2, {boxes.size}, the boxes whose series are committed "
                f"and whose fit passes STACIE's cutoff criterion). STACIE's Lorentz model "
                f"(one correlation time) fails that criterion on "
                f"{boxes.lorentz_failures} of these {boxes.boxes} runs; over "
                f"{lorentz.size} it gives {_pm(lorentz.kappa, lorentz.kappa_err)}, "
                f"{boxes.kappa - lorentz.kappa:.2g} below (the two fit the same "
                f"spectra, so their errors are not independent)"
                + (f" (d kappa / d ln L = {slope}; mode coupling expects "
                   f"{A_prime.kappa:.2g})" if slope and A_prime else "") + ". ")
    else:
        boxes = lorentz
        text = (f"At T = {T:g} (density 1, h = 3) the periodic 2d Lucy fluid conducts kappa = "
                f"{_pm(boxes.kappa, boxes.kappa_err)} (Green-Kubo, {boxes.size}"
                + (f"; d kappa / d ln L = {slope}" if slope else "")
                + (f", mode coupling expects {A_prime.kappa:.2g}" if A_prime else "") + "). ")
    longest = strips[-1]
    text += against_fluid(f"The longest strip, 4({longest.N} x 9),", longest, rows,
                          boxes.method)
    wide = next((r for r in rows if r.kind == "wide_strip"), None)
    if wide:
        text += ". " + against_fluid(f"The longest wide strip, 4({wide.N} x {wide.M}),", wide,
                                     rows, boxes.method)
    paper = PAPER[T]
    ratio = boxes.kappa / paper
    return (text + f". The fluid's kappa at T = {T:g} is "
            f"{_pm(ratio, ratio * boxes.kappa_err / boxes.kappa, 2)} times the paper's "
            f"\"about {paper:g}\" for an infinite strip."
            + ("" if low_frequency else lorentz_caveat(T, square_fits)))


def main():
    STUDY.arguments(__doc__, runs=False)
    OUT.mkdir(parents=True, exist_ok=True)
    green_kubo = json.loads(GREEN_KUBO.read_text())
    width = json.loads(WIDTH.read_text()) if WIDTH.exists() else {}
    tail = json.loads(TAIL.read_text()) if TAIL.exists() else {}
    channel_fits = json.loads(CHANNEL_FIT.read_text()) if CHANNEL_FIT.exists() else []
    square_fits = json.loads(SQUARE_FIT.read_text()) if SQUARE_FIT.exists() else []
    kappa_of_T = json.loads(MODEL_RULE.read_text())["kappa_of_T"]
    data = {}
    lines = []
    for T in (0.07, 0.54):
        rows = temperature_rows(T, green_kubo, width, tail, kappa_of_T, channel_fits, square_fits)
        data[f"{T:g}"] = {"rows": [asdict(r) for r in rows],
                          "sentence": sentence(T, rows, square_fits)}
        lines += [f"**T = {T:g}**", "",
                  "| method | geometry | size | kappa (or the size column's quantity) | state "
                  "| size law / note |",
                  "|---|---|---|---|---|---|"]
        lines += [f"| {r.method} | {r.geometry} | {r.size} | "
                  + (_pm(r.kappa, r.kappa_err) if r.kappa_err is not None else f"{r.kappa:.3g}")
                  + f" | {r.state} | {r.law} |" for r in rows]
        lines += ["", data[f"{T:g}"]["sentence"], ""]
    (OUT / "one_answer.json").write_text(json.dumps(data, indent=1) + "\n")
    (OUT / "one_answer.md").write_text("\n".join(lines))
    print(f"wrote {OUT / 'one_answer.md'}")


if __name__ == "__main__":
    main()
