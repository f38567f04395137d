#!/usr/bin/env python3
"""Timestep scan: how large can dt get before kappa runs go wrong, at T = 0.07 and T = 0.54?

For each mean temperature, 4(18x18) with Gaussian reservoirs is run at increasing dt
(equil 100 + run 500 time units, the same physical time at every dt), and the run is
summed up: kappa, the drift of the conserved quantity etotal + E_tstat_cold + E_tstat_hot
relative to the heat current, the reservoir and strip temperatures, the wall-collision
rate, LAMMPS's ERROR line if it stopped, and the warnings of kappa.json.

  .venv/bin/python studies/stability/dt_scan.py [--T 0.07 0.54] [--dt 0.01 0.02 ...]

Writes results/stability/dt_scan.json and .csv.
"""

import argparse
import math

from common import RESULTS, flat, run, summary, write_csv, write_json

DTS = (0.01, 0.02, 0.025, 0.04, 0.05, 0.08, 0.1, 0.125, 0.2, 0.25, 0.5, 1.0, 2.0, 2.5, 5.0)
COLUMNS = ("T", "dt", "exit", "error", "kappa", "kappa_err", "kappa_flux", "kappa_reservoir",
           "drift_fraction", "drift_per_atom_kT", "strip_temperature.newt1",
           "strip_temperature.newt2", "wall_rate_vs_ideal_gas.newt1", "seconds", "warnings")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument("--T", type=float, nargs="+", default=[0.07, 0.54])
    parser.add_argument("--dt", type=float, nargs="+", default=list(DTS))
    parser.add_argument("--N", type=int, default=18)
    parser.add_argument("--equil", type=float, default=100)
    parser.add_argument("--run", type=float, default=500)
    parser.add_argument("--out", default=str(RESULTS / "dt_scan"))
    args = parser.parse_args()

    records = []
    for T in args.T:
        for dt in args.dt:
            steps_per_block = round(10 / dt)
            variables = dict(N=args.N, M=args.N, T=T, dt=dt, equil=args.equil, run=args.run,
                             sample=math.gcd(10, steps_per_block), restart_every=100)
            name = f"dt_T{T}_dt{dt}"
            result = summary(name, variables, *run(name, variables))
            result.update(T=T, dt=dt)
            records.append(result)
            print(f"T={T} dt={dt}: exit {result['exit']} kappa {result.get('kappa')} "
                  f"+/- {result.get('kappa_err')} drift {result.get('drift_fraction')} "
                  f"{result['error'] or ''} warnings {len(result['warnings'])}", flush=True)
    write_json(args.out + ".json", records)
    write_csv(args.out + ".csv", [flat(r) for r in records], COLUMNS)


if __name__ == "__main__":
    main()
