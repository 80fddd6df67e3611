# Two commands: `make demo` and `make test`. Both install what is missing,
# configure and build Release (plus the CUDA back end when nvcc exists).
BUILD ?= build
JOBS ?= $(shell nproc)
NVCC := $(shell command -v nvcc 2>/dev/null || ls /usr/local/cuda/bin/nvcc 2>/dev/null)
CMAKE_FLAGS ?= -DRAYLAB_WERROR=ON
ifneq ($(NVCC),)
CMAKE_FLAGS += -DRAYLAB_CUDA=ON -DCMAKE_CUDA_COMPILER=$(NVCC) -DCMAKE_CUDA_ARCHITECTURES=90
else
CMAKE_FLAGS += -DRAYLAB_CUDA=OFF
endif

.PHONY: setup configure build demo test test-strict test-noembree test-sanitize format format-check clean

setup:
	@bash scripts/setup.sh

configure: setup
	@cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS) >/dev/null

build: configure
	@cmake --build $(BUILD) -j $(JOBS)

demo: build
	@mkdir -p out
	@$(BUILD)/raylab render smallvcm:1 --time 20 -o out/demo.exr --png out/demo.png --quiet

test: build
	@cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

# The mapping tests that need images independent of inlining (RAYLAB_STRICT_FP, -ffp-contract=off): every
# mapping bit for bit its reference estimator. A CPU-only build of its own, beside the Release build.
STRICT_BUILD ?= build-strict
test-strict: setup
	@cmake -S . -B $(STRICT_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release -DRAYLAB_CUDA=OFF -DRAYLAB_STRICT_FP=ON \
		-DRAYLAB_WERROR=ON >/dev/null
	@cmake --build $(STRICT_BUILD) -j $(JOBS) --target test_render
	@$(STRICT_BUILD)/tests/test_render --gtest_filter='Mappings*:MappingsBidir*:StreamingBptMapping*:MultiBptMapping*'

# The GPU bundle's configuration without CUDA (scripts/gpu-bundle: RAYLAB_EMBREE=OFF, no -march=native): it must
# build, render with raylab's BVH by default, refuse --accel embree with a clear error and link no Embree.
NOEMBREE_BUILD ?= build-noembree
test-noembree: setup
	@cmake -S . -B $(NOEMBREE_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release -DRAYLAB_CUDA=OFF -DRAYLAB_EMBREE=OFF \
		-DRAYLAB_NATIVE=OFF -DRAYLAB_WERROR=ON >/dev/null
	@cmake --build $(NOEMBREE_BUILD) -j $(JOBS) --target raylab
	@! ldd $(NOEMBREE_BUILD)/raylab | grep -q embree
	@$(NOEMBREE_BUILD)/raylab render smallvcm:1 --size 64x64 --spp 2 -o $(NOEMBREE_BUILD)/smoke.exr --quiet
	@! $(NOEMBREE_BUILD)/raylab render smallvcm:1 --size 64x64 --spp 2 --accel embree -o $(NOEMBREE_BUILD)/x.exr \
		--quiet 2>$(NOEMBREE_BUILD)/embree.err
	@grep -q 'RAYLAB_EMBREE=OFF' $(NOEMBREE_BUILD)/embree.err && echo "test-noembree: passed"

# The sanitizer subset (scripts/sanitize; docs/hardening.md): test_core, test_scene, test_accel and
# test_photon_search under ASan+UBSan, then under TSan against a oneTBB built with TSan, each after its
# negative control. Build folders build-asan and build-tsan.
test-sanitize: setup
	@scripts/sanitize address
	@scripts/sanitize thread

# clang-format (.clang-format) over every C++ and CUDA source of the repository.
FORMAT_FILES = $(shell git ls-files '*.h' '*.cpp' '*.cu' '*.cuh')
format: setup
	@clang-format -i $(FORMAT_FILES)

format-check: setup
	@clang-format --dry-run --Werror $(FORMAT_FILES) && echo "format-check: $(words $(FORMAT_FILES)) files formatted"

clean:
	rm -rf $(BUILD) $(STRICT_BUILD) $(NOEMBREE_BUILD) build-asan build-tsan out
