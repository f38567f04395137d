#!/usr/bin/env python3
"""Temperatures far above the studied range, and a large hot/cold ratio.

4(18x18), equil 100 + run 500 time units, Gaussian (G) and Nose-Hoover (N) reservoirs:
  T = 5 and T = 50 with T_hot/T_cold = 3, at the deck's dt = 0.01 and at a dt scaled so
  that dt sqrt(T_hot) / h stays at the default's value for T = 0.54;
  T = 0.54 with T_hot/T_cold = 10.
Each run is summed up by the drift of the conserved quantity (etotal + thermostat
energies) relative to the heat current, the reservoir temperatures (mean, std, target),
the strip temperatures, the wall-collision rate against the ideal-gas rate (confinement),
LAMMPS's ERROR line if it stopped, and kappa.json's warnings.

  .venv/bin/python studies/stability/hot_cases.py

Writes results/stability/hot_cases.json and .csv.
"""

import argparse

from common import RESULTS, flat, run, summary, write_csv, write_json

# name: deck variables
CASES = {
    "T5_G": dict(T=5, thermostat="G"),
    "T5_N": dict(T=5, thermostat="N"),
    "T5_G_dt0.0025": dict(T=5, thermostat="G", dt=0.0025),
    "T50_G": dict(T=50, thermostat="G"),
    "T50_N": dict(T=50, thermostat="N"),
    "T50_G_dt0.001": dict(T=50, thermostat="G", dt=0.001),
    "T0.54_ratio10_G": dict(T=0.54, ratio=10, thermostat="G"),
    "T0.54_ratio10_N": dict(T=0.54, ratio=10, thermostat="N"),
}
COLUMNS = ("case", "T", "ratio", "thermostat", "dt", "exit", "error", "kappa", "kappa_err",
           "kappa_enskog", "drift_fraction", "drift_per_atom_kT",
           "reservoir_temperature.cold", "reservoir_temperature.hot",
           "strip_temperature.newt1", "strip_temperature.newt2",
           "wall_rate_vs_ideal_gas.newt1", "wall_rate_vs_ideal_gas.hot", "seconds", "warnings")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument("--cases", nargs="+", default=list(CASES), choices=list(CASES))
    parser.add_argument("--out", default=str(RESULTS / "hot_cases"))
    args = parser.parse_args()
    records = []
    for case in args.cases:
        variables = dict(dict(N=18, M=18, equil=100, run=500, dt=0.01, ratio=3), **CASES[case])
        result = summary(case, variables, *run(f"hot_{case}", variables))
        result.update(case=case, **{k: variables[k] for k in ("T", "ratio", "thermostat", "dt")})
        records.append(result)
        print(f"{case}: exit {result['exit']} kappa {result.get('kappa')} drift "
              f"{result.get('drift_fraction')} {result['error'] or ''} "
              f"warnings {len(result['warnings'])}", flush=True)
    write_json(args.out + ".json", records)
    write_csv(args.out + ".csv", [flat(r) for r in records], COLUMNS)


if __name__ == "__main__":
    main()
