# cvr — build, test, sanitize, bench, demo, install.  See README.md ("Build targets").
#   make                 build/libcvr.a, build/libcvr.so, build/cvr, build/cvr.1 (man page)
#   make test            install missing packages, build and run every cmocka test (tests/test_*.c)
#   make sanitize        the whole test suite under ASan + UBSan (in build-sanitize/)
#   make tsan            the whole test suite under ThreadSanitizer (in build-tsan/; TEST_SET=threaded:
#                        the tests marked TU_STARTS_THREADS, as CI runs it)
#   make check-all       the whole matrix: every build x every test, fuzz smoke, determinism
#   make bench           benchmarks (tools/bench/*.c)
#   make bench-scale     time and memory per cell up to 8 M cells (issue 16; minutes)
#   make bench-explore   `cvr explore`'s latencies on the blunt fin against issue 30's goals (~30 s)
#   make demo            install missing packages, build, render a real grid to out/*.png
#   make test-browser    `cvr explore` in headless Chromium (installs chromium, chromium-driver,
#                        python3-selenium; tests/browser/test_explore.py; not part of make test)
#   make deps            install missing Debian packages
#   make install         PREFIX (/usr/local), DESTDIR; make uninstall removes the same files
# Variables: CC (gcc, clang), OPT (default -O2), BUILD (default build), THREADS.
#
# D1: nothing here runs pkg-config while the Makefile is parsed. The flags below are "lazy":
# each is computed by its first use inside a recipe and kept (the $(eval ...) idiom), and every
# compile waits (order-only) for deps-ready, which installs the packages first for the goals that
# promise to (demo, test, bench, ...) and otherwise checks for them and names what is missing.
# So `make demo` or `make test` works as the very first command on a fresh Debian machine.

CC     ?= cc
CXX    ?= c++
OPT    ?= -O2
BUILD  ?= build
DEB_PKGS := libpng-dev libopenexr-dev libcmocka-dev libexpat1-dev zlib1g-dev libcjson-dev liblz4-dev liblzma-dev pkg-config clang
# The Python package's test suite (python/tests, run by `make test`) needs numpy and pytest: Debian's,
# installed by `make test` (and `make deps`), not by `make demo` or the library's build.
PY_PKGS  := python3 python3-numpy python3-pytest
# The command-line tool's own packages (never the library's: libcvr does not link them):
# libmicrohttpd serves `cvr explore`'s page (tools/cvr/cmd_explore.c, issue 30).
CLI_PKGS := libmicrohttpd-dev
# `make test-browser` (tests/browser): headless Chromium driven by Debian's selenium.
BROWSER_PKGS := chromium chromium-driver python3-selenium

# ---- version (read from the public header, no tools needed; a comment may follow the number) ----
version_part = $(shell sed -n 's/^\#define CVR_VERSION_$1  *\([0-9][0-9]*\)\($$\|[^0-9].*\)/\1/p' include/cvr/version.h)
VER_MAJOR := $(call version_part,MAJOR)
VER_MINOR := $(call version_part,MINOR)
VER_PATCH := $(call version_part,PATCH)
VERSION   := $(VER_MAJOR).$(VER_MINOR).$(VER_PATCH)
SONAME    := libcvr.so.$(VER_MAJOR)

# ---- lazy package flags (D1) ----
# D2: no library version is spelled here. OpenEXR's C API is libOpenEXRCore-X_Y; where the only
# pkg-config file is the C++ bundle (OpenEXR.pc of 3.1 to 3.3), its Core library is picked out
# of the list it gives (-lOpenEXRCore-3_1, -3_2, ...); the -L paths come along.
lazy = $(eval $1 := $$(shell $2))$($1)
PKG_CFLAGS    = $(call lazy,PKG_CFLAGS,pkg-config --cflags libpng OpenEXR 2>/dev/null)
PNG_LIBS      = $(call lazy,PNG_LIBS,pkg-config --libs libpng 2>/dev/null)
EXR_ALL_LIBS  = $(call lazy,EXR_ALL_LIBS,pkg-config --libs OpenEXR 2>/dev/null)
EXR_LIBS      = $(or $(filter -L% -lOpenEXRCore%,$(EXR_ALL_LIBS)),$(EXR_ALL_LIBS))
PKG_LIBS      = $(PNG_LIBS) $(EXR_LIBS)
CMOCKA_CFLAGS = $(call lazy,CMOCKA_CFLAGS,pkg-config --cflags cmocka 2>/dev/null)
CMOCKA_LIBS   = $(call lazy,CMOCKA_LIBS,pkg-config --libs cmocka 2>/dev/null)
# expat: the tests parse XML (the study SVG plots) with it; issue 17 reads XML input with it.
EXPAT_CFLAGS  = $(call lazy,EXPAT_CFLAGS,pkg-config --cflags expat 2>/dev/null)
EXPAT_LIBS    = $(call lazy,EXPAT_LIBS,pkg-config --libs expat 2>/dev/null)
# The library itself (issue 17): expat parses VTK XML (.vts), zlib inflates/deflates its
# vtkZLibDataCompressor blocks, cJSON reads ParaView colour-map presets; issue 28: liblz4 and
# liblzma decode vtkLZ4DataCompressor and vtkLZMADataCompressor blocks. Lazy like the rest (D1).
LIBDEP_CFLAGS = $(call lazy,LIBDEP_CFLAGS,pkg-config --cflags expat zlib libcjson liblz4 liblzma 2>/dev/null)
LIBDEP_LIBS   = $(call lazy,LIBDEP_LIBS,pkg-config --libs expat zlib libcjson liblz4 liblzma 2>/dev/null)
# The CLI only (CLI_PKGS): libmicrohttpd for `cvr explore`; its header flags reach cmd_explore.o only.
MHD_CFLAGS    = $(call lazy,MHD_CFLAGS,pkg-config --cflags libmicrohttpd 2>/dev/null)
# X1 (tools/cvr/cmd_explore.c): not linked; opened with dlopen by `cvr explore` under its soname,
# read here from the library the build compiles against (so no other subcommand loads it).
MHD_SONAME    = $(call lazy,MHD_SONAME,objdump -p "`pkg-config --variable=libdir libmicrohttpd 2>/dev/null`/libmicrohttpd.so" 2>/dev/null | sed -n 's/^ *SONAME *//p')

WARN   := -Wall -Wextra -Wpedantic -Werror
CFLAGS_ALL = -std=c11 $(WARN) -ffp-contract=off -fno-fast-math $(OPT) -fPIC \
             -D_POSIX_C_SOURCE=200809L -Iinclude -Isrc $(PKG_CFLAGS) $(LIBDEP_CFLAGS) $(CFLAGS) -MMD -MP
LDLIBS_ALL = $(PKG_LIBS) $(LIBDEP_LIBS) -lm -pthread $(LDFLAGS)

LIB_SRC   := $(wildcard src/*/*.c)
CLI_SRC   := $(wildcard tools/cvr/*.c)
TEST_SRC  := $(wildcard tests/test_*.c)
TSUP_SRC  := $(wildcard tests/support/*.c)
BENCH_SRC := $(wildcard tools/bench/*.c)
EX_SRC    := $(wildcard data/examples/*.c)
PUB_HDR   := $(wildcard include/cvr/*.h)

LIB_OBJ   := $(LIB_SRC:%.c=$(BUILD)/obj/%.o)
CLI_OBJ   := $(CLI_SRC:%.c=$(BUILD)/obj/%.o)
EXPLORE_ASSETS := tools/cvr/explore/index.html
EXPLORE_OBJ    := $(BUILD)/obj/gen/explore_assets.o
TSUP_OBJ  := $(TSUP_SRC:%.c=$(BUILD)/obj/%.o)
TEST_BIN  := $(TEST_SRC:tests/%.c=$(BUILD)/tests/%)
BENCH_BIN := $(BENCH_SRC:tools/bench/%.c=$(BUILD)/bench/%)
EX_BIN    := $(EX_SRC:data/examples/%.c=$(BUILD)/examples/%)

CVR_DATA ?= $(CURDIR)/../shared/data
export CVR_DATA

.SECONDARY:
.PHONY: test-browser
.PHONY: all test sanitize tsan check-all bench demo deps deps-ready clean determinism install uninstall bench-peers bench-scale bench-explore
all: $(BUILD)/libcvr.a $(BUILD)/libcvr.so $(BUILD)/cvr $(BUILD)/cvr.1

# ---- packages (D1) ----
# Goals that install what is missing before building; any other goal (plain `make`, install)
# only checks, and names the missing packages and `make deps`.
INSTALLING_GOALS := demo test sanitize tsan bench determinism deps bench-peers bench-scale check-all test-browser
NEED_CMOCKA := $(filter test sanitize tsan check-all,$(MAKECMDGOALS))
# the goals whose packages include PY_PKGS (a plain `make deps` installs everything)
PY_GOALS := test check-all deps
DEPS_PKGS = $(DEB_PKGS) $(CLI_PKGS) $(if $(filter $(PY_GOALS),$(MAKECMDGOALS)),$(PY_PKGS)) \
            $(if $(filter test-browser,$(MAKECMDGOALS)),$(BROWSER_PKGS))

# Install the Debian packages the build needs, only when one is missing (sudo when not root).
deps:
	@if ! command -v dpkg >/dev/null 2>&1 || ! command -v apt-get >/dev/null 2>&1; then \
	  echo "deps: not a Debian system (no dpkg/apt-get); install libpng, OpenEXR (3.x, with OpenEXRCore), cmocka, expat, zlib, cJSON and pkg-config yourself"; \
	  exit 0; \
	fi; \
	missing=""; for p in $(DEPS_PKGS); do dpkg -s $$p >/dev/null 2>&1 || missing="$$missing $$p"; done; \
	if [ -n "$$missing" ]; then \
	  echo "installing:$$missing"; \
	  if [ "$$(id -u)" = 0 ]; then SUDO=""; else SUDO="sudo"; fi; \
	  $$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq $$missing; \
	fi

# Every compile waits for this (order-only): install when the goal says so, then check.
deps-ready:
ifneq ($(filter $(INSTALLING_GOALS),$(MAKECMDGOALS)),)
	@$(MAKE) --no-print-directory deps DEPS_PKGS="$(DEPS_PKGS)"
endif
	@sh tools/check_deps.sh $(if $(NEED_CMOCKA),cmocka)

$(BUILD)/obj/%.o: %.c | deps-ready
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_ALL) -c $< -o $@

$(BUILD)/obj/tests/%.o: tests/%.c | deps-ready
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_ALL) $(CMOCKA_CFLAGS) $(EXPAT_CFLAGS) -Itests -c $< -o $@

$(BUILD)/libcvr.a: $(LIB_OBJ)
	@mkdir -p $(dir $@)
	rm -f $@ && ar rcs $@ $^

# D3: the shared library exports only the public API: the version script keeps the symbols
# named cvr_ followed by a letter or digit (never the internal cvr__ ones) and hides the rest;
# tests/test_abi.c checks the list against the declarations in include/.
# --no-undefined: every symbol resolved at link time (off in the sanitizer builds: clang keeps its
# ASan runtime in the executable, so a sanitized libcvr.so leaves those symbols to it).
NO_UNDEFINED ?= -Wl,--no-undefined
$(BUILD)/libcvr.so: $(LIB_OBJ) tools/libcvr.map
	$(CC) -shared $(OPT) -Wl,-soname,$(SONAME) -Wl,--version-script=tools/libcvr.map $(NO_UNDEFINED) \
	  -o $@ $(LIB_OBJ) $(LDLIBS_ALL) $(EXTRA_LD)

$(BUILD)/cvr: $(CLI_OBJ) $(EXPLORE_OBJ) $(BUILD)/libcvr.a
	$(CC) $(OPT) -o $@ $(CLI_OBJ) $(EXPLORE_OBJ) $(BUILD)/libcvr.a $(LDLIBS_ALL) -ldl $(EXTRA_LD)

# `cvr explore` (issue 30): libmicrohttpd's flags for its one object; its page
# (tools/cvr/explore/index.html) compiled in as a C array by tools/embed_asset.sh (od and awk).
$(BUILD)/obj/tools/cvr/cmd_explore.o: CFLAGS_ALL += $(MHD_CFLAGS) -DCVR_MHD_SONAME='"$(or $(MHD_SONAME),libmicrohttpd.so.12)"'
$(BUILD)/gen/explore_assets.c: $(EXPLORE_ASSETS) tools/embed_asset.sh
	@mkdir -p $(dir $@)
	sh tools/embed_asset.sh cvr_explore_index_html $(EXPLORE_ASSETS) > $@.tmp && mv $@.tmp $@
$(EXPLORE_OBJ): $(BUILD)/gen/explore_assets.c | deps-ready
	@mkdir -p $(dir $@)
	$(CC) -std=c11 $(WARN) $(OPT) -fPIC -c $< -o $@

$(BUILD)/tests/%: $(BUILD)/obj/tests/%.o $(TSUP_OBJ) $(BUILD)/libcvr.a
	@mkdir -p $(dir $@)
	$(CC) $(OPT) -o $@ $< $(TSUP_OBJ) $(BUILD)/libcvr.a $(CMOCKA_LIBS) $(EXPAT_LIBS) $(LDLIBS_ALL) $(EXTRA_LD)

# README's library examples, built against the public headers only (tests/test_examples.c runs
# them; tests/test_install.c builds them again against an installed copy).
$(BUILD)/examples/%: data/examples/%.c $(BUILD)/libcvr.a
	@mkdir -p $(dir $@)
	$(CC) -std=c11 $(WARN) -ffp-contract=off $(OPT) -Iinclude -o $@ $< $(BUILD)/libcvr.a $(LDLIBS_ALL) $(EXTRA_LD)

$(BUILD)/bench/%: tools/bench/%.c tools/bench/bench_stream.h tools/bench/bench_util.h $(BUILD)/libcvr.a
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_ALL) -o $@ $< $(BUILD)/libcvr.a $(LDLIBS_ALL) $(EXTRA_LD)

# ---- man page ----
# The man page is written from `cvr help` itself (tools/man.sh), so the two cannot drift.
$(BUILD)/cvr.1: $(BUILD)/cvr tools/man.sh
	sh tools/man.sh $(BUILD)/cvr $(VERSION) > $@.tmp && mv $@.tmp $@

# Tests run from the project root, TEST_JOBS at a time (default: one per core), each with a TMPDIR
# of its own that must be empty when it ends (tools/run_tests.sh; rule T2); CVR_BUILD tells them
# where the CLI is. Then the Python package's pytest suite against this build
# (tools/python_test.sh; one skip line without python3-numpy and python3-pytest, or for a
# sanitizer build).
# T3: a test that starts threads (itself, through the library, or by running the CLI, whose
# --threads default is every core) holds the marker TU_STARTS_THREADS in its source
# (tests/support/testutil.h). TEST_SET=threaded runs only those (CI's TSan build); in a plain
# build (WATCH_THREADS=1, the default outside the sanitizer builds) every unmarked test runs
# under tests/support/thread_watch.c, so a test that starts a thread without the marker fails.
TEST_JOBS     ?= $(shell nproc 2>/dev/null || echo 1)
TEST_SET      ?= all
WATCH_THREADS ?= 1
THREADED_SRC  := $(shell grep -l 'TU_STARTS_THREADS' $(TEST_SRC) /dev/null 2>/dev/null)
THREADED_BIN  := $(THREADED_SRC:tests/%.c=$(BUILD)/tests/%)
RUN_TESTS     := $(if $(filter threaded,$(TEST_SET)),$(THREADED_BIN),$(TEST_BIN))
WATCH_LIB     := $(if $(filter 1,$(WATCH_THREADS)),$(BUILD)/tests/libthread_watch.so)
test: deps-ready all $(RUN_TESTS) $(EX_BIN) $(WATCH_LIB)
	@fail=0; \
	CC="$(CC)" CXX="$(CXX)" CVR_EXTRA_LD="$(EXTRA_LD)" TEST_WRAP="$(TEST_WRAP)" \
	  CVR_THREAD_WATCH="$(if $(WATCH_LIB),$(CURDIR)/$(WATCH_LIB))" CVR_THREADED_TESTS="$(notdir $(THREADED_BIN))" \
	  sh tools/run_tests.sh $(BUILD) $(TEST_JOBS) $(RUN_TESTS) || fail=1; \
	echo "== python/tests"; CC="$(CC)" sh tools/python_test.sh $(BUILD) || { echo "FAILED: python/tests"; fail=1; }; \
	if [ $$fail -ne 0 ]; then echo "make test: FAILURES"; exit 1; fi; echo "make test: all passed"

# `cvr explore` in a real browser (issue 30): tests/browser/test_explore.py drives headless Chromium
# with Debian's python3-selenium (so /usr/bin/python3, not a python3 first on PATH) against this
# build's cvr; under a minute. Installs BROWSER_PKGS first (INSTALLING_GOALS).
test-browser: deps-ready all
	CVR_BUILD=$(BUILD) timeout 300 /usr/bin/python3 tests/browser/test_explore.py

# The LD_PRELOAD shim of T3 (a shared library of its own; never linked into a test).
$(BUILD)/tests/libthread_watch.so: tests/support/thread_watch.c | deps-ready
	@mkdir -p $(dir $@)
	$(CC) -std=c11 $(WARN) -D_GNU_SOURCE -fPIC -shared -O2 -o $@ $< -ldl

# With CC=clang the sanitizer builds sit in their own folders (build-sanitize-clang/, ...): clang's
# UBSan also checks pointer arithmetic on NULL, which gcc's does not.
SAN_SUFFIX := $(if $(findstring clang,$(CC)),-clang,)
SAN_FLAGS := -g -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
# T1b: CVR_TEST_THIN_RUNS=3: the sweeps that run the CLI once per case take one case in 3 (each
# run is a process paying ASan's start-up and leak check; tests/support/testutil.h).
sanitize: deps-ready
	$(MAKE) BUILD=build-sanitize$(SAN_SUFFIX) OPT="-O1 $(SAN_FLAGS)" EXTRA_LD="$(SAN_FLAGS)" NO_UNDEFINED= WATCH_THREADS= test \
	  TEST_WRAP="env ASAN_OPTIONS=detect_leaks=1:abort_on_error=0 UBSAN_OPTIONS=print_stacktrace=1 CVR_TEST_THIN_RUNS=3"

# ThreadSanitizer (the raster pool, the per-view structure threads). `make tsan` runs the whole
# suite; CI runs `make tsan TEST_SET=threaded`: only the files marked TU_STARTS_THREADS (T3) — the
# others start no thread, so TSan has nothing to look at in them, and they run under ASan + UBSan.
# T1: CVR_TEST_THIN=8 makes the single-threaded exhaustive sweeps (test_blend's blend tables,
# test_corruption's cuts and header flips; tests/support/testutil.h) take every 8th case: they
# look for no race, run in full in every other build, and were ~15 of TSan's ~33 minutes.
TSAN_FLAGS := -g -fsanitize=thread
tsan: deps-ready
	$(MAKE) BUILD=build-tsan$(SAN_SUFFIX) OPT="-O1 $(TSAN_FLAGS)" EXTRA_LD="$(TSAN_FLAGS)" NO_UNDEFINED= WATCH_THREADS= \
	  TEST_SET=$(TEST_SET) test TEST_WRAP="env TSAN_OPTIONS=halt_on_error=1 CVR_TEST_THIN=8"

# The whole matrix (rule C2), for a change to src/raster/ or src/methods/ before a submission:
# every build (gcc, clang, ASan + UBSan with gcc and with clang, TSan) with every test, the fuzz
# smoke run and the determinism matrix. CI (.ci/run) runs the tiered set. Use make -jN check-all.
check-all: deps-ready
	$(MAKE) test
	$(MAKE) CC=clang BUILD=build-clang test
	$(MAKE) sanitize
	$(MAKE) CC=clang sanitize
	$(MAKE) tsan TEST_SET=all
	$(MAKE) fuzz FUZZ_SECONDS=20 FUZZ_SEED=1
	$(MAKE) determinism
	@echo "make check-all: every build x every test passed"

bench: deps-ready all $(BENCH_BIN)
	@echo "machine: $$(uname -m), $$(nproc) cores, $$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//')"
	@for b in $(BENCH_BIN); do echo "== $$b"; CVR_BUILD=$(BUILD) $$b || exit 1; done

# Issue 16 (scale): new-view time and peak memory per cell from 36 k to 8 M cells (warped N^3)
# and the NASA grids, every method and the oracle; table, CSV, log-log SVGs in $(BUILD)/bench/scale/.
# `make bench` runs the short version (two sizes); the default stops at 1 M cells (~4 min);
# CVR_SCALE_MAX_CELLS=8000000 make bench-scale for the whole range (~12 min on a 2-core EPYC).
bench-scale: deps-ready all $(BUILD)/bench/bench_scale
	@CVR_BUILD=$(BUILD) $(BUILD)/bench/bench_scale --full $(BUILD)/bench/scale

# Issue 30 (speed): `cvr explore` on the blunt fin at 512x512, server side (X-Cvr-Time-Ms) and in
# headless Chromium (the browser rows need chromium, chromium-driver, python3-selenium: `make
# test-browser` installs them; without them they say "not measured"), against the issue's goals
# and `cvr render --timings`; /usr/bin/python3 for Debian's selenium; bounded (110 s). Not in CI.
bench-explore: all
	CVR_BUILD=$(BUILD) timeout 150 /usr/bin/python3 tools/bench/bench_explore.py

# Issue 16: cvr against its peers in the same run (Mesa llvmpipe through OSMesa; VTK's projected
# tetrahedra). Only this target installs libosmesa6-dev (Debian, sudo when not root) and a venv
# with PyPI's vtk under $(BUILD)/peers-venv; the library and `make bench` gain no dependency.
PEERS_VENV := $(BUILD)/peers-venv
bench-peers: all
	@if command -v dpkg >/dev/null 2>&1 && command -v apt-get >/dev/null 2>&1 && ! dpkg -s libosmesa6-dev >/dev/null 2>&1; then \
	  echo "installing: libosmesa6-dev"; \
	  if [ "$$(id -u)" = 0 ]; then SUDO=""; else SUDO="sudo"; fi; \
	  $$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq libosmesa6-dev; \
	fi
	@if [ ! -x $(PEERS_VENV)/bin/python ] || ! $(PEERS_VENV)/bin/python -c 'import vtk' >/dev/null 2>&1; then \
	  echo "creating $(PEERS_VENV) (pip install vtk)"; \
	  python3 -m venv $(PEERS_VENV) && $(PEERS_VENV)/bin/pip install -q vtk || echo "bench-peers: venv/vtk install failed (VTK part will say not measured)"; \
	fi
	@mkdir -p $(BUILD)/peers
	$(CC) -std=c11 $(WARN) -ffp-contract=off -fno-fast-math $(OPT) -D_POSIX_C_SOURCE=200809L -Iinclude \
	  -o $(BUILD)/peers/bench_osmesa tools/peers/bench_osmesa.c $(BUILD)/libcvr.a -lOSMesa $(LDLIBS_ALL) $(EXTRA_LD)
	$(CC) -std=c11 $(WARN) -ffp-contract=off -fno-fast-math $(OPT) -D_POSIX_C_SOURCE=200809L -Iinclude \
	  -o $(BUILD)/peers/bench_cvr tools/peers/bench_cvr.c $(BUILD)/libcvr.a $(LDLIBS_ALL) $(EXTRA_LD)
	@sh tools/peers/bench_peers.sh $(BUILD) $(PEERS_VENV)/bin/python

demo: deps-ready all
	@sh tools/demo.sh $(BUILD)

# ---- install (GNU conventions: PREFIX, DESTDIR) ----
PREFIX     ?= /usr/local
BINDIR     ?= $(PREFIX)/bin
INCLUDEDIR ?= $(PREFIX)/include
LIBDIR     ?= $(PREFIX)/lib
MANDIR     ?= $(PREFIX)/share/man
BASHCOMPDIR ?= $(PREFIX)/share/bash-completion/completions
PCDIR      ?= $(LIBDIR)/pkgconfig
INSTALL    ?= install
# The .pc file is written at install time (from tools/cvr.pc.in) so that it holds the PREFIX
# given to `make install`; it names libpng, OpenEXR, expat, zlib and libcjson as Requires.private, so a static link
# takes their flags from their own .pc files.
# D6: cvr.pc is relocatable: prefix is written relative to the .pc file's own folder
# (${pcfiledir}/../.. for PREFIX/lib/pkgconfig) and the directories under it as ${prefix}/...,
# so a tree staged in DESTDIR, or a copied prefix, works with PKG_CONFIG_PATH alone. A PCDIR
# outside PREFIX gets the absolute prefix.
under_prefix = $(patsubst $(PREFIX)/%,$${prefix}/%,$1)
pc_prefix = $(if $(filter $(PREFIX)/%,$(PCDIR)),$${pcfiledir}$(subst $(space),,$(foreach d,$(subst /, ,$(patsubst $(PREFIX)/%,%,$(PCDIR))),/..)),$(PREFIX))
space := $(subst ,, )
# D4: every installed path, so that uninstall removes exactly these even after a failed install.
INST_FILES = $(BINDIR)/cvr $(INCLUDEDIR)/cvr.h $(PUB_HDR:include/%=$(INCLUDEDIR)/%) \
             $(LIBDIR)/libcvr.a $(LIBDIR)/libcvr.so.$(VERSION) $(LIBDIR)/$(SONAME) $(LIBDIR)/libcvr.so \
             $(PCDIR)/cvr.pc $(MANDIR)/man1/cvr.1 $(BASHCOMPDIR)/cvr
# D5: the prefix is written into cvr.pc, which cannot hold a space; refuse one with a message.
check-prefix = @case "$(PREFIX)$(BINDIR)$(INCLUDEDIR)$(LIBDIR)$(MANDIR)$(PCDIR)" in \
	  *' '*|*'	'*) echo "install: PREFIX and the install directories must not contain spaces (cvr.pc cannot hold them): '$(PREFIX)'" >&2; exit 1;; esac

install: all
	$(check-prefix)
	$(INSTALL) -d "$(DESTDIR)$(BINDIR)" "$(DESTDIR)$(INCLUDEDIR)/cvr" "$(DESTDIR)$(LIBDIR)" \
	  "$(DESTDIR)$(PCDIR)" "$(DESTDIR)$(MANDIR)/man1" "$(DESTDIR)$(BASHCOMPDIR)"
	$(INSTALL) -m 755 $(BUILD)/cvr "$(DESTDIR)$(BINDIR)/cvr"
	$(INSTALL) -m 644 include/cvr.h "$(DESTDIR)$(INCLUDEDIR)/cvr.h"
	$(INSTALL) -m 644 $(PUB_HDR) "$(DESTDIR)$(INCLUDEDIR)/cvr/"
	$(INSTALL) -m 644 $(BUILD)/libcvr.a "$(DESTDIR)$(LIBDIR)/libcvr.a"
	$(INSTALL) -m 755 $(BUILD)/libcvr.so "$(DESTDIR)$(LIBDIR)/libcvr.so.$(VERSION)"
	ln -sf libcvr.so.$(VERSION) "$(DESTDIR)$(LIBDIR)/$(SONAME)"
	ln -sf $(SONAME) "$(DESTDIR)$(LIBDIR)/libcvr.so"
	sed -e 's|@PREFIX@|$(pc_prefix)|g' -e 's|@LIBDIR@|$(call under_prefix,$(LIBDIR))|g' \
	    -e 's|@INCLUDEDIR@|$(call under_prefix,$(INCLUDEDIR))|g' -e 's|@VERSION@|$(VERSION)|g' \
	    tools/cvr.pc.in > "$(DESTDIR)$(PCDIR)/cvr.pc"
	$(INSTALL) -m 644 $(BUILD)/cvr.1 "$(DESTDIR)$(MANDIR)/man1/cvr.1"
	$(BUILD)/cvr --completion bash > "$(DESTDIR)$(BASHCOMPDIR)/cvr.tmp" && \
	  mv "$(DESTDIR)$(BASHCOMPDIR)/cvr.tmp" "$(DESTDIR)$(BASHCOMPDIR)/cvr" && chmod 644 "$(DESTDIR)$(BASHCOMPDIR)/cvr"

uninstall:
	$(check-prefix)
	rm -f $(foreach f,$(INST_FILES),"$(DESTDIR)$(f)")
	-rmdir "$(DESTDIR)$(INCLUDEDIR)/cvr" 2>/dev/null || true

clean:
	rm -rf build build-* out

-include $(shell find $(BUILD) -name '*.d' 2>/dev/null)

# Same bytes at -O0 and -O3, with gcc and clang, on 1 and 2 threads (tools/determinism.sh).
determinism: deps-ready
	@sh tools/determinism.sh

# ---- fuzzing (issue 13): libFuzzer harnesses tests/fuzz/fuzz_NAME.c, run by tools/fuzz.sh ----
# make fuzz       builds every harness with clang (libFuzzer + ASan + UBSan) against a library
#                 built the same way in build-fuzz/, and runs each FUZZ_SECONDS (default 60) over
#                 its seed corpus tests/fuzz/corpus/NAME/ (new inputs go to a scratch corpus in
#                 build-fuzz/fuzz-run/, not into the repo); a crash, leak, timeout or out-of-memory
#                 fails the target and its input is copied to tests/fuzz/crashers/NAME/.
# make fuzz-long  the same, FUZZ_LONG_SECONDS (default 600) each.
# Both write build-fuzz/fuzz-summary.txt (executions, exec/s, coverage, findings per harness).
# FUZZ_JOBS=N runs N harnesses at a time (each still FUZZ_SECONDS; CI: one per core);
# FUZZ_ONLY="tf scene" runs some harnesses only; FUZZ_CRASHERS=DIR puts findings elsewhere;
# CVR_FUZZ_KNOWN="id,..." lets the checks of open findings pass (tests/fuzz/harness.h).
# tests/test_crashers.c replays the corpora and crashers through the same harness code in
# `make test` (gcc, no libFuzzer). fuzz-build is internal (the sub-make's flags).
FUZZ_SECONDS      ?= 60
FUZZ_LONG_SECONDS ?= 600
FUZZ_CC           ?= clang
FUZZ_SAN          := -fsanitize=address,undefined -fno-sanitize-recover=all
FUZZ_SRC          := $(wildcard tests/fuzz/fuzz_*.c)
FUZZ_BIN          := $(FUZZ_SRC:tests/fuzz/%.c=$(BUILD)/fuzz/%)
.PHONY: fuzz fuzz-long fuzz-build
fuzz fuzz-long: deps-ready
	@$(MAKE) --no-print-directory BUILD=build-fuzz CC="$(FUZZ_CC)" EXTRA_LD="$(FUZZ_SAN)" \
	  OPT="-O1 -g -fno-omit-frame-pointer -fsanitize=fuzzer-no-link $(FUZZ_SAN)" fuzz-build
	@FUZZ_CRASHERS="$(FUZZ_CRASHERS)" CVR_FUZZ_KNOWN="$(CVR_FUZZ_KNOWN)" \
	  FUZZ_SEED="$(FUZZ_SEED)" FUZZ_JOBS="$(FUZZ_JOBS)" sh tools/fuzz.sh run build-fuzz $(if $(filter fuzz-long,$@),$(FUZZ_LONG_SECONDS),$(FUZZ_SECONDS)) $(FUZZ_ONLY)

# (inside the sub-make above: BUILD=build-fuzz, CC=clang, OPT with the sanitizers)
fuzz-build: $(FUZZ_BIN) $(BUILD)/fuzz/gen_corpus
$(BUILD)/fuzz/fuzz_%: tests/fuzz/fuzz_%.c tests/fuzz/harness.h tests/fuzz/fz_vtk_check.h $(BUILD)/libcvr.a | deps-ready
	@mkdir -p $(dir $@)
	$(CC) -std=c11 $(WARN) -ffp-contract=off -fno-fast-math $(OPT) -fsanitize=fuzzer -D_POSIX_C_SOURCE=200809L \
	  -Iinclude -o $@ $< $(BUILD)/libcvr.a $(LDLIBS_ALL) $(EXTRA_LD)
$(BUILD)/fuzz/gen_corpus: tests/fuzz/gen_corpus.c $(BUILD)/libcvr.a | deps-ready
	@mkdir -p $(dir $@)
	$(CC) -std=c11 $(WARN) -ffp-contract=off -fno-fast-math $(OPT) -D_POSIX_C_SOURCE=200809L \
	  -Iinclude $(PKG_CFLAGS) -o $@ $< $(BUILD)/libcvr.a $(LDLIBS_ALL) $(EXTRA_LD)

# ---- the C API reference (issue 26): make docs ----
# Doxygen over the public headers (include/cvr.h, include/cvr/*.h) into $(BUILD)/docs/html/, with
# docs/Doxyfile (docs/api.md is the front page; each header's top comment, its usage recipe and
# rules, opens its page). Every public function, struct, field, enum value, macro and typedef
# must have its sentence: Doxygen's warnings are errors (WARN_IF_UNDOCUMENTED, WARN_AS_ERROR), so
# the target fails on the first undocumented declaration. Only this target installs doxygen
# (Debian's package; sudo when not root), as bench-peers installs libosmesa6-dev.
.PHONY: docs
docs:
	@if command -v dpkg >/dev/null 2>&1 && command -v apt-get >/dev/null 2>&1 && ! dpkg -s doxygen >/dev/null 2>&1; then \
	  echo "installing: doxygen"; \
	  if [ "$$(id -u)" = 0 ]; then SUDO=""; else SUDO="sudo"; fi; \
	  $$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq doxygen; \
	fi
	@command -v doxygen >/dev/null 2>&1 || { echo "make docs: doxygen is not installed (Debian: doxygen)"; exit 1; }
	@rm -rf $(BUILD)/docs/html && mkdir -p $(BUILD)/docs
	@{ cat docs/Doxyfile; echo "OUTPUT_DIRECTORY = $(BUILD)/docs"; echo "PROJECT_NUMBER = $(VERSION)"; } | doxygen -
	@echo "docs: $(BUILD)/docs/html/index.html (the C API reference of cvr $(VERSION))"

# ---- cvr against VTK itself (issue 28): make xcheck ----
# VTK's own writers (PyPI's vtk in a venv under $(BUILD)/xcheck-venv, created once and kept, as
# bench-peers keeps its own) write the NASA files through vtkMultiBlockPLOT3DReader in every XML
# data mode x compressor x header type x byte order and in legacy ASCII and BINARY, blanked grids
# (BlankPoint, BlankCell) and ParaView's presets are compared with vtkColorTransferFunction;
# tests/xcheck/xcheck.py says what each check is. The library gains no dependency. When the venv
# cannot be made (PyPI unreachable) the target fails loudly: CI must not pass without the check.
XCHECK_VENV := $(BUILD)/xcheck-venv
.PHONY: xcheck
xcheck: all
	@if [ ! -x $(XCHECK_VENV)/bin/python ] || ! $(XCHECK_VENV)/bin/python -c 'import vtk, numpy' >/dev/null 2>&1; then \
	  echo "creating $(XCHECK_VENV) (pip install vtk numpy)"; \
	  rm -rf $(XCHECK_VENV); \
	  python3 -m venv $(XCHECK_VENV) && $(XCHECK_VENV)/bin/pip install -q vtk numpy || \
	  { echo "make xcheck: FAILED: could not install VTK from PyPI into $(XCHECK_VENV) (network?)"; exit 1; }; \
	fi
	@rm -rf $(BUILD)/xcheck-work
	$(XCHECK_VENV)/bin/python tests/xcheck/xcheck.py $(BUILD) $(BUILD)/xcheck-work
	@rm -rf $(BUILD)/xcheck-work
