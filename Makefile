# Finesse: top Makefile.
#
# Builds the core library and every stage into bin/ (finesse-<stage>) and the
# tests into $(BUILD)/tests/.  Each folder lists its stages in <folder>/module.mk;
# every other .c file of the folder goes into that folder's library.
#
#   make            build everything
#   make test       install dependencies, build, run the test suite (README)
#   make demo       install dependencies, build, run the default case (README)
#   make asan       the same tests under AddressSanitizer + UBSan
#   make V=1        show the full commands
#
# Copyright (C) 2026 the Finesse authors. GPL-3.0-or-later (see COPYING).

.DELETE_ON_ERROR:
.SUFFIXES:
.SECONDARY:
.DEFAULT_GOAL := all

BUILD ?= build
BIN   ?= bin
CC    ?= cc
ifeq ($(origin CC),default)
CC := gcc
endif

ifeq ($(V),1)
Q :=
else
Q := @
endif

# Warnings spelled out; the code base is kept clean under these.
WARNINGS := -Wall -Wextra -Wshadow -Wstrict-prototypes -Wmissing-prototypes \
            -Wpointer-arith -Wformat=2 -Wundef -Wvla -Wnull-dereference \
            -Wdouble-promotion -Wno-unused-parameter

OPT      ?= -O3 -g
SANITIZE ?=
CPPFLAGS += -D_POSIX_C_SOURCE=200809L -D_DEFAULT_SOURCE -Icore -Imeshing -Isolver -Imetrics -Irender \
            -I/usr/include/suitesparse \
            $(shell pkg-config --cflags hdf5 gsl libpng freetype2 jansson inih zlib 2>/dev/null)
CFLAGS   += -std=c11 $(OPT) $(WARNINGS) -fopenmp $(SANITIZE) -MMD -MP
LDFLAGS  += -fopenmp $(SANITIZE)
# SuiteSparse 5.12 in Debian 12 has no pkg-config file.  OSMesa: -lOSMesa only
# (with -lGL before it every GL string is NULL and nothing renders).
LDLIBS   += $(shell pkg-config --libs hdf5 gsl libpng freetype2 jansson inih zlib 2>/dev/null) \
            -lcholmod -lumfpack -lamd -lcolamd -lsuitesparseconfig -lopenblas -lOSMesa -lm

# Folders in link order: a stage links its own folder's library, then core.
FOLDERS := meshing solver metrics render core
STAGES  :=

include core/module.mk meshing/module.mk solver/module.mk metrics/module.mk render/module.mk

# --- per-folder libraries ---------------------------------------------------
# $(1) folder, $(2) stage names of that folder
define folder_rules
$(1)_MAINS := $$(addprefix $(1)/,$$(addsuffix .c,$(2)))
$(1)_SRC   := $$(filter-out $$($(1)_MAINS),$$(wildcard $(1)/*.c))
$(1)_OBJ   := $$(patsubst %.c,$(BUILD)/%.o,$$($(1)_SRC))
$(1)_LIB   := $(BUILD)/lib$(1).a
$$($(1)_LIB): $$($(1)_OBJ)
	@mkdir -p $$(@D)
	$$(if $(Q),@echo "  AR      $$@")
	$(Q)rm -f $$@ && ar rcs $$@ $$^
ALL_OBJ += $$($(1)_OBJ)
endef
$(foreach f,$(FOLDERS),$(eval $(call folder_rules,$(f),$($(f)_STAGES))))

ALL_LIBS := $(foreach f,$(FOLDERS),$($(f)_LIB))

# --- stages -----------------------------------------------------------------
# $(1) folder, $(2) stage
define stage_rules
$(BIN)/finesse-$(2): $(BUILD)/$(1)/$(2).o $$($(1)_LIB) $(core_LIB)
	@mkdir -p $$(@D)
	$$(if $(Q),@echo "  LINK    $$@")
	$(Q)$(CC) $(LDFLAGS) -o $$@ $$^ $(LDLIBS)
STAGE_BINS += $(BIN)/finesse-$(2)
ALL_OBJ += $(BUILD)/$(1)/$(2).o
endef
$(foreach f,$(FOLDERS),$(foreach s,$($(f)_STAGES),$(eval $(call stage_rules,$(f),$(s)))))

$(BUILD)/%.o: %.c
	@mkdir -p $(@D)
	$(if $(Q),@echo "  CC      $<")
	$(Q)$(CC) $(CPPFLAGS) $(CFLAGS) -c -o $@ $<

# --- tests ------------------------------------------------------------------
TEST_SRC  := $(wildcard tests/*/test_*.c)
TEST_BINS := $(patsubst tests/%.c,$(BUILD)/tests/%,$(TEST_SRC))
TEST_SUPPORT_OBJ := $(BUILD)/tests/test_support.o

$(BUILD)/tests/test_support.o: tests/test_support.c
	@mkdir -p $(@D)
	$(if $(Q),@echo "  CC      $<")
	$(Q)$(CC) $(CPPFLAGS) -Itests $(CFLAGS) -c -o $@ $<

$(BUILD)/tests/%.o: tests/%.c
	@mkdir -p $(@D)
	$(if $(Q),@echo "  CC      $<")
	$(Q)$(CC) $(CPPFLAGS) -Itests $(CFLAGS) -c -o $@ $<

$(BUILD)/tests/%: $(BUILD)/tests/%.o $(TEST_SUPPORT_OBJ) $(ALL_LIBS)
	$(if $(Q),@echo "  LINK    $@")
	$(Q)$(CC) $(LDFLAGS) -o $@ $< $(TEST_SUPPORT_OBJ) $(ALL_LIBS) $(LDLIBS)

ALL_OBJ += $(patsubst tests/%.c,$(BUILD)/tests/%.o,$(TEST_SRC)) $(TEST_SUPPORT_OBJ)

# --- top-level targets --------------------------------------------------------
.PHONY: all deps test test-only asan clean demo bench verify stability

all: $(STAGE_BINS) $(TEST_BINS)

deps:
	$(Q)pipeline/install-deps
	$(Q)pipeline/install-deps --test

# The README's test command: set up, build, run every test.
test: deps
	$(Q)$(MAKE) --no-print-directory all
	$(Q)$(MAKE) --no-print-directory test-only

# OpenBLAS runs single-threaded under our OpenMP loops; the rendering tests pin llvmpipe.
TEST_ENV = OPENBLAS_NUM_THREADS=1 GALLIUM_DRIVER=llvmpipe FINESSE_BIN=$(abspath $(BIN)) FINESSE_BUILD=$(abspath $(BUILD))

test-only: $(STAGE_BINS) $(TEST_BINS)
	$(Q)$(TEST_ENV) $(TEST_ENV_EXTRA) tests/run $(TEST_BINS)

# Same tests under ASan + UBSan, built apart so that the normal build stays.
asan: deps
	$(Q)$(MAKE) --no-print-directory BUILD=build-asan BIN=build-asan/bin OPT="-O1 -g -fno-omit-frame-pointer" \
	    SANITIZE="-fsanitize=address,undefined -fno-sanitize-recover=all" \
	    TEST_ENV_EXTRA="ASAN_OPTIONS=detect_leaks=1 LSAN_OPTIONS=suppressions=$(abspath tests/lsan.supp)" test-only

clean:
	rm -rf $(BUILD) build-asan $(BIN)

include pipeline/module.mk

-include $(ALL_OBJ:.o=.d)
