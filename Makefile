# bodyflight - build, test, demo, bench, install.
#
#   make            build every stage into bin/ (optimised)
#   make test       install missing Debian packages (as root), build with
#                   -Werror and again with ASan+UBSan, run every test
#   make demo       the embedded demo: three sessions, all stages, figures,
#                   the cohort and the HTML pages (out/index.html)
#   make paper-table  rewrite the README's paper-vs-bodyflight table from the demo
#   make bench      benchmarks (speed and memory figures, printed)
#   make mutate     the mutation check (tests/mutate.sh): do the tests catch
#                   small bugs in lib/? (slow; not part of make test)
#   make install    copy stages, plots and pipeline.sh under $(PREFIX)
#
# Sources are found by convention, so adding a module needs no edit here:
#   lib/*.c            the shared library (libbodyflight.a)
#   stages/NAME.c      one executable bin/NAME per file
#   tests/test_*.c     one unit-test program each (tests/harness.h)
#   tests/*.sh         stage and end-to-end tests (tests/lib.sh)

.DEFAULT_GOAL := all
PREFIX  ?= /usr/local
NPROC   := $(shell nproc 2>/dev/null || echo 2)
CC      ?= cc
PKGS    := hdf5 yaml-0.1 libxml-2.0 lapacke openblas libxxhash jansson libdeflate gsl
PKG_CFLAGS := $(shell pkg-config --cflags $(PKGS) 2>/dev/null)
# hdf5_hl (dimension scales, H5DS) is not in pkg-config hdf5's flags.
PKG_LIBS   := -lhdf5_hl $(shell pkg-config --libs $(PKGS) 2>/dev/null)

WARN    := -Wall -Wextra -Werror -Wshadow -Wno-unused-parameter
CSTD    := -std=c11 -D_GNU_SOURCE
# assert() stays on in every build (no -DNDEBUG; README "Assertions").
CFLAGS  ?= -O2 -g
SANFLAGS := -O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=undefined

LIB_SRC   := $(wildcard lib/*.c)
STAGE_SRC := $(wildcard stages/*.c)
TEST_SRC  := $(wildcard tests/test_*.c)
STAGES    := $(patsubst stages/%.c,%,$(STAGE_SRC))
HDRS      := $(wildcard lib/*.h) tests/harness.h

# $(1) = build dir, $(2) = extra flags
define flavour
$(1)/lib/%.o: lib/%.c $(HDRS) | $(1)/lib
	$$(CC) $$(CSTD) $(2) $$(WARN) $$(PKG_CFLAGS) -Ilib -c $$< -o $$@
$(1)/libbodyflight.a: $(patsubst lib/%.c,$(1)/lib/%.o,$(LIB_SRC))
	rm -f $$@ && ar rcs $$@ $$^
$(1)/bin/%: stages/%.c $(1)/libbodyflight.a $(HDRS) | $(1)/bin
	$$(CC) $$(CSTD) $(2) $$(WARN) $$(PKG_CFLAGS) -Ilib $$< -o $$@ $(1)/libbodyflight.a $$(PKG_LIBS) -lm -lpthread
$(1)/tests/%: tests/%.c $(1)/libbodyflight.a $(HDRS) | $(1)/tests
	$$(CC) $$(CSTD) $(2) $$(WARN) $$(PKG_CFLAGS) -Ilib -Itests $$< -o $$@ $(1)/libbodyflight.a $$(PKG_LIBS) -lm -lpthread
$(1)/lib $(1)/bin $(1)/tests:
	mkdir -p $$@
endef

$(eval $(call flavour,build,$(CFLAGS)))
$(eval $(call flavour,build/san,$(SANFLAGS)))

BIN      := $(addprefix build/bin/,$(STAGES))
SAN_BIN  := $(addprefix build/san/bin/,$(STAGES))
SAN_TEST := $(patsubst tests/%.c,build/san/tests/%,$(TEST_SRC))
OPT_TEST := $(patsubst tests/%.c,build/tests/%,$(TEST_SRC))

.PHONY: all deps test test-fast demo bench mutate install clean paper-table
.SECONDARY:

all: $(BIN)
	@mkdir -p bin && for s in $(STAGES); do ln -sf ../build/bin/$$s bin/$$s; done

deps:
	@./tests/deps.sh

# Full suite: optimised build (what users run) and the sanitizer build;
# unit and stage tests run under ASan+UBSan.
test:
	@./tests/deps.sh --test
	$(MAKE) -j$(NPROC) all $(SAN_BIN) $(SAN_TEST)
	@BF_BIN=build/san/bin BF_TESTS=build/san/tests ./tests/run.sh

# Same tests against the optimised build, for quick iteration.
test-fast: all $(OPT_TEST)
	@BF_BIN=build/bin BF_TESTS=build/tests ./tests/run.sh

demo: deps
	$(MAKE) -j$(NPROC) all
	./pipeline.sh
	@if command -v chromium >/dev/null; then sh tests/browser.sh out out; \
	else echo "demo: no chromium: no screenshots of the pages (tests/deps.sh --test)"; fi

# The README's paper-vs-bodyflight table, regenerated from the demo
# sessions (tests/paper_test.sh; runs the demo when it has not run).
paper-table: all
	@sh tests/paper_test.sh --update

bench:
	@./tests/deps.sh --bench
	$(MAKE) -j$(NPROC) all
	@./tests/bench.sh

# Apply each mutant of tests/mutants.txt to a copy of the tree, rebuild,
# run its tests; prints the kill rate and the survivors.
mutate: deps
	@./tests/mutate.sh

install: all
	install -d $(DESTDIR)$(PREFIX)/bin $(DESTDIR)$(PREFIX)/share/bodyflight/plots
	install -m 755 $(BIN) $(DESTDIR)$(PREFIX)/bin/
	install -m 644 plots/*.gp $(DESTDIR)$(PREFIX)/share/bodyflight/plots/
	install -m 755 plots/draw.sh $(DESTDIR)$(PREFIX)/share/bodyflight/plots/
	install -m 755 pipeline.sh $(DESTDIR)$(PREFIX)/share/bodyflight/
	install -d $(DESTDIR)$(PREFIX)/share/bodyflight/schema
	install -m 644 schema/*.yaml $(DESTDIR)$(PREFIX)/share/bodyflight/schema/
	cp -r configs $(DESTDIR)$(PREFIX)/share/bodyflight/

clean:
	rm -rf build bin out
