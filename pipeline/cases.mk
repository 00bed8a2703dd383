# pipeline/cases.mk: per-case rules for the synthetic test cases (issue 4).
#
#   make tc1-mesh | tc2-mesh | tc3-mesh   runs/tcN/mesh.vtkhdf
#   make meshes                           all three
#
# runs/tcN/case.ini (written last by finesse-synth, after the curves, commissures,
# papillary tips and chordae of the case) depends on configs/tcN.ini and the synth
# binary; runs/tcN/mesh.vtkhdf on case.ini and the loft binary (neither binary with
# PIPE_STAGE_DEPS=no).  Editing a setting
# in configs/tcN.ini therefore redoes exactly the case folder and its mesh; later
# stages (forward, enforce, ...) add their rules on top of these files.
# Included by the top Makefile through pipeline/module.mk.

RUNS ?= runs
TC_CASES := tc1 tc2 tc3

# PIPE_STAGE_DEPS=no drops the stage binaries from the prerequisites: the chain then
# neither rebuilds them nor reruns because they were relinked (tests, Slurm tasks,
# studies that must keep one set of binaries).  Defined here, before the first rule
# that uses it (pipeline/case.mk uses it too).
PIPE_STAGE_DEPS ?= yes
pipe_bin = $(if $(filter no,$(PIPE_STAGE_DEPS)),,$(BIN)/finesse-$(1))

# $(1): case name
define tc_mesh_rules
$(RUNS)/$(1)/case.ini: configs/$(1).ini $(call pipe_bin,synth)
	@mkdir -p $$(@D)
	$$(if $(Q),@echo "  SYNTH   $$(@D)")
	$(Q)$(BIN)/finesse-synth $(1) -c $$< -o $$(@D) -q

$(RUNS)/$(1)/mesh.vtkhdf: $(RUNS)/$(1)/case.ini $(call pipe_bin,loft)
	$$(if $(Q),@echo "  LOFT    $$@")
	$(Q)$(BIN)/finesse-loft -c $$< -o $$@ $(if $(Q),-q)

.PHONY: $(1)-mesh
$(1)-mesh: $(RUNS)/$(1)/mesh.vtkhdf
endef
$(foreach c,$(TC_CASES),$(eval $(call tc_mesh_rules,$(c))))

.PHONY: meshes
meshes: $(foreach c,$(TC_CASES),$(RUNS)/$(c)/mesh.vtkhdf)
