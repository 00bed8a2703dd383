# pipeline/: per-case rules, demo, benchmarks and studies.

# The README's main command: set up, build, run the default case.
demo: deps
	$(Q)$(MAKE) --no-print-directory all
	$(Q)pipeline/demo

bench: all
	$(Q)pipeline/bench

verify: all
	$(Q)$(TEST_ENV) FINESSE_VERIFY=1 tests/run $(TEST_BINS)

# Per-case rules (runs/<case>/...), owned by the meshing and pipeline work.
-include pipeline/cases.mk
-include pipeline/case.mk
-include pipeline/stability.mk
