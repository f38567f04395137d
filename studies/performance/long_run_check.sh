#!/bin/sh
# kappa of the default 4(18x18) job, T = 0.07, dt = 0.02, over 20 000 time units: this checkout
# (two replicas) against an old one (OLD, two seeds side by side), into
# results/performance/long_run_check.json (or OUT).
#   studies/performance/long_run_check.sh /tmp/old [WORK [OUT]]
set -eu
old=$1; work=${2:-$(mktemp -d)}; here=$(cd "$(dirname "$0")/../.." && pwd)
out=${3:-$here/results/performance/long_run_check.json}
"$here/bin/lucy-kappa" run out="$work/new" T=0.07 dt=0.02 run=10000 --replicas 2
(cd "$old" && lmp -in inputs/kappa_T007.in -var run 10000 -var out "$work/old1" &
 lmp -in inputs/kappa_T007.in -var run 10000 -var seed 2034 -var out "$work/old2"; wait)
PYTHONPATH="$here/analysis" /usr/bin/python3 - "$work" "$out" <<'PY'
import json, math, sys
from lucy_kappa.results import KappaResult
work, out = sys.argv[1:]
# the old checkout's kappa.json may be of a schema this checkout refuses: read as plain JSON
old = [json.load(open(f"{work}/old{k}/kappa.json")) for k in (1, 2)]
new = KappaResult.read(f"{work}/new/kappa.json")
weights = [1 / r["kappa_err"] ** 2 for r in old]
mean = sum(w * r["kappa"] for w, r in zip(weights, old)) / sum(weights)
error = 1 / math.sqrt(sum(weights))
json.dump({"old_runs": [{"kappa": r["kappa"], "kappa_err": r["kappa_err"]} for r in old],
           "old_combined": {"kappa": mean, "kappa_err": error},
           "new": {"kappa": new.kappa.value, "kappa_err": new.kappa.error,
                   "replicas": [k.to_json() for k in new.replicas.kappa]},
           "difference_in_sigma": (new.kappa.value - mean) / math.hypot(error, new.kappa.error)},
          open(out, "w"), indent=1)
PY
