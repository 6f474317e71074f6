# dualarm: `make reproduce` runs the paper's experiments into results/; `make test` runs the tests.
# Both create .venv and install the project (with its dev extra) when it is missing.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
# MUJOCO_GL: left to the package, which picks a headless backend (EGL, then OSMesa).

# PROFILE=ci runs the same pipeline with smaller settings (experiments/profiles.yaml: 2 trials
# of 30 generations, a 7 s single-arm test, a 1 s hold after the lift, no animation) into
# results/ci, in under a minute; .ci/run compares its tables with results/reference.
PROFILE ?= full
# make test runs the suite in this many processes (pytest-xdist); 1 runs it in this one.
# --dist loadgroup: the tests marked xdist_group("name") share one expensive run (a module or
# session fixture) and go to the same worker, which then runs it once.
TEST_JOBS ?= 2
ifeq ($(PROFILE),ci)
RESULTS ?= results/ci
else
RESULTS ?= results
endif

.PHONY: all venv reproduce test lint format bench compare reference emulate clean

all: test

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[dev]"
	touch $(STAMP)

venv: $(STAMP)

reproduce: $(STAMP)
	$(BIN)/dualarm reproduce --profile $(PROFILE) --results $(RESULTS)

# The CI profile's tables against the committed reference (exit 1 on a regression).
compare: $(STAMP)
	$(BIN)/dualarm compare results/ci results/reference

# Rewrites results/reference from this machine, in two passes: the CI profile's simulation
# stages read the reference's own intervals (docs/runs.md). Review with git diff after.
reference: $(STAMP)
	DUALARM_CACHE=off $(BIN)/dualarm reproduce --profile ci --results results/ci --quiet
	$(BIN)/python -m dualarm_cli.compare.reference results/ci results/reference
	DUALARM_CACHE=off $(BIN)/dualarm reproduce --profile ci --results results/ci --quiet \
	  --only transport --only fastest
	$(BIN)/python -m dualarm_cli.compare.reference results/ci results/reference

# The CI profile again on emulated machines: this machine with other CPU code paths
# (docs/runs.md). Each run is compared with the reference by the kind of its values; the
# BLAS and SIMD emulations also with results/ci, exactly (results/reference/same-bits.yaml).
EMULATED := blas simd sse nofma
emulate: $(STAMP)
	@for e in $(EMULATED); do \
	  case $$e in \
	    blas) set -- env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE ;; \
	    simd) set -- env NPY_DISABLE_CPU_FEATURES="X86_V4 AVX512_ICL AVX512_SPR" ;; \
	    sse) set -- env OPENBLAS_CORETYPE=Prescott \
	           NPY_DISABLE_CPU_FEATURES="X86_V3 X86_V4 AVX512_ICL AVX512_SPR" ;; \
	    nofma) set -- env GLIBC_TUNABLES=glibc.cpu.hwcaps=-AVX2,-FMA,-AVX2_Usable,-FMA_Usable ;; \
	  esac; \
	  echo "== emulated machine: $$e ($$*)"; \
	  DUALARM_CACHE=off "$$@" $(BIN)/dualarm reproduce --profile ci --quiet \
	    --results results/ci-emulated/$$e || exit 1; \
	  $(BIN)/dualarm compare results/ci-emulated/$$e results/reference || exit 1; \
	  if [ $$e != nofma ]; then \
	    $(BIN)/dualarm compare results/ci-emulated/$$e results/ci \
	      --tolerances results/reference/same-bits.yaml || exit 1; \
	  fi; \
	done

test: $(STAMP)
	$(BIN)/python -m pytest -q -n $(TEST_JOBS) --dist loadgroup

# The layers contract (tests/project/test_layers.py) runs here too: an import up a layer or a
# cycle between the package's units fails lint.
lint: $(STAMP)
	$(BIN)/ruff check dualarm_cli tests benchmarks examples
	$(BIN)/ruff format --check dualarm_cli tests benchmarks examples
	$(BIN)/python -m pytest -q -p no:cacheprovider tests/project/test_layers.py

format: $(STAMP)
	$(BIN)/ruff format dualarm_cli tests benchmarks examples
	$(BIN)/ruff check --fix dualarm_cli tests benchmarks examples

# BENCH_ARGS=--quick leaves out the two long command rows (full reproduce, the test suite).
bench: $(STAMP)
	$(BIN)/python -m benchmarks --out results/bench --readme README.md $(BENCH_ARGS)

clean:
	rm -rf $(VENV) .pytest_cache
