#!/usr/bin/env python3
"""kappa's standard error against run length, from the records of one long run.

The production blocks of an output folder are cut to their first t time units for a ladder of
t, and each prefix is analysed as a run of that length. Also reported: the error of the two
estimators (microscopic flux, reservoir heat), of their plain mean (the deck's kappa), and of
their minimum-variance combination with the covariance taken from the blocks.

  .venv/bin/python studies/error_vs_length/report.py [--runs runs/error_vs_length]

With --runs, the run RUNS/calib_T0.07_G_N18_M18 (studies/error_vs_length/run.py makes it) is
analysed into results/error_vs_length/error_vs_length.json, and its own result, the
calibration run of 4(18x18) G T = 0.07 at 16 000 time units, into
calibration_T0.07_G_N18_M18_run16000.json (docs/results.md, the claims ledger).  Then, from
error_vs_length.json as it stands (committed or just written): error_vs_length.md (the table
docs/performance.md includes) and error_vs_length.png.
"""

import json

import numpy as np

from lucy_kappa import records
from lucy_kappa.kappa import analyse, analyse_folder, load_folder
from lucy_kappa.study import Study

STUDY = Study.of(__file__)
OUT = STUDY.results
RUN = "calib_T0.07_G_N18_M18"   # folder of the run under --runs (studies/error_vs_length/run.py)
CALIBRATION = OUT / "calibration_T0.07_G_N18_M18_run16000.json"


def prefix(flux, energy, profile, nblocks):
    """The first nblocks records of each kind."""
    cut = {k: v[:nblocks] for k, v in flux.items()}, {k: v[:nblocks] for k, v in energy.items()}
    return cut + (records.Profile(profile.steps[:nblocks], profile.x, profile.density[:nblocks],
                                  profile.temperature[:nblocks]),)


def error_against_length(folder):
    """error_vs_length.json of one long run."""
    flux, energy, profile, p, meta = load_folder(folder)
    block, equil = p.block, p.equil
    total_blocks = len(flux["step"])
    equil_blocks = int(round(equil / block))
    seconds_per_block = meta["wall_seconds"] / total_blocks
    rows = []
    t = 250.0
    while t <= (total_blocks - equil_blocks) * block + 1e-9:
        n = equil_blocks + int(round(t / block))
        r = analyse(*prefix(flux, energy, profile, n), p).to_json()
        rows.append({"run": t, "kappa": r["kappa"], "kappa_err": r["kappa_err"],
                     "kappa_flux_err": r["kappa_flux_err"],
                     "kappa_reservoir_err": r["kappa_reservoir_err"],
                     "relative_error": r["kappa_err"] / r["kappa"],
                     "converged": r["error_converged"],
                     "wall_seconds": seconds_per_block * n})
        t *= 2
    full = analyse(flux, energy, profile, p).to_json()
    # t^-1/2 fit of the converged part, and the cost of 5 % and 2 %
    fit_rows = [r for r in rows if r["run"] >= 1000]
    amplitude = np.exp(np.mean([np.log(r["relative_error"]) + 0.5 * np.log(r["run"]) for r in fit_rows]))
    slope = np.polyfit(np.log([r["run"] for r in fit_rows]),
                       np.log([r["relative_error"] for r in fit_rows]), 1)[0]
    per_unit = meta["wall_seconds"] / (total_blocks * block)
    cost = {f"{int(100 * target)}%": {"run": (amplitude / target) ** 2,
                                      "wall_seconds_one_core": (amplitude / target) ** 2 * per_unit + equil * per_unit}
            for target in (0.05, 0.02)}
    study = {"folder": str(folder), "N": p.N, "M": p.M, "T": p.T,
             "thermostat": p.thermostat, "dt": p.dt, "rows": rows,
             "fitted_exponent": float(slope), "relative_error_at_unit_time": float(amplitude),
             "cost": cost, "wall_seconds_per_time_unit": per_unit,
             "full_run": {"kappa": full["kappa"], "kappa_err": full["kappa_err"],
                          "kappa_flux": full["kappa_flux"], "kappa_flux_err": full["kappa_flux_err"],
                          "kappa_reservoir": full["kappa_reservoir"],
                          "kappa_reservoir_err": full["kappa_reservoir_err"],
                          "minimum_variance": full["kappa_minimum_variance"]}}
    return study


def markdown(study):
    """The table of error_vs_length.json's rows."""
    lines = ["| production run | kappa | error | relative | flux estimator error | reservoir estimator error |",
             "|---|---|---|---|---|---|"]
    lines += [f"| {r['run']:g} | {r['kappa']:.3f} | {r['kappa_err']:.3f} | "
              f"{100 * r['relative_error']:.1f} % | {r['kappa_flux_err']:.3f} | "
              f"{r['kappa_reservoir_err']:.3f} |" for r in study["rows"]]
    return "\n".join(lines) + "\n"


def figure(study, path):
    """The errors of kappa and of both estimators against run length, with t^-1/2."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    rows = study["rows"]
    fig, ax = plt.subplots(figsize=(5.5, 4))
    runs = np.array([r["run"] for r in rows])
    for key, label in (("kappa_err", "kappa (mean of both)"), ("kappa_flux_err", "microscopic flux"),
                       ("kappa_reservoir_err", "reservoir heat")):
        ax.loglog(runs, [r[key] for r in rows], "o-", label=label)
    ax.loglog(runs, study["relative_error_at_unit_time"] * study["full_run"]["kappa"] / np.sqrt(runs),
              "k:", label="t^-1/2")
    ax.set_xlabel("production run length (time units)")
    ax.set_ylabel("standard error of kappa")
    ax.set_title(f"4({study['N']}x{study['M']}) {study['thermostat']}, T = {study['T']:g}, "
                 f"dt = {study['dt']:g}")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=130)


def main():
    args = STUDY.arguments(__doc__)
    OUT.mkdir(parents=True, exist_ok=True)
    if args.runs:
        study = error_against_length(args.runs / RUN)
        (OUT / "error_vs_length.json").write_text(json.dumps(study, indent=1) + "\n")
        analyse_folder(args.runs / RUN).write(CALIBRATION)   # the run's kappa.json
        print(json.dumps({k: v for k, v in study.items() if k != "rows"}, indent=1))
    study = json.loads((OUT / "error_vs_length.json").read_text())
    (OUT / "error_vs_length.md").write_text(markdown(study))
    figure(study, OUT / "error_vs_length.png")
    print(markdown(study), end="")


if __name__ == "__main__":
    main()
