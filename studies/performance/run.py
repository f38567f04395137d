#!/usr/bin/env python3
"""The performance benchmarks of docs/performance.md, one after another, into results/performance/.

  .venv/bin/python studies/performance/run.py [--baseline /tmp/old] [--before-own-list /tmp/neigh_lammps]
      [--before-cluster /tmp/da920a5]

Kernel, the cluster kernel against the half list's in the default deck, the 3d one-type
kernels against the scalar loop, scaling, the default deck's sections against system size,
the kernels' floor (roofline) and a perf profile of the
default deck, the default deck and a 4(216x36) strip against the checkout before the cluster
kernel, the default deck against older checkouts, where a step's time goes at the decks'
automatic skins, replicas against ranks, time to a target error, the figure of merit of every
Table I point (which reads Table I's errors) and a long run against the baseline. The older
checkouts are folders holding the repository at a commit with its plugin built
(docs/performance.md, section 5, gives the commands): --baseline, main before the throughput
work (BASELINE_COMMIT, whose name the benchmarks' results carry), --before-own-list, the decks
before they used pair lucy's own neighbour list, and --before-cluster, BEFORE_CLUSTER_COMMIT,
the checkout that issue 25's goal compares with. Then: report.py.
"""

from lucy_kappa.study import Study, run_commands

STUDY = Study.of(__file__)
# the commit of the baseline checkout; its runs are named main_<commit> in the results
BASELINE_COMMIT = "e54dcec"
# the commit that issue 25's goal compares with (the default deck at half its wall time)
BEFORE_CLUSTER_COMMIT = "da920a5"


def arguments(argv=None):
    def options(parser):
        parser.add_argument("--baseline", default="/tmp/old",
                            help=f"checkout of {BASELINE_COMMIT}, plugin built")
        parser.add_argument("--before-own-list", default="/tmp/neigh_lammps",
                            help="checkout of the decks before pair lucy's own list")
        parser.add_argument("--before-cluster", default="/tmp/da920a5",
                            help=f"checkout of {BEFORE_CLUSTER_COMMIT}, plugin built")
    args = STUDY.run_arguments(__doc__, argv, options)
    if args.extra:
        raise SystemExit(f"unknown arguments: {' '.join(args.extra)}")
    return args


def commands(args):
    here = STUDY.relative(STUDY.folder)
    results = STUDY.relative(STUDY.results)
    baseline = f"main_{BASELINE_COMMIT}={args.baseline}"
    before_cluster = f"main_{BEFORE_CLUSTER_COMMIT}={args.before_cluster}"
    # the default deck in 3 rounds, and a 4(216x36) strip of 100 time units in 2
    strips = (("", "3", []), ("_216x36", "2", ["--var", "N=216", "--var", "M=36", "--var",
                                               "equil=20", "--var", "run=80", "--var",
                                               "block=10"]))

    def pair_kernel_skin(T, skin):
        return ["python", str(here / "pair_kernel.py"), "--styles", "lucy,lj/cut",
                "--sizes", "36x36", "--temperatures", T, "--skin", skin, "--no-dynamics",
                "--out", str(results / f"pair_kernel_skin{skin}.json")]
    return [["python", str(here / "pair_kernel.py"), "--repeat", "5"],
            ["python", str(here / "cluster_kernel.py"), "--rounds", "5"],
            ["python", str(here / "kernel3d.py"), "--rounds", "3"],
            ["python", str(here / "scaling.py"), "--repeat", "3"],
            ["python", str(here / "scaling.py"), "--sizes", "216x36", "--repeat", "2",
             "--out", str(results / "scaling_216x36.json")],
            ["python", str(here / "sizes.py"), "--rounds", "2"],
            ["python", str(here / "sizes.py"), "--neigh", "own", "--sizes", "18x18",
             "--rounds", "2", "--out", str(results / "sizes_own.json")],
            ["python", str(here / "roofline.py")],
            ["python", str(here / "profile.py")],
            *(["python", str(here / "deck_breakdown.py"), before_cluster, "new=.",
               "--case", "T007:1", "--case", "T054:1", "--repeat", repeat, *variables,
               "--out", str(results / f"against_{BEFORE_CLUSTER_COMMIT}{suffix}.json")]
              for suffix, repeat, variables in strips),
            ["python", str(here / "deck_breakdown.py"), baseline,
             f"neigh_lammps={args.before_own_list}", "new=.", "--repeat", "3"],
            pair_kernel_skin("0.07", "0.71"),
            pair_kernel_skin("0.54", "0.98"),
            ["python", str(here / "replicas.py"), "--measured", "6x6=0.0483@126000"],
            ["python", str(here / "time_to_target.py"), baseline, "new=.", "--repeat", "2"],
            ["python", str(here / "figure_of_merit.py"), args.baseline],
            [str(here / "long_run_check.sh"), args.baseline],
            [str(here / "long_run_check.sh"), args.before_cluster, "",
             str(results / f"long_run_check_{BEFORE_CLUSTER_COMMIT}.json")]]


if __name__ == "__main__":
    run_commands(commands(arguments()))
