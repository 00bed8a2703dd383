# pipeline/case.mk: the generic per-case chain (issue 9), included at the end of
# pipeline/module.mk, after pipeline/cases.mk (the synth + loft rules of tc1-tc3).
#
#   make tc1 | tc2 | tc3          the synthetic recovery of a test case into runs/tcN/
#   make tc2-truth | tc3-truth    its forward run with chordae and contact alone (truth.png)
#   make CASE=path/to/case        a case folder (with case.ini) or an .ini file into
#                                 runs/<name>/ (name: the folder's name or the file's stem)
#   make CASES="a b c" cases      several cases (pipeline/nightly uses this with -k -j N)
#   make CASE=x case-check        the trivial per-case target: checked settings only
#
# The chain of one case (files in runs/<name>/; every step through pipeline/run-step,
# which times it into time/<step>.json, logs it into logs/<step>.log and, on failure,
# writes failed.json with the reason):
#
#   case.ini, mesh.vtkhdf   finesse-synth + finesse-loft (synthetic: cases.mk for tc1-tc3),
#                           or finesse-loft -c CASE.ini (real case: lofted or imported)
#   annulus.vtkhdf          finesse-annulus, when [loads] annulus_motion is on
#   free_edge.vtkhdf        finesse-annulus --free-edge, when the FINESSE run follows a
#                           free edge mapped from curves, or its enforcement pulls the
#                           free edge onto them ([pipeline] enforce_free_edge_curve)
#                           (pipeline/case-info FREE_EDGE):
#                           synthetic, from the systolic curves the target step carries
#                           from the truth; real, from [case] systolic_free_edge; either,
#                           with [case] systolic_free_edge_from_target, from the target
#   truth.vtkhdf            synthetic only: finesse-forward with the case's own settings
#                           ([pipeline] truth_set on top)
#   target.vtk              synthetic only: finesse-target of the truth (remeshed, optional
#                           noise: [pipeline] target_*; with finesse_chordae =
#                           free-edge-curve also systolic_free_edge{,_commissures}.mrk.json);
#                           a real case's target is its own
#   forward.vtkhdf          the FINESSE forward run: for a synthetic case deliberately
#                           wrong (pressure x finesse_pressure_factor, CEF instead of
#                           chordae: [pipeline] finesse_*), then finesse_set
#   enforced.vtkhdf         finesse-enforce onto the target, once that stage exists; while
#                           it does not, the chain measures forward.vtkhdf and the summary
#                           says "enforce": "not available"
#   bldm.json/.vtkhdf       finesse-bldm of the result against the target
#   strain.json/.vtkhdf     finesse-strain of the result (synthetic: against the truth)
#   e1.png, bldm.png        finesse-render: first principal strain and BLDM maps
#   summary.json            pipeline/summary: bldm, strain_error, wall_s, status
#
# Every file depends on the files it is made from, on the case file and on the stage
# binary that makes it, so `make` redoes exactly what an edit made stale, and `make -q`
# after a run says "up to date".  (Editing this file or pipeline/run-step does not
# count as a change: rerun with `make -B` or delete runs/<name>/ after such edits.)
#
# The stages run single-threaded (PIPE_THREADS, default 1): cases run in parallel
# with -j, and on a shared machine OpenMP threads that wait for cores cost far more
# than they give.  OPENBLAS_NUM_THREADS=1 and GALLIUM_DRIVER=llvmpipe as for the tests.
#
# Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later (see COPYING).

PIPE_THREADS ?= 1
RENDER_SIZE  ?= 1200x900
# PIPE_STEP_TIMEOUT: wall-clock limit of each step in seconds (0: none); a step that
# runs longer is killed and the case fails with "timed out" (pipeline/nightly sets it).
PIPE_STEP_TIMEOUT ?= 0
PIPE_ENV  = OMP_NUM_THREADS=$(PIPE_THREADS) OPENBLAS_NUM_THREADS=1 GALLIUM_DRIVER=llvmpipe
PIPE_STEP = $(PIPE_ENV) pipeline/run-step --bin $(BIN) $(if $(filter-out 0,$(PIPE_STEP_TIMEOUT)),--timeout $(PIPE_STEP_TIMEOUT))

# finesse-enforce is used as soon as it is a stage of the build (solver_STAGES) or
# its binary exists.
ENFORCE_BIN := $(BIN)/finesse-enforce
PIPE_HAVE_ENFORCE := $(if $(filter $(ENFORCE_BIN),$(STAGE_BINS))$(wildcard $(ENFORCE_BIN)),yes,no)
PIPE_RESULT := $(if $(filter yes,$(PIPE_HAVE_ENFORCE)),enforced,forward)

# PIPE_STAGE_DEPS=no drops the stage binaries from the prerequisites (pipe_bin, defined
# in pipeline/cases.mk, which is read first).

# --- the chain of one case ---------------------------------------------------
# $(1) name   $(2) kind (tc1|tc2|tc3|real)   $(3) annulus motion (yes|no)
# $(4) target file name ([case] target)      $(5) source case file
# $(6) yes: this file makes case.ini (synthetic) / mesh.vtkhdf; no: cases.mk does
# $(7) yes: the FINESSE run follows a free edge mapped from curves (free_edge.vtkhdf);
#      enforce: only its enforcement reads that map (enforce_free_edge_curve); no
define pipe_case_chain
PIPE_DIR_$(1)    := $(RUNS)/$(1)
PIPE_SYN_$(1)    := $(if $(filter real,$(2)),,yes)
# The case file the stages read: the synth copy (synthetic) or the source (real:
# its file names are relative to its folder).
PIPE_INI_$(1)    := $(if $(filter real,$(2)),$(5),$(RUNS)/$(1)/case.ini)
PIPE_TARGET_$(1) := $(if $(filter real,$(2)),$(dir $(5))$(4),$(RUNS)/$(1)/$(4))
PIPE_ANN_$(1)    := $(if $(filter yes,$(3)),$(RUNS)/$(1)/annulus.vtkhdf)
PIPE_RES_$(1)    := $(RUNS)/$(1)/$(PIPE_RESULT).vtkhdf
PIPE_FE_$(1)     := $(if $(filter yes enforce,$(7)),$(RUNS)/$(1)/free_edge.vtkhdf)
PIPE_FE_FWD_$(1) := $(if $(filter yes,$(7)),$(RUNS)/$(1)/free_edge.vtkhdf)

ifeq ($(6)$(if $(filter real,$(2)),,syn),yessyn)
$(RUNS)/$(1)/case.ini: $(5) $(call pipe_bin,synth)
	@mkdir -p $$(@D)
	$$(if $(Q),@echo "  SYNTH   $$(@D)")
	$(Q)$(PIPE_STEP) --case-dir $$(@D) --step synth -- $(BIN)/finesse-synth $(2) -c $(5) -o $$(@D) -q
endif
ifeq ($(6),yes)
$(RUNS)/$(1)/mesh.vtkhdf: $$(PIPE_INI_$(1)) $(call pipe_bin,loft)
	@mkdir -p $$(@D)
	$$(if $(Q),@echo "  LOFT    $$@")
	$(Q)$(PIPE_STEP) --case-dir $$(@D) --step loft -- $(BIN)/finesse-loft -c $$(PIPE_INI_$(1)) -o $$@ -q
endif

$(RUNS)/$(1)/annulus.vtkhdf: $(RUNS)/$(1)/mesh.vtkhdf $$(PIPE_INI_$(1)) $(call pipe_bin,annulus)
	$$(if $(Q),@echo "  ANNULUS $$@")
	$(Q)$(PIPE_STEP) --case-dir $$(@D) --step annulus -- $(BIN)/finesse-annulus --mesh $$< \
	    -c $$(PIPE_INI_$(1)) -o $$@ -q

$(RUNS)/$(1)/truth.vtkhdf: $(RUNS)/$(1)/mesh.vtkhdf $$(PIPE_INI_$(1)) $$(PIPE_ANN_$(1)) $(call pipe_bin,forward)
	$$(if $(Q),@echo "  TRUTH   $$@")
	$(Q)$(PIPE_STEP) --case-dir $$(@D) --step forward_truth --role truth --config $$(PIPE_INI_$(1)) -- \
	    $(BIN)/finesse-forward $$< -c $$(PIPE_INI_$(1)) -o $$@ $$(addprefix --annulus ,$$(PIPE_ANN_$(1))) -q

# (the target step writes the synthetic systolic free-edge curves beside the target; and
# with [case] systolic_free_edge_from_target the free edge is read off the target itself)
$(RUNS)/$(1)/free_edge.vtkhdf: $(RUNS)/$(1)/mesh.vtkhdf $$(PIPE_INI_$(1)) $(call pipe_bin,annulus) \
    $$(PIPE_TARGET_$(1))
	$$(if $(Q),@echo "  FREEEDGE $$@")
	$(Q)$(PIPE_STEP) --case-dir $$(@D) --step free_edge --role free-edge --config $$(PIPE_INI_$(1)) -- \
	    $(BIN)/finesse-annulus --free-edge --mesh $$< -c $$(PIPE_INI_$(1)) -o $$@ -q

ifeq ($$(PIPE_SYN_$(1)),yes)
$$(PIPE_TARGET_$(1)): $(RUNS)/$(1)/truth.vtkhdf $$(PIPE_INI_$(1)) $(call pipe_bin,target)
	$$(if $(Q),@echo "  TARGET  $$@")
	$(Q)$(PIPE_STEP) --case-dir $$(@D) --step target --role target --config $$(PIPE_INI_$(1)) -- \
	    $(BIN)/finesse-target $$< -o $$@ -q
endif

# A synthetic case's FINESSE run waits for its truth: with [pipeline] finesse_chordae =
# prescribed-free-edge, run-step hands the truth to finesse-forward/-enforce (--free-edge);
# with a free edge from curves, free_edge.vtkhdf.
$(RUNS)/$(1)/forward.vtkhdf: $(RUNS)/$(1)/mesh.vtkhdf $$(PIPE_INI_$(1)) $$(PIPE_ANN_$(1)) $(call pipe_bin,forward) \
    $$(if $$(PIPE_SYN_$(1)),$(RUNS)/$(1)/truth.vtkhdf) $$(PIPE_FE_FWD_$(1))
	@mkdir -p $$(@D)
	$$(if $(Q),@echo "  FORWARD $$@")
	$(Q)$(PIPE_STEP) --case-dir $$(@D) --step forward --role finesse --config $$(PIPE_INI_$(1)) -- \
	    $(BIN)/finesse-forward $$< -c $$(PIPE_INI_$(1)) -o $$@ $$(addprefix --annulus ,$$(PIPE_ANN_$(1))) -q

$(RUNS)/$(1)/enforced.vtkhdf: $(RUNS)/$(1)/forward.vtkhdf $$(PIPE_TARGET_$(1)) $$(PIPE_INI_$(1)) $$(PIPE_ANN_$(1)) \
    $$(PIPE_FE_$(1)) $(call pipe_bin,enforce)
	$$(if $(Q),@echo "  ENFORCE $$@")
	$(Q)$(PIPE_STEP) --case-dir $$(@D) --step enforce --role enforce --config $$(PIPE_INI_$(1)) -- \
	    $(ENFORCE_BIN) $$< $$(PIPE_TARGET_$(1)) -c $$(PIPE_INI_$(1)) -o $$@ $$(addprefix --annulus ,$$(PIPE_ANN_$(1))) -q

$(RUNS)/$(1)/bldm.json: $$(PIPE_RES_$(1)) $$(PIPE_TARGET_$(1)) $(call pipe_bin,bldm)
	$$(if $(Q),@echo "  BLDM    $$@")
	$(if $(filter no,$(PIPE_HAVE_ENFORCE)),@echo "  NOTE    finesse-enforce not available: $(1) measures the forward result")
	$(Q)$(PIPE_STEP) --case-dir $$(@D) --step bldm -- $(BIN)/finesse-bldm $$< $$(PIPE_TARGET_$(1)) \
	    -o $$(@D)/bldm.vtkhdf --json $$@ -q

$(RUNS)/$(1)/strain.json: $$(PIPE_RES_$(1)) $$(if $$(PIPE_SYN_$(1)),$(RUNS)/$(1)/truth.vtkhdf) $(call pipe_bin,strain)
	$$(if $(Q),@echo "  STRAIN  $$@")
	$(Q)$(PIPE_STEP) --case-dir $$(@D) --step strain -- $(BIN)/finesse-strain - $$< \
	    $$(if $$(PIPE_SYN_$(1)),--truth $(RUNS)/$(1)/truth.vtkhdf) -o $$(@D)/strain.vtkhdf --json $$@ -q

$(RUNS)/$(1)/e1.png: $(RUNS)/$(1)/strain.json $(call pipe_bin,render)
	$$(if $(Q),@echo "  RENDER  $$@")
	$(Q)$(PIPE_STEP) --case-dir $$(@D) --step render_e1 -- $(BIN)/finesse-render $$(@D)/strain.vtkhdf \
	    -o $$@ --field E1 --view all --size $(RENDER_SIZE) --unit "" \
	    --title "$(1): first principal strain E1 ($(PIPE_RESULT) result)" -q

$(RUNS)/$(1)/bldm.png: $(RUNS)/$(1)/bldm.json $(call pipe_bin,render)
	$$(if $(Q),@echo "  RENDER  $$@")
	$(Q)$(PIPE_STEP) --case-dir $$(@D) --step render_bldm -- $(BIN)/finesse-render $$(@D)/bldm.vtkhdf \
	    -o $$@ --field bldm --view all --size $(RENDER_SIZE) --unit mm --target $$(PIPE_TARGET_$(1)) \
	    --title "$(1): BLDM to the target ($(PIPE_RESULT) result)" -q

$(RUNS)/$(1)/summary.json: $(RUNS)/$(1)/bldm.json $(RUNS)/$(1)/strain.json $(RUNS)/$(1)/e1.png \
                           $(RUNS)/$(1)/bldm.png pipeline/summary
	$(Q)$(PIPE_ENV) pipeline/summary $$(@D) --name $(1) --kind $(2) --enforce $(PIPE_HAVE_ENFORCE) \
	    --result $(PIPE_RESULT) -o $$@

$(RUNS)/$(1)/settings.ini: $(5) $(call pipe_bin,settings)
	@mkdir -p $$(@D)
	$(Q)$(PIPE_STEP) --case-dir $$(@D) --step check -- sh -c '$(BIN)/finesse-settings check $(5) > $$@.tmp && mv $$@.tmp $$@'

.PHONY: $(1)-check $(1)-clean
$(1)-check: $(RUNS)/$(1)/settings.ini
$(1)-clean:
	rm -rf $(RUNS)/$(1)
PIPE_SUMMARIES += $(RUNS)/$(1)/summary.json
endef

# Adds the case at path $(1) (folder with case.ini, or .ini file).
define pipe_add_case
$(eval _pipe_info := $(shell pipeline/case-info $(1)))
$(if $(filter ?,$(word 1,$(_pipe_info))),$(error $(wordlist 3,1000,$(_pipe_info))))
$(eval _pipe_name := $(word 1,$(_pipe_info)))
$(if $(filter $(_pipe_name),$(PIPE_CASE_NAMES)),$(if $(filter $(_pipe_name),$(TC_CASES)),$(if $(filter $(abspath configs/$(_pipe_name).ini),$(abspath $(word 5,$(_pipe_info)))),,$(error $(1): case name $(_pipe_name) is taken by configs/$(_pipe_name).ini (runs/$(_pipe_name)): rename the folder or give another RUNS=)),$(error $(1): a second case named $(_pipe_name))))
$(if $(filter $(_pipe_name),$(PIPE_CASE_NAMES)),,\
  $(eval PIPE_CASE_NAMES += $(_pipe_name))\
  $(eval $(call pipe_case_chain,$(_pipe_name),$(word 2,$(_pipe_info)),$(word 3,$(_pipe_info)),$(word 4,$(_pipe_info)),$(word 5,$(_pipe_info)),yes,$(word 6,$(_pipe_info)))))
$(eval PIPE_GOALS += $(RUNS)/$(_pipe_name)/summary.json)
$(eval PIPE_CHECKS += $(RUNS)/$(_pipe_name)/settings.ini)
endef

# The synthetic test cases: case.ini and mesh.vtkhdf come from pipeline/cases.mk.
PIPE_CASE_NAMES :=
$(foreach c,$(TC_CASES),\
  $(eval _pipe_info := $(shell pipeline/case-info configs/$(c).ini))\
  $(eval PIPE_CASE_NAMES += $(c))\
  $(eval $(call pipe_case_chain,$(c),$(word 2,$(_pipe_info)),$(word 3,$(_pipe_info)),$(word 4,$(_pipe_info)),configs/$(c).ini,no,$(word 6,$(_pipe_info)))))

.PHONY: $(TC_CASES)
$(foreach c,$(TC_CASES),$(eval $(c): $(RUNS)/$(c)/summary.json))

# make tc2-truth | tc3-truth: the forward run with the case's own settings (chordae,
# contact) alone, and its closed shape coloured by the contact pressure (truth.png).
define tc_truth_rules
$(RUNS)/$(1)/truth.png: $(RUNS)/$(1)/truth.vtkhdf $(call pipe_bin,render)
	$$(if $(Q),@echo "  RENDER  $$@")
	$(Q)$(PIPE_ENV) $(BIN)/finesse-render $$< -o $$@ --field contact_pressure --view all \
	    --size $(RENDER_SIZE) --title "$(1): the forward run with chordae, closed (contact pressure)" -q

.PHONY: $(1)-truth
$(1)-truth: $(RUNS)/$(1)/truth.png
endef
$(foreach c,$(TC_CASES),$(eval $(call tc_truth_rules,$(c))))

# CASE=... and CASES="...": `make CASE=x` runs that case (it becomes the default goal).
PIPE_GOALS :=
PIPE_CHECKS :=
$(foreach c,$(CASE) $(CASES),$(call pipe_add_case,$(c)))

.PHONY: case cases case-check pipe-stages
pipe-stages: $(STAGE_BINS)
case cases: $(PIPE_GOALS)
case-check: $(PIPE_CHECKS)
ifneq ($(strip $(CASE)),)
.DEFAULT_GOAL := case
endif

# --- batches ------------------------------------------------------------------
# make nightly [NIGHTLY_DIR=configs] [NIGHTLY_JOBS=2] [NIGHTLY_STEP_TIMEOUT=3600]: every
# case of a folder, -k -j N, each step killed after the timeout (s), summary in
# $(RUNS)/nightly/summary.{csv,md,html} (pipeline/nightly).
NIGHTLY_DIR  ?= configs
NIGHTLY_JOBS ?= 2
NIGHTLY_STEP_TIMEOUT ?= 3600
# make study-NAME [STUDY_CASES=tc1,tc2,tc3|path/to/case,...] [STUDY_SAMPLES=N]
# [STUDY_SEED=S] [STUDY_JOBS=2] [STUDY_SET='section.key=value; ...']: pipeline/study NAME
# into $(RUNS)/study-NAME/ (STUDY_SET changes the case files first, truth included).
# [STUDY_MESH_SIZES='2 mm,1.5 mm,1 mm']: the runtime study's mesh sizes (default 2/1.5/1/0.75 mm).
STUDY_CASES  ?= tc1
STUDY_JOBS   ?= 2
PIPE_STUDIES := runtime penalty al-tolerance pressure noise c0 c1 c2 thickness cef regions free-edge

.PHONY: nightly report test-slurm $(addprefix study-,$(PIPE_STUDIES)) studies
nightly: pipe-stages
	$(Q)pipeline/nightly $(NIGHTLY_DIR) -j $(NIGHTLY_JOBS) --runs $(RUNS) --bin $(BIN) --build $(BUILD) \
	    --step-timeout $(NIGHTLY_STEP_TIMEOUT)

# make report: every $(RUNS)/*/summary.json into $(RUNS)/report/ (CSV, error vs run time).
report: $(BIN)/finesse-report
	$(Q)$(BIN)/finesse-report $(or $(wildcard $(RUNS)/*/summary.json),$(error make report: no $(RUNS)/*/summary.json yet: run make tc1 (or nightly) first)) -o $(RUNS)/report

$(addprefix study-,$(PIPE_STUDIES)): study-%: pipe-stages
	$(Q)$(PIPE_ENV) pipeline/study $* --cases $(STUDY_CASES) --runs $(RUNS) -j $(STUDY_JOBS) --bin $(BIN) \
	    --build $(BUILD) $(if $(STUDY_SAMPLES),--samples $(STUDY_SAMPLES)) $(if $(STUDY_SEED),--seed $(STUDY_SEED)) \
	    $(if $(STUDY_SET),--set '$(STUDY_SET)') $(if $(STUDY_MESH_SIZES),--mesh-sizes '$(STUDY_MESH_SIZES)')
studies: $(addprefix study-,$(PIPE_STUDIES))

# The Slurm path on a single-node Slurm started on localhost (root; installs slurm-wlm).
test-slurm: pipe-stages
	$(Q)timeout 300 pipeline/slurm/test-local --bin $(BIN) --build $(BUILD)
