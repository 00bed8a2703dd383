# pipeline/stability.mk: `make stability`, the stability study of finesse-forward and
# finesse-enforce on stiff and extreme TC1-type cases (pipeline/stability; issues 5, 7).
#
#   make stability [STABILITY_JOBS=2] [STABILITY_TIMEOUT=120] [STABILITY_QUICK=1]
#
# Writes $(RUNS)/stability/stability.csv and stability.md (outcome table and counts);
# about 10-20 minutes on 2 cores (STABILITY_QUICK=1: a few runs, seconds).
#
# Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later (see COPYING).

STABILITY_JOBS    ?= 2
STABILITY_TIMEOUT ?= 120

.PHONY: stability
stability: $(STAGE_BINS)
	$(Q)pipeline/stability --bin $(BIN) --out $(RUNS)/stability -j $(STABILITY_JOBS) \
	    --timeout $(STABILITY_TIMEOUT)$(if $(filter-out 0,$(STABILITY_QUICK)), --quick)
