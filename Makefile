# cvr — build, test, sanitize, bench, demo.  See README.md.
#   make                 build/libcvr.a, build/libcvr.so, build/cvr
#   make test            build and run every cmocka test (tests/test_*.c)
#   make sanitize        the whole test suite under ASan + UBSan (in build-sanitize/)
#   make tsan            the whole test suite under ThreadSanitizer (in build-tsan/)
#   make bench           benchmarks (tools/bench/*.c)
#   make demo            install packages, build, render a real grid to out/*.png
#   make deps            install missing Debian packages
# Variables: CC (gcc, clang), OPT (default -O2), BUILD (default build), THREADS.

CC     ?= cc
OPT    ?= -O2
BUILD  ?= build
PKGS   := libpng OpenEXR cmocka
DEB_PKGS := libpng-dev libopenexr-dev libcmocka-dev pkg-config clang

PKG_CFLAGS := $(shell pkg-config --cflags libpng OpenEXR 2>/dev/null)
PKG_LIBS   := $(shell pkg-config --libs-only-L libpng OpenEXR 2>/dev/null) -lpng16 -lOpenEXRCore-3_1
CMOCKA_CFLAGS := $(shell pkg-config --cflags cmocka 2>/dev/null)
CMOCKA_LIBS   := $(shell pkg-config --libs cmocka 2>/dev/null)

WARN   := -Wall -Wextra -Wpedantic -Werror
CFLAGS_ALL := -std=c11 $(WARN) -ffp-contract=off -fno-fast-math $(OPT) -fPIC \
              -D_POSIX_C_SOURCE=200809L -Iinclude -Isrc $(PKG_CFLAGS) $(CFLAGS) -MMD -MP
LDLIBS_ALL := $(PKG_LIBS) -lm -pthread $(LDFLAGS)

LIB_SRC   := $(wildcard src/*.c)
CLI_SRC   := $(wildcard tools/cvr/*.c)
TEST_SRC  := $(wildcard tests/test_*.c)
TSUP_SRC  := $(wildcard tests/support/*.c)
BENCH_SRC := $(wildcard tools/bench/*.c)
EX_SRC    := $(wildcard data/examples/*.c)

LIB_OBJ   := $(LIB_SRC:%.c=$(BUILD)/obj/%.o)
CLI_OBJ   := $(CLI_SRC:%.c=$(BUILD)/obj/%.o)
TSUP_OBJ  := $(TSUP_SRC:%.c=$(BUILD)/obj/%.o)
TEST_BIN  := $(TEST_SRC:tests/%.c=$(BUILD)/tests/%)
BENCH_BIN := $(BENCH_SRC:tools/bench/%.c=$(BUILD)/bench/%)
EX_BIN    := $(EX_SRC:data/examples/%.c=$(BUILD)/examples/%)

CVR_DATA ?= $(CURDIR)/../shared/data
export CVR_DATA

.SECONDARY:
.PHONY: all test sanitize tsan bench demo deps clean check-deps determinism
all: $(BUILD)/libcvr.a $(BUILD)/libcvr.so $(BUILD)/cvr

$(BUILD)/obj/%.o: %.c
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_ALL) -c $< -o $@

$(BUILD)/obj/tests/%.o: tests/%.c
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_ALL) $(CMOCKA_CFLAGS) -Itests -c $< -o $@

$(BUILD)/libcvr.a: $(LIB_OBJ)
	@mkdir -p $(dir $@)
	rm -f $@ && ar rcs $@ $^

$(BUILD)/libcvr.so: $(LIB_OBJ)
	$(CC) -shared $(OPT) -o $@ $^ $(LDLIBS_ALL) $(EXTRA_LD)

$(BUILD)/cvr: $(CLI_OBJ) $(BUILD)/libcvr.a
	$(CC) $(OPT) -o $@ $(CLI_OBJ) $(BUILD)/libcvr.a $(LDLIBS_ALL) $(EXTRA_LD)

$(BUILD)/tests/%: $(BUILD)/obj/tests/%.o $(TSUP_OBJ) $(BUILD)/libcvr.a
	@mkdir -p $(dir $@)
	$(CC) $(OPT) -o $@ $< $(TSUP_OBJ) $(BUILD)/libcvr.a $(CMOCKA_LIBS) $(LDLIBS_ALL) $(EXTRA_LD)

# README's library examples, built against the public headers only (tests/test_examples.c runs them).
$(BUILD)/examples/%: data/examples/%.c $(BUILD)/libcvr.a
	@mkdir -p $(dir $@)
	$(CC) -std=c11 $(WARN) -ffp-contract=off $(OPT) -Iinclude -o $@ $< $(BUILD)/libcvr.a $(LDLIBS_ALL) $(EXTRA_LD)

$(BUILD)/bench/%: tools/bench/%.c $(BUILD)/libcvr.a
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS_ALL) -o $@ $< $(BUILD)/libcvr.a $(LDLIBS_ALL) $(EXTRA_LD)

# Tests run from the project root; CVR_BUILD tells them where the CLI is.
test: check-deps all $(TEST_BIN) $(EX_BIN)
	@fail=0; for t in $(TEST_BIN); do \
	  echo "== $$t"; CVR_BUILD=$(BUILD) $(TEST_WRAP) $$t || { echo "FAILED: $$t"; fail=1; }; \
	done; \
	if [ $$fail -ne 0 ]; then echo "make test: FAILURES"; exit 1; fi; echo "make test: all passed"

SAN_FLAGS := -g -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
sanitize:
	$(MAKE) BUILD=build-sanitize OPT="-O1 $(SAN_FLAGS)" EXTRA_LD="$(SAN_FLAGS)" test \
	  TEST_WRAP="env ASAN_OPTIONS=detect_leaks=1:abort_on_error=0 UBSAN_OPTIONS=print_stacktrace=1"

# ThreadSanitizer over the whole suite (the raster pool, the per-view structure threads)
TSAN_FLAGS := -g -fsanitize=thread
tsan:
	$(MAKE) BUILD=build-tsan OPT="-O1 $(TSAN_FLAGS)" EXTRA_LD="$(TSAN_FLAGS)" test \
	  TEST_WRAP="env TSAN_OPTIONS=halt_on_error=1"

bench: check-deps all $(BENCH_BIN)
	@echo "machine: $$(uname -m), $$(nproc) cores, $$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//')"
	@for b in $(BENCH_BIN); do echo "== $$b"; CVR_BUILD=$(BUILD) $$b || exit 1; done

demo: check-deps all
	@sh tools/demo.sh $(BUILD)

# Install the Debian packages the build needs, only when one is missing.
deps:
	@missing=""; for p in $(DEB_PKGS); do dpkg -s $$p >/dev/null 2>&1 || missing="$$missing $$p"; done; \
	if [ -n "$$missing" ]; then \
	  echo "installing:$$missing"; \
	  if [ "$$(id -u)" = 0 ]; then SUDO=""; else SUDO="sudo"; fi; \
	  $$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq $$missing; \
	fi

check-deps:
	@command -v dpkg >/dev/null 2>&1 && $(MAKE) --no-print-directory deps || true

clean:
	rm -rf build build-* out

-include $(shell find $(BUILD) -name '*.d' 2>/dev/null)

# Same bytes at -O0 and -O3, with gcc and clang, on 1 and 2 threads (tools/determinism.sh).
determinism: check-deps
	@sh tools/determinism.sh
