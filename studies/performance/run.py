#!/usr/bin/env python3
"""The performance benchmarks of docs/performance.md, one after another, into results/performance/.

  .venv/bin/python studies/performance/run.py [--baseline /tmp/old] [--before-own-list /tmp/neigh_lammps]

Kernel, the cluster kernel against the half list's in the default deck, scaling, the default
deck against older checkouts, where a step's time goes at the
decks' automatic skins, replicas against ranks, time to a target error, the figure of merit of every Table I point
(which reads Table I's errors) and a long run against the baseline.  The older checkouts are
folders holding the repository at a commit with its plugin built (docs/performance.md,
section 5, gives the commands): --baseline, main before the throughput work (BASELINE_COMMIT,
whose name the benchmarks' results carry), and --before-own-list, the decks before they used
pair lucy's own neighbour list.  Then: report.py.
"""

from lucy_kappa.study import Study, run_commands

STUDY = Study.of(__file__)
# the commit of the baseline checkout; its runs are named main_<commit> in the results
BASELINE_COMMIT = "e54dcec"


def arguments(argv=None):
    def options(parser):
        parser.add_argument("--baseline", default="/tmp/old",
                            help=f"checkout of {BASELINE_COMMIT}, plugin built")
        parser.add_argument("--before-own-list", default="/tmp/neigh_lammps",
                            help="checkout of the decks before pair lucy's own list")
    args = STUDY.run_arguments(__doc__, argv, options)
    if args.extra:
        raise SystemExit(f"unknown arguments: {' '.join(args.extra)}")
    return args


def commands(args):
    here = STUDY.relative(STUDY.folder)
    results = STUDY.relative(STUDY.results)
    baseline = f"main_{BASELINE_COMMIT}={args.baseline}"

    def pair_kernel_skin(T, skin):
        return ["python", str(here / "pair_kernel.py"), "--styles", "lucy,lj/cut",
                "--sizes", "36x36", "--temperatures", T, "--skin", skin, "--no-dynamics",
                "--out", str(results / f"pair_kernel_skin{skin}.json")]
    return [["python", str(here / "pair_kernel.py"), "--repeat", "5"],
            ["python", str(here / "cluster_kernel.py"), "--rounds", "5"],
            ["python", str(here / "scaling.py"), "--repeat", "3"],
            ["python", str(here / "deck_breakdown.py"), baseline,
             f"neigh_lammps={args.before_own_list}", "new=.", "--repeat", "3"],
            pair_kernel_skin("0.07", "0.71"),
            pair_kernel_skin("0.54", "0.98"),
            ["python", str(here / "replicas.py"), "--measured", "6x6=0.0483@126000"],
            ["python", str(here / "time_to_target.py"), baseline, "new=.", "--repeat", "2"],
            ["python", str(here / "figure_of_merit.py"), args.baseline],
            [str(here / "long_run_check.sh"), args.baseline]]


if __name__ == "__main__":
    run_commands(commands(arguments()))
