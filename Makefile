# partasm: the two commands of the README, and a few more for developers.
#   make demo    install dependencies, build (Release), run the main job on the bundled sample
#   make test    install dependencies, build (Release), run every test
#   make templates   regenerate the bundled default, the template library assets/models/default,
#                from seeds (synth -> preprocess, the real corpus -> partasm templates; minutes;
#                needs scripts/install-deps.sh --data)
#   make model   regenerate the bundled network assets/models/network from seeds (synth ->
#                preprocess -> train -> fine-tune on the real corpus; hours; same data)
#   make model-gpu   the same recipe on a GPU machine: builds against its CUDA libtorch
#                (TORCH_DIR), trains there, leaves weights, logs and checkpoints in work/gpu-out
#                (scripts/train-gpu.sh; MINUTES= a time budget, RESUME= an earlier output)
# Others: make build | asan-test | bench | bench-avx2 | docs | install PREFIX=... | clean
#         make real-bench MODEL=...   the real-furniture benchmark (install-deps.sh --data)

BUILD      ?= build
ASAN_BUILD ?= build-asan
JOBS       ?= $(shell nproc)
CMAKE_GEN  := $(shell command -v ninja >/dev/null 2>&1 && echo "-G Ninja")
PREFIX     ?= /usr/local
OUT        ?= out

.PHONY: all deps build demo test asan-test bench bench-avx2 docs install clean templates model model-gpu ablation real-bench fuzz-test

all: build

deps:
	@bash scripts/install-deps.sh

$(BUILD)/CMakeCache.txt:
	cmake -S . -B $(BUILD) $(CMAKE_GEN) -DCMAKE_BUILD_TYPE=Release

build: deps $(BUILD)/CMakeCache.txt
	cmake --build $(BUILD) -j $(JOBS)

# The demo builds only what it runs: the torch-free `partasm` executable (no tests, benchmarks or
# libtorch trainer; `make test` builds those).
demo: deps $(BUILD)/CMakeCache.txt
	@echo "make demo: building partasm (only what the demo runs; make test builds the rest)"
	cmake --build $(BUILD) -j $(JOBS) --target partasm
	@bash scripts/demo.sh $(BUILD)/partasm $(OUT)

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS) --timeout 600

# Unit tests under AddressSanitizer + UndefinedBehaviorSanitizer (run by .ci/run). Processes that
# open EGL run without LeakSanitizer: Mesa's llvmpipe driver, dlclose()d at exit, leaves 112 bytes
# in 2 blocks that LSan can neither symbolise nor suppress ("<unknown module>"); ASan's memory
# error checks stay on for them.
ASAN_EGL_TESTS := Render|ContactSheet|EvalReport|EvalCli|AssembleCli|RunAssembly|AssemblyGolden
# Debug info is line tables only, compressed (-g1 -gz): sanitizer reports still name function,
# file and line. With full -g the build took 5.5 GB and filled CI's disk once (2026-12-24); one
# large object (model/train/train.cpp) goes from 36 MB to 15 MB.
ASAN_FLAGS := -O2 -g1 -gz -DNDEBUG
asan-test: deps
	cmake -S . -B $(ASAN_BUILD) $(CMAKE_GEN) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPARTASM_SANITIZE=ON \
	      -DPARTASM_BUILD_BENCH=OFF -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="$(ASAN_FLAGS)" \
	      -DCMAKE_C_FLAGS_RELWITHDEBINFO="$(ASAN_FLAGS)"
	cmake --build $(ASAN_BUILD) -j $(JOBS)
	cd $(ASAN_BUILD) && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
	      ctest --output-on-failure -j $(JOBS) -L 'unit|golden' -E '$(ASAN_EGL_TESTS)' --timeout 900
	cd $(ASAN_BUILD) && ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
	      ctest --output-on-failure -j $(JOBS) -L 'unit|golden' -R '$(ASAN_EGL_TESTS)' --timeout 900

# The libFuzzer targets (tests/fuzz, scripts/fuzz.sh; run by .ci/run): every seed and regression
# input once, then a fixed-seed run of a fixed number of inputs per target (reproducible).
fuzz-test: deps
	bash scripts/fuzz.sh --ci

# Reuses the data already in work/templates (synth, its HDF5 data set, the corpus).
templates: build
	@bash scripts/make-templates.sh $(BUILD) work/templates

# Resumable: running it again continues the training where it stopped (docs/model-card.md).
model: build
	@bash scripts/make-model.sh $(BUILD) work/model

# No dependency on `build`: it makes its own build folder (build-gpu) against the CUDA libtorch.
model-gpu:
	@bash scripts/train-gpu.sh work/gpu-out

ablation: build
	@bash scripts/train-ablation.sh $(BUILD) work/ablation

# The real benchmark (docs/dataset.md): needs scripts/install-deps.sh --data. MODEL= a model
# folder (default: the bundled one).
real-bench: build
	MODEL="$(MODEL)" bash scripts/real-bench.sh $(BUILD) work/real-bench

bench: build
	@bash scripts/install-deps.sh --bench
	@bash bench/run_all.sh $(BUILD)

# Every program make bench runs, once, small, on an emulated CPU with AVX2 and no AVX-512 (QEMU
# user mode, EPYC-Milan): none may need an instruction such a CPU lacks (bench/avx2_emulated.sh).
bench-avx2: build
	@bash scripts/install-deps.sh --bench
	@bash bench/avx2_emulated.sh $(BUILD)

docs: build
	@bash scripts/gen-cli-doc.sh $(BUILD)/partasm > docs/cli.md

install: build
	cmake --install $(BUILD) --prefix $(PREFIX)

clean:
	rm -rf $(BUILD) $(ASAN_BUILD) build-fuzz $(OUT)
