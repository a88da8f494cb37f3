# aerodaq - one hand-written Makefile (redis habit): object lists per
# program, -MMD dependency files, quiet unless V=1, a flag change forces a
# rebuild, warnings as errors, a sanitizer build with SANITIZE=1.
#
#   make                 build build/aerodaq
#   make check           every test (unit, CLI, device); ends "N passed, N failed, N skipped"
#   make SANITIZE=1 check   the same under ASan + UBSan (in build-san/)
#   make demo            simulated static fire -> analysis -> .eng -> plot
#   make bench           benchmarks (figures go to docs/benchmarks.md by hand)
#   make thrustcurve-db  fetch ThrustCurve.org's motors with npm (optional data)
#   make check-comedi    the comedi backend against the kernel's comedi_test, under qemu
#   make fuzz            libFuzzer on every file parser (FUZZ_SECONDS each)
#   make bench-comedi    its throughput under qemu vs a bare read loop (minutes)
#   make install PREFIX=/usr/local DESTDIR=

PKGS := comedilib fftw3 sqlite3 gsl libcjson inih nettle expat
PREFIX ?= /usr/local
DESTDIR ?=

ifeq ($(SANITIZE),1)
BUILD ?= build-san
SANFLAGS := -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined
OPT := -O1
else
BUILD ?= build
SANFLAGS :=
OPT := -O2
endif

# The project installs its own dependencies (scripts/deps.sh): run it
# when pkg-config cannot find a library. Skipped for clean/help.
ifeq ($(filter clean distclean help,$(MAKECMDGOALS)),)
ifneq ($(shell pkg-config --exists $(PKGS) 2>/dev/null && echo ok),ok)
$(info aerodaq: build dependencies missing; running scripts/deps.sh build)
DEPS_RC := $(shell scripts/deps.sh build >&2; echo $$?)
ifneq ($(DEPS_RC),0)
$(error scripts/deps.sh could not install the build dependencies (see above))
endif
endif
endif

CC ?= cc
WARN := -Wall -Wextra -Werror -Wshadow -Wstrict-prototypes -Wmissing-prototypes \
	-Wformat=2 -Wno-format-nonliteral -Wundef -Wvla
CPPFLAGS_ALL := -I. -D_GNU_SOURCE $(shell pkg-config --cflags $(PKGS) 2>/dev/null)
CFLAGS_ALL := -std=c11 $(OPT) -g $(WARN) $(SANFLAGS) $(CFLAGS)
LDFLAGS_ALL := $(SANFLAGS) $(LDFLAGS)
LIBS := $(shell pkg-config --libs $(PKGS) 2>/dev/null) -lm -lpthread

ifneq ($(V),1)
Q := @
quiet = @printf '  %-6s %s\n' $(1) $(2);
else
Q :=
quiet =
endif

# The layers (docs/architecture.md): the library is everything below the
# commands; the commands (analysis/cmd/) are linked into the program only.
LIB_SRCS := $(wildcard common/*.c common/format/*.c daq/*.c analysis/*.c analysis/db/*.c)
LIB_OBJS := $(LIB_SRCS:%.c=$(BUILD)/%.o)
CMD_SRCS := $(wildcard analysis/cmd/*.c)
CMD_OBJS := $(CMD_SRCS:%.c=$(BUILD)/%.o)
UNIT_SRCS := $(wildcard tests/unit/test_*.c)
UNIT_BINS := $(UNIT_SRCS:tests/unit/%.c=$(BUILD)/tests/%)
CLI_TESTS := $(wildcard tests/cli/test_*.sh)
BENCH_SRCS := $(wildcard tests/bench/bench_*.c)
BENCH_BINS := $(BENCH_SRCS:tests/bench/%.c=$(BUILD)/bench/%)
# Helpers the bench scripts run (not benchmarks themselves): linescan is
# the read + find-line-ends ceiling of bench_peers.sh.
BENCH_TOOLS := $(BUILD)/bench/linescan
# bench_comedi.sh boots a VM for minutes: only `make bench-comedi` runs it.
BENCH_SCRIPTS := $(filter-out tests/bench/bench_comedi.sh,$(wildcard tests/bench/bench_*.sh))

all: $(BUILD)/aerodaq

# Every flag that changes code goes into this file; a change rebuilds all.
$(BUILD)/.flags: FORCE
	@mkdir -p $(BUILD)
	@echo '$(CC) $(CPPFLAGS_ALL) $(CFLAGS_ALL) $(LDFLAGS_ALL) $(LIBS)' | cmp -s - $@ || \
		echo '$(CC) $(CPPFLAGS_ALL) $(CFLAGS_ALL) $(LDFLAGS_ALL) $(LIBS)' > $@

$(BUILD)/%.o: %.c $(BUILD)/.flags
	@mkdir -p $(dir $@)
	$(call quiet,CC,$<)$(CC) $(CPPFLAGS_ALL) $(CFLAGS_ALL) -MMD -MP -c -o $@ $<

$(BUILD)/libaerodaq.a: $(LIB_OBJS)
	$(call quiet,AR,$@)rm -f $@ && ar rcs $@ $^

# The program: every command object (each registers itself) over the library.
$(BUILD)/aerodaq: $(CMD_OBJS) $(BUILD)/libaerodaq.a
	$(call quiet,LINK,$@)$(CC) $(LDFLAGS_ALL) -o $@ $(CMD_OBJS) $(BUILD)/libaerodaq.a $(LIBS)

$(BUILD)/tests/%: $(BUILD)/tests/unit/%.o $(BUILD)/tests/test_main.o $(BUILD)/libaerodaq.a
	$(call quiet,LINK,$@)$(CC) $(LDFLAGS_ALL) -o $@ $< $(BUILD)/tests/test_main.o $(BUILD)/libaerodaq.a $(LIBS)

$(BUILD)/bench/%: $(BUILD)/tests/bench/%.o $(BUILD)/libaerodaq.a
	@mkdir -p $(dir $@)
	$(call quiet,LINK,$@)$(CC) $(LDFLAGS_ALL) -o $@ $< $(BUILD)/libaerodaq.a $(LIBS)

export AERODAQ_SRCDIR := $(CURDIR)
export AERODAQ := $(CURDIR)/$(BUILD)/aerodaq
export AERODAQ_SANITIZE := $(SANITIZE)

# Runtime packages (gnuplot) are installed, like the build ones, by the
# project's own script; it does nothing when they are present.
deps-runtime:
	@scripts/deps.sh runtime test

check: $(BUILD)/aerodaq $(UNIT_BINS) | deps-runtime thrustcurve-db
	@tests/run $(UNIT_BINS) $(CLI_TESTS)

# Every benchmark runs even when an earlier one misses its budget (a busy
# machine); the status says which did.
bench: $(BUILD)/aerodaq $(BENCH_BINS) $(BENCH_TOOLS) | deps-runtime deps-bench thrustcurve-db
	@failed=""; for b in $(BENCH_BINS) $(BENCH_SCRIPTS); do \
		case $$b in *.sh) bash $$b ;; *) $$b ;; esac || failed="$$failed $$(basename $$b)"; done; \
	if [ -n "$$failed" ]; then echo "make bench: a budget missed or a failure in:$$failed"; exit 1; fi

thrustcurve-db:
	@scripts/deps.sh npm

# The peers of bench_peers.sh (pandas, scipy); without them it skips the
# peer comparisons and says so.
deps-bench:
	@scripts/deps.sh bench || echo "make bench: scripts/deps.sh bench failed: the peer comparisons will be skipped"

$(BUILD)/bench/linescan: $(BUILD)/tests/bench/linescan.o
	@mkdir -p $(dir $@)
	$(call quiet,LINK,$@)$(CC) $(LDFLAGS_ALL) -o $@ $<

demo: $(BUILD)/aerodaq | deps-runtime
	@scripts/demo.sh

check-comedi: $(BUILD)/aerodaq $(BUILD)/tests/test_device
	@scripts/check-comedi.sh

# The fuzz tier: a libFuzzer target per file parser (tests/fuzz/), built
# with clang, ASan and UBSan in build-fuzz/, each run FUZZ_SECONDS on a
# seed corpus of the good and corrupt fixtures. Not part of `make check`.
FUZZ_SECONDS ?= 30
FUZZ_CC ?= clang
FUZZ_DIR := build-fuzz
FUZZ_FLAGS := -g -O1 -fsanitize=address,undefined -fno-sanitize-recover=undefined
FUZZ_SRCS := $(wildcard tests/fuzz/fuzz_*.c)
FUZZ_BINS := $(FUZZ_SRCS:tests/fuzz/%.c=$(FUZZ_DIR)/%)
FUZZ_LIB_OBJS := $(LIB_SRCS:%.c=$(FUZZ_DIR)/%.o)

$(FUZZ_DIR)/%.o: %.c
	@mkdir -p $(dir $@)
	$(call quiet,CC,$<)$(FUZZ_CC) $(CPPFLAGS_ALL) -std=c11 $(FUZZ_FLAGS) -fsanitize=fuzzer-no-link -MMD -MP -c -o $@ $<

$(FUZZ_DIR)/fuzz_%: $(FUZZ_DIR)/tests/fuzz/fuzz_%.o $(FUZZ_LIB_OBJS)
	$(call quiet,LINK,$@)$(FUZZ_CC) $(FUZZ_FLAGS) -fsanitize=fuzzer -o $@ $^ $(LIBS)

fuzz: $(FUZZ_BINS)
	@for f in $(FUZZ_BINS); do \
		name=$${f##*/fuzz_}; corpus=$(FUZZ_DIR)/corpus-$$name; mkdir -p $$corpus; \
		case $$name in \
		table) seeds="fixtures/runs fixtures/foreign fixtures/corrupt/runfile fixtures/corrupt/csv" ;; \
		rig) seeds="rigs fixtures/corrupt/rig" ;; \
		eng) seeds="fixtures/motors fixtures/corrupt/eng" ;; \
		rse) seeds="fixtures/rse fixtures/corrupt/rse" ;; \
		db_json|db_ini) seeds="fixtures/db fixtures/corrupt/db" ;; \
		*) seeds= ;; esac; \
		for d in $$seeds; do [ -d $$d ] && find $$d -type f -size -64k -exec cp {} $$corpus/ \; ; done; \
		echo "== fuzz $$name ($(FUZZ_SECONDS) s)"; \
		$$f -max_total_time=$(FUZZ_SECONDS) -max_len=65536 -timeout=10 $$corpus 2>&1 | tail -3 || exit 1; \
	done
bench-comedi: $(BUILD)/aerodaq $(BUILD)/tests/test_device
	@bash tests/bench/bench_comedi.sh

install: $(BUILD)/aerodaq
	install -d $(DESTDIR)$(PREFIX)/bin $(DESTDIR)$(PREFIX)/share/man/man1 \
		$(DESTDIR)$(PREFIX)/share/aerodaq/rigs $(DESTDIR)$(PREFIX)/share/aerodaq/fixtures/motors \
		$(DESTDIR)$(PREFIX)/share/aerodaq/fixtures/db
	install -m 755 $(BUILD)/aerodaq $(DESTDIR)$(PREFIX)/bin/aerodaq
	install -m 644 $(wildcard docs/man/*.1) $(DESTDIR)$(PREFIX)/share/man/man1/
	install -m 644 $(wildcard rigs/*.rig) $(DESTDIR)$(PREFIX)/share/aerodaq/rigs/
	install -m 644 $(wildcard fixtures/motors/*.eng) $(DESTDIR)$(PREFIX)/share/aerodaq/fixtures/motors/
	install -m 644 fixtures/db/seed000.ini $(DESTDIR)$(PREFIX)/share/aerodaq/fixtures/db/

uninstall:
	rm -f $(DESTDIR)$(PREFIX)/bin/aerodaq
	rm -f $(patsubst docs/man/%,$(DESTDIR)$(PREFIX)/share/man/man1/%,$(wildcard docs/man/*.1))
	rm -rf $(DESTDIR)$(PREFIX)/share/aerodaq

clean:
	rm -rf build build-san build-fuzz

help:
	@sed -n '1,15p' Makefile

FORCE:
.PHONY: fuzz deps-runtime deps-bench all check bench thrustcurve-db demo check-comedi install uninstall clean help FORCE
.SECONDARY:

-include $(shell find $(BUILD) -name '*.d' 2>/dev/null)
