"""Figures: the temperature profile (the paper's Fig. 1) and kappa against strip length."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .kappa import fit_mask, line_fits, strip_bounds  # noqa: E402
from .stats import block_mean  # noqa: E402


def profile_figure(profile, result, p, path):
    """Time-averaged T(x) over the production blocks, across all four strips.

    Walls are dashed lines, the bands left out of the fits are shaded, and
    the fitted straight lines are drawn over the Newtonian strips.
    profile: records.Profile; result: its KappaResult; p: run parameters.
    """
    N, block = p.N, p.block
    production = profile.steps * p.dt - block >= p.equil - 1e-9 * block
    temperature = profile.temperature[production]
    mean = temperature.mean(axis=0)
    error = np.array([block_mean(column).error for column in temperature.T])
    band = result.exclude

    fig, ax = plt.subplots(figsize=(8, 4.2))
    ax.errorbar(profile.x, mean, yerr=error, fmt=".", ms=3, lw=0.8, color="k",
                label="kinetic temperature (ave/chunk)")
    for name, (lo, hi) in strip_bounds(N).items():
        ax.axvline(lo, color="0.4", ls="--", lw=0.8)
        ax.text(0.5 * (lo + hi), 1.0, name, transform=ax.get_xaxis_transform(),
                ha="center", va="bottom", fontsize=9)
        if name.startswith("newt"):
            ax.axvspan(lo, lo + band, color="0.85", lw=0)
            ax.axvspan(hi - band, hi, color="0.85", lw=0)
            mask = fit_mask(profile.x, lo, hi, band, p.binwidth)
            slope, intercept = line_fits(profile.x, mean[None, :], mask)
            xs = np.array([lo, hi])
            ax.plot(xs, slope[0] * xs + intercept[0], color="C3", lw=1.5)
    ax.axvline(4 * N, color="0.4", ls="--", lw=0.8)
    ax.plot([], [], color="C3", label="fits (shaded bands excluded)")
    ax.set_xlim(0, 4 * N)
    ax.set_xlabel("x")
    ax.set_ylabel("kT")
    ax.set_title(f"4({N}x{p.M}) {p.thermostat}, T = {p.T:g}: "
                 f"kappa = {result.kappa.value:.3g} +/- {result.kappa.error:.2g}", pad=16)
    ax.legend(loc="lower center", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def kappa_vs_length_figure(rows, path):
    """kappa against strip length N, one series per (T, thermostat).

    rows: dicts with N, T, thermostat, kappa, kappa_err and optionally
    kappa_enskog and kappa_paper (the calibration values).
    """
    temperatures = sorted({float(r["T"]) for r in rows})
    fig, axes = plt.subplots(1, len(temperatures), figsize=(5 * len(temperatures), 4), squeeze=False)
    for ax, T in zip(axes[0], temperatures):
        at_T = [r for r in rows if float(r["T"]) == T]
        for k, thermostat in enumerate(sorted({r["thermostat"] for r in at_T})):
            series = sorted((r for r in at_T if r["thermostat"] == thermostat),
                            key=lambda r: (int(r["N"]), int(r["M"])))
            ax.errorbar([int(r["N"]) + 0.4 * k for r in series],
                        [float(r["kappa"]) for r in series],
                        yerr=[float(r["kappa_err"]) for r in series], fmt="o", capsize=3,
                        label={"G": "Gaussian", "N": "Nose-Hoover"}.get(thermostat, thermostat))
        paper = [r for r in at_T if str(r.get("kappa_paper", "")).strip()]
        if paper:
            ax.plot([int(r["N"]) for r in paper], [float(r["kappa_paper"]) for r in paper],
                    "k*", ms=10, label="paper (calibration)")
        enskog = [float(r["kappa_enskog"]) for r in at_T if r.get("kappa_enskog") not in (None, "")]
        if enskog:
            ax.axhline(enskog[0], color="0.5", ls=":", label="Enskog")
        ax.set_xlabel("strip length N")
        ax.set_ylabel("kappa")
        ax.set_title(f"T = {T:g}")
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
