# vlayer -- plain Makefile.
#   make            the core library and both front ends
#   make run        the TUI on presets/default.ini
#   make test       the whole test suite (unit, physics, determinism, fronts);
#                   make test T=test_observe runs one test (or several, T="a b")
#   make check      the fast unit tests only (no TUI or tmux, no long physics)
#   make sanitize   the suite under ASan + UBSan (asserts on: DEBUG=1)
#   make bench      throughput, side by side with LAMMPS when installed
#   make bench-accuracy   run time against error (docs/bench/accuracy.tsv, PNGs)
#   make bench-impact     the oblique-impact benchmark (docs/bench/impact.tsv, PNGs)
#   make stress     the stability stress map (docs/bench/stress.tsv)
#   make replay-check   recordings replayed by gcc, clang, musl and aarch64
#                   builds (docs/replay.md)
#   make sweep SWEEP=FILE JOBS=N   a sweep's tasks with GNU parallel, then its
#                   summary (docs/sweeps.md)
#   make reproduce  the paper claim by claim: every presets/sweeps/repro-*.ini,
#                   docs/reproduction.md (about 2 hours on 2 cores; JOBS=2;
#                   REPRO_QUICK=1: a few minutes, into build/reproduction-quick.md)
#   make install    PREFIX=/usr/local DESTDIR=
# Missing Debian packages are installed first (.ci/install-deps). V=1 for
# full command lines. CFLAGS from the command line are appended to, not replaced.

BUILD   ?= build
PREFIX  ?= /usr/local
CC      ?= cc
OPT     ?= -O3
CFLAGS  ?=
LDFLAGS ?=

PKGS      := gsl ncursesw inih
PC_CFLAGS  = $(shell pkg-config --cflags $(PKGS) 2>/dev/null)
PC_LIBS    = $(shell pkg-config --libs gsl inih 2>/dev/null)
CURSES_LIBS = $(shell pkg-config --libs ncursesw 2>/dev/null)
CMOCKA_LIBS = $(shell pkg-config --libs cmocka 2>/dev/null)

# Determinism: no contraction into FMA, never -ffast-math.
VL_CFLAGS := -std=gnu11 $(OPT) -g -fopenmp -Wall -Wextra -Wshadow -Wno-unused-parameter \
             -ffp-contract=off -fno-fast-math -Icore -MMD -MP $(PC_CFLAGS) $(CFLAGS)
VL_LIBS    = $(PC_LIBS) -lm
# What the core reports as its build flags (manifest.json, --version): the
# ones that decide its arithmetic.
VL_CODEGEN := -std=gnu11 $(OPT) -fopenmp -ffp-contract=off -fno-fast-math $(CFLAGS)

# Internal invariants of the core are assert()s: kept in debug builds
# (DEBUG=1, best in a BUILD of its own; make sanitize and the -O0 golden build
# of make test are such builds), compiled out of core/ otherwise (-DNDEBUG).
# Tests and fronts are never built with NDEBUG.
DEBUG ?= 0
ifeq ($(DEBUG),0)
$(BUILD)/core/%.o: VL_CFLAGS += -DNDEBUG
endif

ifeq ($(V),1)
Q :=
else
Q := @
endif

CORE_SRC  := $(wildcard core/*.c)
CORE_OBJ  := $(CORE_SRC:%.c=$(BUILD)/%.o)
LIB       := $(BUILD)/libvlayer.a
TUI_SRC   := $(wildcard tui/*.c)
HL_SRC    := $(wildcard headless/*.c)
FRONT_OBJ := $(patsubst %.c,$(BUILD)/%.o,$(wildcard front/*.c))
TEST_SRC  := $(wildcard tests/test_*.c)
TEST_BIN  := $(TEST_SRC:tests/%.c=$(BUILD)/tests/%)
BENCH_SRC := $(wildcard bench/*.c)
BENCH_BIN := $(BENCH_SRC:bench/%.c=$(BUILD)/bench/%)
FRONTS    := $(if $(TUI_SRC),$(BUILD)/vlayer) $(if $(HL_SRC),$(BUILD)/vlayer-headless)

.PHONY: all deps lib run test check sanitize validate bench bench-accuracy bench-impact stress figures fuzz sweep reproduce install clean replay-check

all: deps
	$(Q)$(MAKE) --no-print-directory lib $(FRONTS)

deps:
	$(Q)sh .ci/install-deps $(DEPS_EXTRA)

lib: $(LIB)

$(BUILD)/%.o: %.c
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  CC      $<")
	$(Q)$(CC) $(VL_CFLAGS) -c $< -o $@

$(BUILD)/core/world.o: VL_CFLAGS += -DVL_BUILD_FLAGS='"$(strip $(subst ",,$(subst ',,$(VL_CODEGEN))))"'

$(LIB): $(CORE_OBJ)
	@$(if $(Q),echo "  AR      $@")
	$(Q)rm -f $@ && ar rcs $@ $^

# front/: what both fronts share (preset lookup, scene set-up, the XYZ frame);
# the installed data directory is compiled in, so an installed binary finds
# its presets from any directory. prefix.txt changes only with PREFIX.
$(BUILD)/front/files.o: VL_CFLAGS += -DVL_DATADIR='"$(PREFIX)/share/vlayer"'
$(BUILD)/front/files.o: $(BUILD)/front/prefix.txt
$(BUILD)/front/prefix.txt: FORCE
	@mkdir -p $(dir $@)
	@echo '$(PREFIX)' | cmp -s - $@ || echo '$(PREFIX)' >$@
FORCE:

$(BUILD)/vlayer: $(TUI_SRC:%.c=$(BUILD)/%.o) $(FRONT_OBJ) $(LIB)
	@$(if $(Q),echo "  LD      $@")
	$(Q)$(CC) $(VL_CFLAGS) $^ -o $@ $(LDFLAGS) $(CURSES_LIBS) $(VL_LIBS)

$(BUILD)/vlayer-headless: $(HL_SRC:%.c=$(BUILD)/%.o) $(FRONT_OBJ) $(LIB)
	@$(if $(Q),echo "  LD      $@")
	$(Q)$(CC) $(VL_CFLAGS) $^ -o $@ $(LDFLAGS) $(VL_LIBS)

$(BUILD)/tests/%: tests/%.c $(LIB)
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  TEST    $@")
	$(Q)$(CC) $(VL_CFLAGS) -Itests $< $(LIB) -o $@ $(LDFLAGS) $(CMOCKA_LIBS) $(VL_LIBS) -ldl

# The usage example of core/vlayer.h's opening comment, cut out of it (the
# lines from "Use" to the comment's end, without their " *     "), so the
# header's example and the test that compiles and runs it cannot drift apart.
$(BUILD)/tests/vlayer_example.inc: core/vlayer.h
	@mkdir -p $(dir $@)
	$(Q)sed -n '/^ \* Use (/,/^ \*\/$$/s/^ \*     //p' $< >$@ && grep -q vl_world_init $@ || \
	  { rm -f $@; echo "$<: no usage example found" >&2; exit 1; }
# ... and the version and layout its recording example shows.
$(BUILD)/tests/vlayer_example.h: core/vlayer.h
	@mkdir -p $(dir $@)
	$(Q)sed -n -e 's/^ \*     layout \([0-9]*\) .*/#define EXAMPLE_LAYOUT \1u/p' \
	  -e 's/^ \*     version \([^ ]*\) .*/#define EXAMPLE_VERSION "\1"/p' $< >$@
$(BUILD)/tests/test_header: $(BUILD)/tests/vlayer_example.inc $(BUILD)/tests/vlayer_example.h
$(BUILD)/tests/test_header: VL_CFLAGS += -I$(BUILD)/tests

$(BUILD)/bench/%: bench/%.c $(LIB)
	@mkdir -p $(dir $@)
	$(Q)$(CC) $(VL_CFLAGS) $< $(LIB) -o $@ $(LDFLAGS) $(VL_LIBS)

run: all
	$(BUILD)/vlayer presets/default.ini

# Replay across builds (docs/replay.md). vlayer-replay is the core without
# preset.c (libinih), fit.c and plateau.c (GSL) and a driver that builds its scenes in C,
# so it needs libc alone; --gc-sections drops the two readers' callers it
# never calls (vl_record_open, vl_obs_get_depletion). No OpenMP: one thread.
# vlayer-record, of the whole core, writes the recordings it replays.
REPLAY_SRC   := $(filter-out core/preset.c core/fit.c core/plateau.c,$(CORE_SRC)) tests/replay/replay.c
REPLAY_LABEL ?= $(CC) $(OPT)
REPLAY_FLAGS  = -std=gnu11 $(OPT) -ffp-contract=off -fno-fast-math -ffunction-sections \
                -fdata-sections -Wall -Wextra -Wno-unused-parameter -Wno-unknown-pragmas -Icore \
                -Wno-unused-variable \
                $(CFLAGS)

$(BUILD)/vlayer-replay: $(REPLAY_SRC) $(wildcard core/*.h) tests/replay/scenes.h
	@mkdir -p $(dir $@)
	@$(if $(Q),echo "  LD      $@")
	$(Q)$(CC) $(REPLAY_FLAGS) -DVL_REPLAY_BUILD='"$(REPLAY_LABEL)"' $(REPLAY_SRC) -o $@ \
	  -Wl,--gc-sections $(LDFLAGS) -lm

$(BUILD)/vlayer-record: tests/replay/record.c tests/replay/scenes.h $(LIB)
	@$(if $(Q),echo "  LD      $@")
	$(Q)$(CC) $(VL_CFLAGS) $< $(LIB) -o $@ $(LDFLAGS) $(VL_LIBS)

# Records with vlayer-record, replays with vlayer-replay built by gcc -O0,
# -O2, -O3, clang -O2, musl-gcc and gcc for aarch64 (run under qemu-user),
# and with vlayer-headless --replay; prints the matrix.
replay-check: deps
	$(Q)sh .ci/install-deps clang musl aarch64
	$(Q)$(MAKE) --no-print-directory lib $(BUILD)/vlayer-headless $(BUILD)/vlayer-record
	$(Q)BUILD=$(BUILD) MAKE="$(MAKE)" sh tests/replay/check.sh

# The golden-hash test is also built at -O0 and -O2: the hash must not depend
# on the optimisation level (the default is -O3). T= names the tests to run
# (a cmocka binary or a tests/*_test.sh, with or without .sh); everything is
# still built, so a named shell test finds the fronts.
T ?=
test: deps
	$(Q)sh .ci/install-deps tmux python3 python3-ase cc-clang parallel slurm
	$(Q)$(MAKE) --no-print-directory lib $(FRONTS) $(TEST_BIN)
	$(Q)$(MAKE) --no-print-directory BUILD=$(BUILD)/O0 OPT=-O0 DEBUG=1 $(BUILD)/O0/tests/test_determinism
	$(Q)$(MAKE) --no-print-directory BUILD=$(BUILD)/O2 OPT=-O2 $(BUILD)/O2/tests/test_determinism
	$(Q)BUILD=$(BUILD) T="$(T)" sh tests/run.sh

# The fast unit tests, for the edit-build-test loop: every cmocka test but the
# long physics ones (no front end, tmux or python; about 8 s in all on a
# loaded 2-core host). make test runs everything.
SLOW_TESTS  := test_equilibrium test_determinism
CHECK_TESTS ?= $(filter-out $(SLOW_TESTS),$(TEST_SRC:tests/%.c=%))
check: deps
	$(Q)$(MAKE) --no-print-directory lib $(CHECK_TESTS:%=$(BUILD)/tests/%)
	$(Q)BUILD=$(BUILD) T="$(CHECK_TESTS)" sh tests/run.sh

# Longer physics validation (equilibrium depletion fit to 20 %, tracer drift),
# then the error bars against the scatter of 12 independent seeds
# (tests/validate_seeds.sh, 12 runs of 661 s): 1.5-3 hours on two cores,
# resumable (run it again to continue).
validate: deps
	$(Q)sh .ci/install-deps python3
	$(Q)$(MAKE) --no-print-directory lib $(FRONTS) $(BUILD)/tests/test_equilibrium
	$(Q)VL_VALIDATE=1 $(BUILD)/tests/test_equilibrium 2>&1
	$(Q)BUILD=$(BUILD) sh tests/validate_seeds.sh

sanitize: deps
	$(Q)$(MAKE) --no-print-directory BUILD=$(BUILD)/san OPT="-O1" DEBUG=1 \
	  CFLAGS="-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined" \
	  LDFLAGS="-fsanitize=address,undefined" \
	  $(BUILD)/san/libvlayer.a $(TEST_SRC:tests/%.c=$(BUILD)/san/tests/%) \
	  $(FRONTS:$(BUILD)/%=$(BUILD)/san/%)
	$(Q)BUILD=$(BUILD)/san VL_SANITIZE=1 sh tests/run.sh

bench: all $(BENCH_BIN)
	$(Q)sh .ci/install-deps lammps python3
	$(Q)BUILD=$(BUILD) sh bench/run.sh

bench-accuracy: deps
	$(Q)sh .ci/install-deps gnuplot
	$(Q)$(MAKE) --no-print-directory lib $(BUILD)/bench/bench_accuracy
	$(Q)BUILD=$(BUILD) sh bench/accuracy.sh

# Both tangential models against Chung & Ooi's oblique-impact test (docs/impact.md).
bench-impact: deps
	$(Q)sh .ci/install-deps gnuplot
	$(Q)$(MAKE) --no-print-directory lib $(BUILD)/bench/bench_impact
	$(Q)$(BUILD)/bench/bench_impact >docs/bench/impact.tsv.tmp && mv docs/bench/impact.tsv.tmp docs/bench/impact.tsv
	$(Q)cd docs/bench && gnuplot impact.gp
	@echo "# table docs/bench/impact.tsv, plots docs/bench/impact-*.png"

stress: deps
	$(Q)$(MAKE) --no-print-directory lib $(BUILD)/bench/bench_stress
	$(Q)BUILD=$(BUILD) sh bench/stress.sh

# The tasks of the sweep file SWEEP on JOBS cores with GNU parallel (joblog and
# task logs in $(BUILD)/sweep-NAME/, appended to). Every task goes to the sweep
# tool on a re-run: a finished one exits at once, an interrupted one continues
# from its checkpoint, and so does one whose sweep file gained duration
# (parallel's own --resume would skip it: its command line is the same).
# Then the summary.
JOBS ?= 2
SWEEP_LOG = $(BUILD)/sweep-$(basename $(notdir $(SWEEP)))
sweep: all
	$(Q)sh .ci/install-deps parallel
	$(Q)test -n "$(SWEEP)" || { echo "usage: make sweep SWEEP=presets/sweeps/FILE.ini [JOBS=N]" >&2; exit 2; }
	$(Q)mkdir -p $(SWEEP_LOG)
	$(Q)$(BUILD)/vlayer-headless --sweep $(SWEEP) --list | cut -f1 | \
	  parallel --will-cite --joblog +$(SWEEP_LOG)/joblog -j $(JOBS) \
	  $(BUILD)/vlayer-headless --sweep $(SWEEP) --task {} --checkpoint-every 300 --quiet \
	  '>>' $(SWEEP_LOG)/task-{}.log
	$(Q)$(BUILD)/vlayer-headless --sweep $(SWEEP) --aggregate

# The paper reproduced: every repro-*.ini sweep (JOBS at a time, resumable),
# the analysis, the plots and docs/reproduction.md (bench/reproduce.sh).
reproduce: all
	$(Q)sh .ci/install-deps parallel gnuplot python3
	$(Q)BUILD=$(BUILD) JOBS=$(JOBS) sh bench/reproduce.sh

# libFuzzer (clang, ASan + UBSan) on the preset and recording readers and the
# checkpoint reader, FUZZ_RUNS executions each: tests/fuzz/README.md.
FUZZ_RUNS ?= 1000000
fuzz: deps
	$(Q)sh .ci/install-deps clang
	$(Q)BUILD=$(BUILD) FUZZ_RUNS=$(FUZZ_RUNS) sh tests/fuzz/run.sh

# Shortened figure runs rendered with gnuplot into docs/figures/ (README.md
# gives the run lengths).
figures: all
	$(Q)sh .ci/install-deps gnuplot python3
	$(Q)BUILD=$(BUILD) sh docs/figures/render.sh

install: all
	install -d $(DESTDIR)$(PREFIX)/bin $(DESTDIR)$(PREFIX)/lib $(DESTDIR)$(PREFIX)/include \
	  $(DESTDIR)$(PREFIX)/share/vlayer/presets $(DESTDIR)$(PREFIX)/share/vlayer/presets/sweeps
	$(if $(FRONTS),install -m 755 $(FRONTS) $(DESTDIR)$(PREFIX)/bin)
	install -m 644 $(LIB) $(DESTDIR)$(PREFIX)/lib
	install -m 644 core/vlayer.h $(DESTDIR)$(PREFIX)/include
	install -m 644 presets/*.ini $(DESTDIR)$(PREFIX)/share/vlayer/presets
	install -m 644 presets/sweeps/*.ini $(DESTDIR)$(PREFIX)/share/vlayer/presets/sweeps

clean:
	rm -rf $(BUILD)

-include $(shell find $(BUILD) -name '*.d' 2>/dev/null)
