#!/usr/bin/env python3
"""Nose-Hoover reservoirs with tau far from the paper's K_eq tau^2 = 1 (deck variable tau_scale).

4(9x9) (a Nose-Hoover size of Table I), T = 0.07 and 0.54, tau_scale from 0.01 to 100
(tau = tau_scale / sqrt(K_eq), K_eq = n T of a reservoir of n = 81 particles), equil 100 +
run 2000 time units.  Each run is summed up by the reservoir temperatures (mean and
fluctuation against the target), the drift of the conserved quantity etotal + E_tstat
(fix nvt's own energy), kappa with its error, and kappa.json's warnings.

  .venv/bin/python studies/stability/tau_scan.py

Writes results/stability/tau_scan.json and .csv.
"""

import argparse

from common import DT, RESULTS, flat, run, summary, write_csv, write_json

from lucy_kappa.params import KappaParams, nose_hoover_tau, reservoir_temperatures

TAU_SCALES = (0.01, 0.03, 0.1, 0.3, 1, 3, 10, 100)
COLUMNS = ("T", "tau_scale", "tau_hot", "tau_hot_over_dt", "exit", "error", "kappa",
           "kappa_err", "drift_fraction", "reservoir_temperature.cold",
           "reservoir_temperature.hot", "strip_temperature.newt1", "seconds", "warnings")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument("--T", type=float, nargs="+", default=[0.07, 0.54])
    parser.add_argument("--tau-scale", type=float, nargs="+", default=list(TAU_SCALES))
    parser.add_argument("--N", type=int, default=9)
    parser.add_argument("--run", type=float, default=2000)
    parser.add_argument("--out", default=str(RESULTS / "tau_scan"))
    args = parser.parse_args()
    out = []
    for T in args.T:
        for scale in args.tau_scale:
            variables = dict(N=args.N, M=args.N, T=T, thermostat="N", tau_scale=scale,
                             equil=100, run=args.run)
            result = summary(f"tau_T{T}_s{scale}", variables, *run(f"tau_T{T}_s{scale}", variables))
            # as the deck's lk_tau_hot (KappaParams refuses the smallest tau_scale: the scan
            # shows why)
            T_hot = reservoir_temperatures(T, KappaParams.defaults()["ratio"])[1]
            tau_hot = nose_hoover_tau(scale, args.N * args.N, T_hot)
            result.update(T=T, tau_scale=scale, tau_hot=tau_hot, tau_hot_over_dt=tau_hot / DT)
            out.append(result)
            print(f"T={T} tau_scale={scale}: exit {result['exit']} kappa {result.get('kappa')} "
                  f"+/- {result.get('kappa_err')} drift {result.get('drift_fraction')} "
                  f"{result['error'] or ''} warnings {len(result['warnings'])}", flush=True)
    write_json(args.out + ".json", out)
    write_csv(args.out + ".csv", [flat(r) for r in out], COLUMNS)


if __name__ == "__main__":
    main()
