#!/usr/bin/env python3
"""Loop time of the default kappa decks against the neighbour skin, as list lifetimes.

  .venv/bin/python studies/performance/skin_scan.py [--life 6 8 11 16 22] [--repeat 3]
      [--case T007:1 --case T054:1] [--out results/performance/skin_scan.json]

skin = auto sizes the skin so that the hot reservoir's fastest atom needs about
params.SKIN_LIFE_STEPS steps to cross half of it; a lifetime of k steps here is the skin
auto skin x k / SKIN_LIFE_STEPS.  The rule was balanced against LAMMPS's neighbour build;
pair lucy's own list (neigh own) builds several times faster, which moves the balance
towards shorter lists.  Every round runs every lifetime of a case one after another
(ratios side by side, as deck_breakdown.py); reported are the medians over rounds and each
lifetime's per-round ratio to the current rule's.
"""

import argparse
import json
import statistics
import tempfile
from pathlib import Path

from deck_breakdown import REPO, run_case  # studies/performance/deck_breakdown.py

from lucy_kappa.params import SKIN_LIFE_STEPS, KappaParams


def skin_of(case, life):
    """The skin whose list lasts `life` steps for the fastest atom of the case's deck."""
    deck = case.split(":")[0]
    T, dt = {"T007": (0.07, 0.02), "T054": (0.54, 0.01)}[deck]
    auto = KappaParams(T=T, dt=dt, out="x").derived.skin
    return round(auto * life / SKIN_LIFE_STEPS, 3)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--life", type=int, nargs="+", default=[6, 8, 11, 16, 22])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--case", action="append", metavar="DECK:RANKS")
    parser.add_argument("--out", default=str(REPO / "results" / "performance" /
                                             "skin_scan.json"))
    args = parser.parse_args()
    cases = args.case or ["T007:1", "T054:1"]
    lives = sorted(set(args.life) | {SKIN_LIFE_STEPS})
    rounds = []
    with tempfile.TemporaryDirectory() as tmp:
        for number in range(args.repeat):
            rounds.append({case: {life: run_case(REPO, case, {"skin": skin_of(case, life)},
                                                 Path(tmp)) for life in lives}
                           for case in cases})
            print(f"round {number + 1} of {args.repeat} done", flush=True)
    results = {"rule_life": SKIN_LIFE_STEPS, "repeat": args.repeat, "cases": {}}
    for case in cases:
        entry = {}
        for life in lives:
            runs = [r[case][life] for r in rounds]
            ratios = [r[case][life]["loop_seconds_per_time_unit"]
                      / r[case][SKIN_LIFE_STEPS]["loop_seconds_per_time_unit"] for r in rounds]
            entry[str(life)] = {
                "skin": skin_of(case, life),
                "loop_seconds_per_time_unit": statistics.median(
                    run["loop_seconds_per_time_unit"] for run in runs),
                "list_builds": statistics.median(run["list_builds"] for run in runs),
                "dangerous_builds": max(run["dangerous_builds"] for run in runs),
                "Pair_percent": statistics.median(run["Pair_percent"] for run in runs),
                "ratio_to_rule": {"median": statistics.median(ratios), "min": min(ratios),
                                  "max": max(ratios)}}
        results["cases"][case] = entry
    Path(args.out).write_text(json.dumps(results, indent=1) + "\n")
    lines = ["| case | list life (steps) | skin | s per time unit | ratio to the rule's "
             f"({SKIN_LIFE_STEPS}) | list builds | dangerous |", "|---|---|---|---|---|---|---|"]
    for case, entry in results["cases"].items():
        for life, e in entry.items():
            r = e["ratio_to_rule"]
            lines.append(f"| {case} | {life} | {e['skin']:g} | "
                         f"{e['loop_seconds_per_time_unit']:.5f} | {r['median']:.3f} "
                         f"[{r['min']:.3f}, {r['max']:.3f}] | {e['list_builds']:.0f} | "
                         f"{e['dangerous_builds']} |")
    Path(args.out).with_suffix(".md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
