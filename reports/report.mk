# The report pipeline, included by the top Makefile (which defines VENV, PY and STAMP first).
#
#   make report            full pipeline into reports/build (the paper's 30 x 30 SSO budget)
#   make report QUICK=1    same pipeline, small SSO budget, into reports/build/quick
#   make report BUILD=DIR  any build folder
#   make screenshot        headless-Chromium screenshot of DIR/index.html (installs chromium)
#
# Dependency graph (every node a real file, written atomically by its stage, the file
# written last being the target so that an interrupted stage is simply rerun; the sources
# each stage imports are listed in STAGE_DEPS_<stage>, see below):
#
#   sources -> DIR/tune_C.json (+ _history.npz)           for every registered controller C
#           -> DIR/tune_C_ripple.json   (beyond the paper)
#   DIR/tune_C.json -> DIR/sim_C_case{I,II}.json (+ .npz)
#   reports/paper/paper_data.json -> DIR/papergains_P_case{I,II}.json (+ .npz)  for the paper's P
#   sims + tunes -> DIR/figures/manifest.json (+ *.png)
#   sims + papergains sims + tunes + manifest -> DIR/results.json
#   every tuning -> DIR/beyond.json (+ figures/beyond_*.png)
#   tunes + the study -> DIR/realistic.json (+ figures/realistic_*.png)
#   sources -> DIR/crosscheck.json (the model against Pinocchio)
#   sources + model/robots/*.toml -> DIR/robots.json (+ figures/robots_*.png: every described
#           robot, its singularity margin and its Pinocchio check)
#   reports/results/NAME -> DIR/study/NAME/summary.json (a committed study, see below;
#           else the smoke study DIR/study/quick)
#   tunes -> DIR/export/manifest.json (+ C sources, the C closed loop's check, the
#            real-time budget, .fis/.fml files; make export)
#   results.json + manifest + beyond.json + realistic.json + crosscheck.json + robots.json
#            + export + reports/page/report.ipynb -> DIR/index.html
#
# The virtualenv ($(STAMP)) is an order-only prerequisite: it is built when missing, but
# reinstalling it (pyproject.toml touched) does not by itself retune anything.

QUICK ?= 0
ifeq ($(QUICK),1)
BUILD ?= reports/build/quick
TUNE_FLAGS := --quick
else
BUILD ?= reports/build
TUNE_FLAGS :=
endif

IT2RRR := $(VENV)/bin/it2rrr
REPORT_CASES := I II

# The registries' lists and each stage's prerequisites, written by `it2rrr list make` (see
# reports/stages/listing.py): REPORT_CONTROLLERS (the registry's in_report controllers),
# REPORT_PAPER_CONTROLLERS (those whose gains the paper published), REPORT_ALL_CONDITIONS (the
# scenario file's in_report conditions), and STAGE_DEPS_<stage>, the project files the stage
# imports (from the import graph, reports/files/sources.py) with the data it reads. Make
# rebuilds the file when a source changes and then rereads it. Read only for the goals that
# need it, so that make test, make lint and make clean never run it.
REPORT_VARS := $(BUILD)/make/variables.mk
REPORT_ALL_SRC := $(wildcard model/*.py fuzzy/*.py sso/*.py reports/*.py reports/*/*.py) \
	reports/config/scenarios.toml reports/page/report.ipynb
ifneq ($(filter report export screenshot $(BUILD)/%,$(MAKECMDGOALS)),)
include $(REPORT_VARS)
# The stages are processes that share nothing but their files (each written atomically, the
# compiled-code cache too), so independent ones run side by side: one job per core unless
# the command line says -j. Most of a stage's time is compiling its rollouts, one core each.
REPORT_JOBS ?= $(shell nproc 2>/dev/null || echo 1)
ifeq ($(filter -j% --jobs%,$(MAKEFLAGS))$(findstring j,$(firstword -$(MAKEFLAGS))),)
MAKEFLAGS += -j$(REPORT_JOBS)
endif
endif
# The installed environment is a prerequisite too: its it2rrr writes the file.
$(REPORT_VARS): $(REPORT_ALL_SRC) $(STAMP)
	@mkdir -p $(@D)
	$(IT2RRR) list make > $@.tmp && mv -f $@.tmp $@


REPORT_TUNES := $(foreach c,$(REPORT_CONTROLLERS),$(BUILD)/tune_$(c).json)
REPORT_RIPPLE_TUNES := $(foreach c,$(REPORT_CONTROLLERS),$(BUILD)/tune_$(c)_ripple.json)
REPORT_BEYOND := $(BUILD)/beyond.json
REPORT_SIMS := $(foreach c,$(REPORT_CONTROLLERS),$(foreach k,$(REPORT_CASES),$(BUILD)/sim_$(c)_case$(k).json))
REPORT_PAPER_SIMS := $(foreach c,$(REPORT_PAPER_CONTROLLERS),$(foreach k,$(REPORT_CASES),$(BUILD)/papergains_$(c)_case$(k).json))
REPORT_MANIFEST := $(BUILD)/figures/manifest.json
REPORT_RESULTS := $(BUILD)/results.json
REPORT_HTML := $(BUILD)/index.html
REPORT_EXPORT := $(BUILD)/export/manifest.json

.PHONY: report screenshot export

# A stage that fails leaves no target behind for make to take as done.
.DELETE_ON_ERROR:

report: $(REPORT_HTML)

# tune writes tune_C_history.npz first and tune_C.json last.
$(BUILD)/tune_%.json: $(STAGE_DEPS_tune) | $(STAMP)
	$(IT2RRR) tune --controller $* --paper-budget --out $@ $(TUNE_FLAGS)

# Beyond the paper: the same tuning on the ripple-limited cost (make picks this rule for
# tune_C_ripple.json: its stem is the shorter), then the study that compares everything.
$(BUILD)/tune_%_ripple.json: $(STAGE_DEPS_tune) | $(STAMP)
	$(IT2RRR) tune --controller $* --paper-budget --cost rmse_cartesian_ripple_limited \
		--out $@ $(TUNE_FLAGS)

$(REPORT_BEYOND): $(REPORT_TUNES) $(REPORT_RIPPLE_TUNES) $(STAGE_DEPS_beyond) | $(STAMP)
	$(IT2RRR) beyond --build $(BUILD)

# simulate writes sim_C_caseK.npz first and the .json beside it last. An infeasible run is
# an outcome the report shows (with its reason), so it does not stop the pipeline.
define REPORT_SIM_RULE
$(BUILD)/sim_$(1)_case%.json: $(BUILD)/tune_$(1).json $(STAGE_DEPS_simulate) | $(STAMP)
	$(IT2RRR) simulate --controller $(1) --case $$* --gains-from $$< \
		--out $$(@:.json=.npz) --allow-infeasible
endef
$(foreach c,$(REPORT_CONTROLLERS),$(eval $(call REPORT_SIM_RULE,$(c))))

# The paper's own gains (its Tables 3-4, from reports/paper/paper_data.json) on our model, untuned:
# the evidence of whether the paper's ranking comes from its gains or from the fuzzy sets.
REPORT_PAPER_GAINS_PY := import sys; from reports.paper.data import paper_gains_csv as g; \
	print(g(sys.argv[1]))
define REPORT_PAPER_SIM_RULE
$(BUILD)/papergains_$(1)_case%.json: $(STAGE_DEPS_simulate) | $(STAMP)
	gains=$$$$($(PY) -c '$(REPORT_PAPER_GAINS_PY)' $(1)) && \
	$(IT2RRR) simulate --controller $(1) --case $$* --gains $$$$gains --gains-label paper \
		--out $$(@:.json=.npz) --allow-infeasible
endef
$(foreach c,$(REPORT_PAPER_CONTROLLERS),$(eval $(call REPORT_PAPER_SIM_RULE,$(c))))

# The study behind the claims, the most complete one there is:
# 1. the committed results of PUBLISHED_STUDY (reports/results/NAME, it2rrr study --publish):
#    its statistics and figures recomputed here from its table, and REPORT_VERIFY of its tasks
#    rerun on this machine (the page shows the outcome, and whether the code version matches);
# 2. else the full default grid (make study STUDY=default: reports/build/study/default);
# 3. else the smoke study reports/study/specs/quick.toml, which the page names as such.
# QUICK=1 (make test) always runs the smoke study.
# PUBLISHED_COMPARE, when committed too, is compared with it seed by seed (robust tuning
# against nominal).
PUBLISHED_STUDY ?= realizable
PUBLISHED_COMPARE ?= robust
REPORT_VERIFY ?= 2
PUBLISHED_DIR := reports/results/$(PUBLISHED_STUDY)
PUBLISHED_COMPARE_DIR := $(if $(wildcard reports/results/$(PUBLISHED_COMPARE)/results.parquet),\
	reports/results/$(PUBLISHED_COMPARE))
STUDY_FULL_DIR := reports/build/study/default
ifeq ($(QUICK)$(wildcard $(PUBLISHED_DIR)/results.parquet),0$(PUBLISHED_DIR)/results.parquet)
REPORT_STUDY_DIR := $(BUILD)/study/$(PUBLISHED_STUDY)
$(REPORT_STUDY_DIR)/summary.json: $(STAGE_DEPS_study) $(wildcard $(PUBLISHED_DIR)/*) \
		$(if $(PUBLISHED_COMPARE_DIR),$(wildcard $(PUBLISHED_COMPARE_DIR)/*)) \
		reports/study/specs/$(PUBLISHED_STUDY).toml | $(STAMP)
	$(IT2RRR) study --spec $(PUBLISHED_STUDY) --from-published --out $(REPORT_STUDY_DIR) \
		$(if $(filter-out 0,$(REPORT_VERIFY)),--verify $(REPORT_VERIFY) --verify-seed 0) \
		$(if $(PUBLISHED_COMPARE_DIR),--compare $(PUBLISHED_COMPARE)) --no-progress
else ifeq ($(QUICK)$(wildcard $(STUDY_FULL_DIR)/summary.json),0$(STUDY_FULL_DIR)/summary.json)
REPORT_STUDY_DIR := $(STUDY_FULL_DIR)
else
REPORT_STUDY_DIR := $(BUILD)/study/quick
$(REPORT_STUDY_DIR)/summary.json: $(STAGE_DEPS_study) reports/study/specs/quick.toml | $(STAMP)
	$(IT2RRR) study --spec reports/study/specs/quick.toml --out $(REPORT_STUDY_DIR) --no-progress
endif
REPORT_STUDY := $(REPORT_STUDY_DIR)/summary.json

# Under realistic conditions: every controller, tuned on the ideal plant, run on each of the
# report's plant conditions (reports/config/scenarios.toml [condition.NAME]), with computed
# torque; tuned on each condition itself is the study's (its verdicts per condition).
# QUICK=1 runs the realistic condition alone, which keeps make test short (each condition is
# one more compiled rollout).
ifeq ($(QUICK),1)
REPORT_CONDITIONS := realistic
else
REPORT_CONDITIONS = $(REPORT_ALL_CONDITIONS)
endif
REPORT_REALISTIC := $(BUILD)/realistic.json
$(REPORT_REALISTIC): $(REPORT_TUNES) $(REPORT_STUDY) $(STAGE_DEPS_realistic) | $(STAMP)
	$(IT2RRR) realistic --build $(BUILD) --conditions $(REPORT_CONDITIONS) \
		--study $(REPORT_STUDY_DIR)

# The model against Pinocchio (ran: false when pin is not installed).
REPORT_CROSSCHECK := $(BUILD)/crosscheck.json
$(REPORT_CROSSCHECK): $(STAGE_DEPS_crosscheck) | $(STAMP)
	$(IT2RRR) crosscheck --out $@

# Every described robot (model/robots/*.toml): facts, singularity margin maps, the Pinocchio
# check (ran: false without pin), and T1, IT2 and the PD tuned by CMA-ES on each robot but the
# paper's (about 90 s at 1,000 evaluations; QUICK=1 tunes on the quick budget).
REPORT_ROBOTS := $(BUILD)/robots.json
$(REPORT_ROBOTS): $(STAGE_DEPS_robots) $(wildcard model/robots/*.toml) | $(STAMP)
	$(IT2RRR) robots --out $@ $(TUNE_FLAGS)

$(REPORT_MANIFEST): $(REPORT_SIMS) $(REPORT_TUNES) $(STAGE_DEPS_figures) | $(STAMP)
	$(IT2RRR) figures --build $(BUILD)

$(REPORT_RESULTS): $(REPORT_SIMS) $(REPORT_PAPER_SIMS) $(REPORT_TUNES) $(REPORT_MANIFEST) \
		$(STAGE_DEPS_tables) | $(STAMP)
	$(IT2RRR) tables --build $(BUILD)

$(REPORT_HTML): $(REPORT_RESULTS) $(REPORT_MANIFEST) $(REPORT_BEYOND) $(REPORT_REALISTIC) \
		$(REPORT_CROSSCHECK) $(REPORT_ROBOTS) $(REPORT_EXPORT) $(REPORT_STUDY) $(STAGE_DEPS_render) \
		| $(STAMP)
	$(IT2RRR) render --build $(BUILD) --study $(REPORT_STUDY_DIR)

# A look at the page as a reader sees it. Installs Debian's chromium when missing (this
# target only; never part of make test).
CHROMIUM ?= chromium
screenshot: $(BUILD)/screenshot.png

$(BUILD)/screenshot.png: $(REPORT_HTML)
	@command -v $(CHROMIUM) >/dev/null 2>&1 || { apt-get update && apt-get install -y chromium; }
	@profile=$$(mktemp -d) && \
	$(CHROMIUM) --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
		--disable-background-networking --disable-component-update --disable-sync \
		--hide-scrollbars --user-data-dir=$$profile --window-size=1280,4000 \
		--screenshot=$(abspath $@).tmp.png file://$(abspath $<) >$$profile.log 2>&1; \
	status=$$?; \
	if test $$status -eq 0 && test -s $(abspath $@).tmp.png; then \
		mv -f $(abspath $@).tmp.png $(abspath $@); rm -rf $$profile $$profile.log; \
	else \
		cat $$profile.log >&2; rm -rf $$profile $$profile.log $(abspath $@).tmp.png; exit 1; \
	fi
	@echo "screenshot: $@ (1280 x 4000 px, the top of the page)"

# make export: the tuned controllers and the robot dynamics as standalone C (see README).
export: $(REPORT_EXPORT)

$(REPORT_EXPORT): $(REPORT_TUNES) $(STAGE_DEPS_export) | $(STAMP)
	$(IT2RRR) export --build $(BUILD)
