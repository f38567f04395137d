# The studies of this repository and the order between them.  Each study lives in
# studies/<name>/ in one shape: its points file (where its parameters are a list of state
# points), run.py, which runs it and puts its run folders in runs/<name>/ (not committed), and
# report.py, which writes only results/<name>/ (lucy_kappa.study).
#
#   make <study>    run the study (resuming where its runs stopped), then its report
#   make reports    every report again, without running anything: from runs/<name>/ where it
#                   exists, else from the CSV/JSON committed in results/<name>/; then the
#                   tables included in docs/*.md and docs/claims.md
#
# The order is that of the data: transport reads Table I's kappa of the 4(36x18) strips
# (results/table1/table1.csv); long_strips reads Table I and green_kubo's mean free path and
# box-size values (results/green_kubo/green_kubo.json); nemd (wall-free eHEX boxes) stands
# alone; sound (the sound modes and the size law) reads nemd and green_kubo, and green_kubo's
# model rule reads sound's damping; width reads the long strips' M = 9 values
# (results/long_strips/kappa_vs_N.csv) and the model rule's kappa(T); shock reads equilibrium and green_kubo; transport_map (the map over
# dimension, neighbours and noise) stands alone; one_answer (a report only)
# reads long_strips, width, nemd, sound and green_kubo (tail.py's A, which report-green_kubo rewrites after green_kubo.json,
# and channel_fit.py's refits of the saved states, 20-30 minutes, rerun by hand when a state
# changes: studies/green_kubo/README.md).  The three campaigns (green_kubo's longest runs,
# long_strips, width) take many core-hours and continue across sessions from
# results/<study>/state/ (lucy_kappa.campaign); the performance benchmarks replicas.py and
# figure_of_merit.py read Table I's errors, and the claims ledger reads every study's
# results, so it comes last.
# A study's runs take from minutes (stability) to hours (table1, transport) of one core.

PYTHON ?= .venv/bin/python
STUDIES = equilibrium table1 transport green_kubo long_strips nemd sound width shock \
  transport_map one_answer timestep error_vs_length performance stability
# the older checkouts, plugin built, that the throughput benchmarks compare this one with
# (studies/performance/run.py; docs/performance.md, section 5, gives their commits):
# main before the throughput work, the decks before pair lucy's own neighbour list, and the
# decks before its cluster kernel
BASELINE ?= /tmp/old
BEFORE_OWN_LIST ?= /tmp/neigh_lammps
BEFORE_CLUSTER ?= /tmp/da920a5
run_options_performance = --baseline $(BASELINE) --before-own-list $(BEFORE_OWN_LIST) \
  --before-cluster $(BEFORE_CLUSTER)
# what a study's report is followed by: tail.py's A derives from green_kubo.json; the sound
# modes' size law reads nemd's and green_kubo's results, the Green-Kubo model rule the
# measured sound damping; the shocks' Navier-Stokes-Fourier and viscoelastic readings the
# shock report and the transport map's committed pilot.json (steadiness.py, precursor.py and
# registration.py, 10-20 minutes each, are rerun by hand); the one-answer screens read all of them
after_report_shock = $(PYTHON) studies/shock/nsf.py && $(PYTHON) studies/shock/viscoelastic.py
after_report_green_kubo = $(PYTHON) studies/green_kubo/tail.py
after_report_sound = $(PYTHON) studies/sound/size_law.py && \
  $(PYTHON) studies/green_kubo/model_rule.py
after_report_transport_map = $(PYTHON) studies/transport_map/figure.py && \
  $(PYTHON) studies/transport_map/weak_coupling.py
after_report_one_answer = $(PYTHON) studies/one_answer/screen.py

.NOTPARALLEL:
.PHONY: $(STUDIES) reports docs $(addprefix report-,$(STUDIES))

# --runs runs/<study> where that folder exists
runs_of = $(if $(wildcard runs/$(1)),--runs runs/$(1))

# run.py, else the campaign (one_answer has neither: it reads the other studies' results),
# then the report
$(STUDIES):
	$(if $(wildcard studies/$@/run.py),$(PYTHON) studies/$@/run.py $(run_options_$@),\
	  $(if $(wildcard studies/$@/campaign.py),$(PYTHON) studies/$@/campaign.py run --jobs 1))
	$(MAKE) report-$@

reports: $(addprefix report-,$(STUDIES)) docs

# from the runs where present, else from the committed results
report-equilibrium report-table1 report-transport report-green_kubo report-long_strips \
  report-width report-nemd report-sound report-shock report-transport_map report-timestep \
  report-error_vs_length:
	$(PYTHON) studies/$(@:report-%=%)/report.py $(call runs_of,$(@:report-%=%))
	$(after_report_$(@:report-%=%))

# from committed results only: the other studies' (one_answer), or those the benchmarks and
# cases wrote (performance, stability)
report-one_answer report-performance report-stability:
	$(PYTHON) studies/$(@:report-%=%)/report.py
	$(after_report_$(@:report-%=%))

docs:
	$(PYTHON) studies/include_tables.py
	$(PYTHON) studies/claims/ledger.py
