#!/usr/bin/env python3
"""Markdown tables of the performance benchmarks, from their JSON results in results/performance/.

  .venv/bin/python studies/performance/report.py

Writes, each from the JSON files that are present (every benchmark of this folder writes its
own; none of them is rerun here):
  pair_kernel.md   pair time of each style on a frozen configuration (pair_kernel.json,
                   pair_kernel.py); included in docs/performance.md, section 1
  scaling.md       1 against 2 ranks, and two runs at once (scaling.json, scaling.py);
                   included in section 4
  throughput.md    the default deck before and after (deck_breakdown.json, deck_breakdown.py),
                   replicas against ranks (replicas.json, replicas.py), time to a target error
                   (time_to_target.json, time_to_target.py), the figure of merit of every
                   Table I point (figure_of_merit.json, figure_of_merit.py) and where a step's
                   time goes (with pair_kernel_skin*.json, pair_kernel.py --skin); section 5
                   links to it.  The physical limit of a step is computed here from the
                   measured pieces (see limit_rows).
"""

import json
import math

from lucy_kappa.study import Study

STUDY = Study.of(__file__)
RESULTS = STUDY.results
SECTIONS = ("Pair", "Neigh", "Comm", "Modify", "Other")
H = 3.0  # kernel range of the decks
DEFAULT_ATOMS = 4 * 18 * 18  # the default decks: 4(18x18)


def ratio_text(ratio):
    return f"{ratio['median']:.3f} [{ratio['min']:.3f}, {ratio['max']:.3f}]"


def breakdown_table(results):
    """Goal 1: loop and whole-process wall time per time unit of every checkout against the
    first, and the sections of each."""
    names = list(results["checkouts"])
    old, others = names[0], names[1:]
    lines = [f"Medians of {results['repeat']} rounds, {', '.join(names)} one after another in "
             f"each; ratio to {old} per round: median [min, max].", "",
             "| case | checkout | s per time unit | loop ratio | whole-process ratio | "
             "list builds |", "|---|---|---|---|---|---|"]
    for case, entry in results["cases"].items():
        lines.append(f"| {case} | {old} | {entry[old]['loop_seconds_per_time_unit']:.4f} | "
                     f"1 | 1 | {entry[old]['list_builds']} |")
        for name in others:
            b = entry[name]
            lines.append(
                f"| | {name} | {b['loop_seconds_per_time_unit']:.4f} | "
                f"{ratio_text(b[f'loop_seconds_per_time_unit_ratio_to_{old}'])} | "
                f"{ratio_text(b[f'wall_seconds_ratio_to_{old}'])} | {b['list_builds']} |")
    lines += ["", f"Timing breakdown, percent of the loop time ({' / '.join(names)}):", "",
              "| case | " + " | ".join(SECTIONS) + " |", "|---" * (len(SECTIONS) + 1) + "|"]
    for case, entry in results["cases"].items():
        lines.append(f"| {case} | " + " | ".join(
            " / ".join(f"{entry[name][s + '_percent']:.1f}" for name in names)
            for s in SECTIONS) + " |")
    return lines


def limit_rows(breakdown, kernels):
    """Goal 2: where a step's time goes, against the cost of its pairs alone.

    Per atom and step, from the last checkout's single-rank cases: the measured time of
    each section, and the pair kernel's ns per listed pair on a frozen configuration at
    the same skin times the pairs a list holds (pi (h + skin)^2 / 2) and times the pairs
    that interact (pi h^2 / 2, the floor with no skin).
    """
    name = list(breakdown["checkouts"])[-1]
    lines = ["| case | ns per atom-step | Pair | Neigh | Modify | Comm + Other | "
             "kernel on frozen list (ns/pair) | listed pairs x that | interacting pairs x "
             "that |", "|---|---|---|---|---|---|---|---|---|"]
    for case, entry in breakdown["cases"].items():
        deck, ranks = case.split(":")
        kernel = kernels.get(deck)
        if ranks != "1" or kernel is None:
            continue
        b = entry[name]
        atoms = DEFAULT_ATOMS
        per_step = 1e9 * b["loop_seconds"] / b["steps"] / atoms
        part = {s: per_step * b[s + "_percent"] / 100 for s in SECTIONS}
        listed = 0.5 * math.pi * (H + kernel["skin"]) ** 2
        interacting = 0.5 * math.pi * H ** 2
        lines.append(
            f"| {case} | {per_step:.1f} | {part['Pair']:.1f} | {part['Neigh']:.1f} | "
            f"{part['Modify']:.1f} | {part['Comm'] + part['Other']:.1f} | "
            f"{kernel['ns_per_pair']:.2f} (skin {kernel['skin']:g}) | "
            f"{listed * kernel['ns_per_pair']:.1f} | {interacting * kernel['ns_per_pair']:.1f} |")
    return lines


def replicas_table(results):
    """Goal 3: wall time to the target with 1 rank, 2 ranks and 2 replicas (replicas.py)."""
    modes = ("1 rank", "2 ranks", "2 replicas")
    lines = [f"Target relative error {results['target']}, Gaussian T = 0.07, dt = 0.02; "
             f"equilibration {results['equil']:g} per run or replica; costs are medians of "
             f"{results['repeat']} rounds.", "",
             "| strips | production needed | s per time unit: 1 rank / 2 ranks / 2 replicas "
             "(each) | wall s to target: 1 rank | 2 ranks | 2 replicas | fastest |",
             "|---|---|---|---|---|---|---|"]
    for row in results["rows"]:
        cost, wall = row["seconds_per_time_unit"], row["wall_seconds_to_target"]
        lines.append(f"| 4({row['size']}) | {row['production_needed']:.0f} | "
                     + " / ".join(f"{cost[m]:.5f}" for m in modes) + " | "
                     + " | ".join(f"{wall[m]:.0f}" for m in modes) + f" | {row['fastest']} |")
    return lines


def time_to_target_table(results):
    """Goal 4: time to the target error, old command against new command, per round."""
    names = list(results["checkouts"])
    lines = [f"`lucy-kappa run out=... {' '.join(results['variables'])} --target "
             f"{results['target']}` from an empty folder:", "",
             "| round | " + " | ".join(f"{n}: wall s (kappa, replicas)" for n in names) + " |",
             "|---" * (len(names) + 1) + "|"]
    for number, entry in enumerate(results["rounds"], start=1):
        lines.append(f"| {number} | " + " | ".join(
            f"{entry[n]['wall_seconds']:.0f} ({entry[n]['kappa']:.3f} +/- "
            f"{entry[n]['kappa_err']:.3f}, {entry[n]['replicas']})" for n in names) + " |")
    summary = results[f"wall_seconds_ratio_to_{names[0]}"]
    lines += [""] + [f"Ratio {name}/{names[0]}: {ratio_text(r)}" for name, r in summary.items()]
    return lines


def figure_of_merit_table(results):
    """Goal 4: 1 / (relative error^2 x core-seconds) per Table I state point."""
    ways = ("main_e54dcec", "new", "paper_rk4")
    lines = ["| 4(N x M) | thermostat | T | relative error (Table I) | "
             + " | ".join(f"{w}: s/time unit, merit" for w in ways) + " | new / main |",
             "|---" * (len(ways) + 5) + "|"]
    for row in results["rows"]:
        lines.append(
            f"| 4({row['N']}x{row['M']}) | {row['thermostat']} | {row['T']:g} | "
            f"{row['relative_error']:.3f} | " + " | ".join(
                f"{row[f'{w}_seconds_per_time_unit']:.4f}, {row[f'{w}_figure_of_merit']:.3g}"
                for w in ways) + f" | "
            f"{row['new_figure_of_merit'] / row['main_e54dcec_figure_of_merit']:.2f} |")
    return lines


def pair_kernel_table(results):
    """Section 1: ns per pair, pair time relative to lj/cut and force evaluations per second."""
    lines = ["| atoms | T | style | ns per pair | pair time / lj/cut | force evaluations / s |",
             "|---|---|---|---|---|---|"]
    lines += [f"| {s['atoms']} | {s['T']:g} | {s['style']} | {s['ns_per_pair']:.2f} | "
              f"{s['pair_time_ratio_to_lj_cut']:.2f} | {s['steps_per_second']:.0f} |"
              for s in results["styles"]]
    return lines


def scaling_table(rows):
    """Section 4: speedup on 2 ranks, and two single-rank runs at once against 2-rank runs."""
    lines = ["| system | atoms | speedup 1 -> 2 ranks | two 1-rank runs together vs two 2-rank "
             "runs in turn |", "|---|---|---|---|"]
    lines += [f"| 4({r['N']}x{r['M']}) | {r['atoms']} | {r['speedup_2_ranks']:.2f} | "
              f"{r['throughput_gain_of_independent_runs']:.2f} x the throughput |" for r in rows]
    return lines


def throughput(load):
    """throughput.md's sections, from the JSON files load(name) finds (None: absent)."""
    kernels = {}
    for deck, skin_file in (("T007", "pair_kernel_skin0.71.json"),
                            ("T054", "pair_kernel_skin0.98.json")):
        data = load(skin_file)
        if data:
            T = 0.07 if deck == "T007" else 0.54
            kernels[deck] = next(s for s in data["styles"]
                                 if s["style"] == "lucy" and s["T"] == T and s["atoms"] == 1296)
    parts = ["# Throughput of the kappa deck (generated by studies/performance/report.py)", ""]
    sections = (("## Wall time per time unit, before and after", "deck_breakdown.json",
                 breakdown_table),
                ("## Replicas against ranks", "replicas.json", replicas_table),
                ("## Time to a target error", "time_to_target.json", time_to_target_table),
                ("## Figure of merit of every Table I state point", "figure_of_merit.json",
                 figure_of_merit_table))
    for title, name, table in sections:
        data = load(name)
        if data:
            parts += [title, ""] + table(data) + [""]
            if name == "deck_breakdown.json" and kernels:
                parts += ["## Where a step's time goes", ""] + limit_rows(data, kernels) + [""]
    return parts


def main():
    STUDY.arguments(__doc__, runs=False)

    def load(name):
        path = RESULTS / name
        return json.loads(path.read_text()) if path.is_file() else None

    outputs = {"throughput.md": throughput(load)}
    for name, table, source in (("pair_kernel.md", pair_kernel_table, "pair_kernel.json"),
                                ("scaling.md", scaling_table, "scaling.json")):
        data = load(source)
        if data:
            outputs[name] = table(data) + [""]
    for name, lines in outputs.items():
        (RESULTS / name).write_text("\n".join(lines))
        print(f"wrote {RESULTS / name}")


if __name__ == "__main__":
    main()
