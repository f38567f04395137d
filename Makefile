# The studies of this repository and the order between them.  Each study lives in
# studies/<name>/ (points file, run script, report) and writes only results/<name>/; its run
# folders go to runs/<name>/ (not committed).
#
#   make <study>    run the study (resuming where its runs stopped), then its report
#   make reports    every report again, without running anything: from runs/<name>/ where it
#                   exists, else from the CSV/JSON committed in results/<name>/; then the
#                   tables included in docs/*.md and docs/claims.md
#
# The order is that of the data: transport reads Table I's kappa of the 4(36x18) strips
# (results/table1/table1.csv); long_strips reads Table I and green_kubo's mean free path and
# box-size values (results/green_kubo/green_kubo.json); width reads the long strips' M = 9
# values (results/long_strips/kappa_vs_N.csv); one_answer reads long_strips, width and
# green_kubo.  The three campaigns (green_kubo's longest runs, long_strips, width) take many
# core-hours and continue across sessions from results/<study>/state/ (lucy_kappa.campaign);
# the performance benchmarks replicas.py and figure_of_merit.py read Table I's errors, and the
# claims ledger reads every study's results, so it comes last.
# A study's runs take from minutes (stability) to hours (table1, transport) of one core.

PYTHON ?= .venv/bin/python
STUDIES = equilibrium table1 transport green_kubo long_strips width one_answer timestep \
  error_vs_length performance stability
# old checkouts, plugin built, that the throughput benchmarks compare this one with
# (docs/performance.md, section 5): e54dcec, and bea04d7 (the decks before pair lucy's own list)
OLD ?= /tmp/old
NEIGH_LAMMPS ?= /tmp/neigh_lammps

.NOTPARALLEL:
.PHONY: $(STUDIES) reports docs $(addprefix report-,$(STUDIES))

# --runs runs/<study> where that folder exists
runs_of = $(if $(wildcard runs/$(1)),--runs runs/$(1))

equilibrium:
	$(PYTHON) studies/equilibrium/run.py
	$(MAKE) report-equilibrium

table1 transport timestep error_vs_length:
	studies/$@/run.sh
	$(MAKE) report-$@

green_kubo:
	bin/lucy-kappa sweep-fluid studies/green_kubo/points.csv --root runs/green_kubo --jobs 2
	$(PYTHON) studies/green_kubo/campaign.py run --jobs 2
	$(PYTHON) studies/green_kubo/campaign.py save
	$(PYTHON) studies/green_kubo/coverage.py
	$(MAKE) report-green_kubo

# runs (or resumes) every point, then saves each folder's continuation and the ledger
long_strips width:
	$(PYTHON) studies/$@/campaign.py run --jobs 2
	$(PYTHON) studies/$@/campaign.py save
	$(MAKE) report-$@

# the strips, boxes and theory side by side: reads the other studies' committed results
one_answer:
	$(MAKE) report-one_answer

performance:
	$(PYTHON) studies/performance/pair_kernel.py --repeat 5
	$(PYTHON) studies/performance/scaling.py --repeat 3
	$(PYTHON) studies/performance/deck_breakdown.py main_e54dcec=$(OLD) neigh_lammps=$(NEIGH_LAMMPS) \
	  new=. --repeat 3
	$(PYTHON) studies/performance/pair_kernel.py --styles lucy,lj/cut --sizes 36x36 \
	  --temperatures 0.07 --skin 0.71 --no-dynamics --out results/performance/pair_kernel_skin0.71.json
	$(PYTHON) studies/performance/pair_kernel.py --styles lucy,lj/cut --sizes 36x36 \
	  --temperatures 0.54 --skin 0.98 --no-dynamics --out results/performance/pair_kernel_skin0.98.json
	$(PYTHON) studies/performance/replicas.py --measured 6x6=0.0483@126000
	$(PYTHON) studies/performance/time_to_target.py main_e54dcec=$(OLD) new=. --repeat 2
	$(PYTHON) studies/performance/figure_of_merit.py $(OLD)
	studies/performance/long_run_check.sh $(OLD)
	$(MAKE) report-performance

stability:
	$(PYTHON) studies/stability/dt_scan.py
	$(PYTHON) studies/stability/hot_cases.py
	$(PYTHON) studies/stability/tau_scan.py
	$(PYTHON) studies/stability/geometry_cases.py
	$(PYTHON) studies/stability/kill_resume.py
	$(PYTHON) studies/stability/long_run.py --T 0.07
	$(PYTHON) studies/stability/long_run.py --T 0.54

reports: $(addprefix report-,$(STUDIES)) docs

# the equilibrium report reads its runs only; without them its committed results stand
report-equilibrium:
	$(if $(wildcard runs/equilibrium),$(PYTHON) studies/equilibrium/report.py)

report-table1 report-transport report-green_kubo report-long_strips report-width \
  report-one_answer report-timestep report-error_vs_length:
	$(PYTHON) studies/$(@:report-%=%)/report.py $(call runs_of,$(@:report-%=%))

report-performance:
	$(PYTHON) studies/performance/report.py

# the stability scripts write their results themselves: nothing to regenerate
report-stability:

docs:
	$(PYTHON) studies/include_tables.py
	$(PYTHON) studies/claims/ledger.py
