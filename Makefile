# The two set-up commands: `make demo` and `make test`. Both bootstrap, configure and build first.
BUILD ?= build
JOBS ?= $(shell nproc)
BUILD_TYPE ?= RelWithDebInfo
# Warnings are errors in CI (CI=true) and whenever WERROR=ON is given.
WERROR ?= $(if $(CI),ON,OFF)

.PHONY: all bootstrap configure build test test-asan soak fuzz demo bench install screenshot format tidy clean
# Where `make install` puts bin/, lib/, include/, share/vkslam/shaders and the Python module.
PREFIX ?= /usr/local

all: build

bootstrap:
	@scripts/bootstrap

configure: bootstrap
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) -DVKSLAM_WERROR=$(WERROR) >/dev/null

build: configure
	@cmake --build $(BUILD) -j $(JOBS)

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS) --timeout 300

# The whole suite built with AddressSanitizer + UndefinedBehaviorSanitizer in its own build folder
# (docs/reliability.md). lavapipe, LLVM and the Vulkan loader run in the test processes too: the
# suppressions in tools/sanitizers/ name what is proven to be theirs. Python tests preload libasan
# (tests/CMakeLists.txt). allocator_may_return_null: a failed allocation returns null as malloc
# does, so that lavapipe's own out-of-memory path (VK_ERROR_OUT_OF_DEVICE_MEMORY) is what runs.
ASAN_BUILD ?= build-asan
SANITIZERS := $(CURDIR)/tools/sanitizers
SANITIZER_ENV := ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1:check_initialization_order=1:strict_init_order=1:detect_stack_use_after_return=1:suppressions=$(SANITIZERS)/asan.supp \
	LSAN_OPTIONS=suppressions=$(SANITIZERS)/lsan.supp:print_suppressions=0 \
	UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
# Warnings are errors in the normal build only: under -fsanitize=address GCC 12 warns
# -Wmaybe-uninitialized inside libstdc++'s <regex> (a false positive of the instrumentation).
test-asan: bootstrap
	@cmake -S . -B $(ASAN_BUILD) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DVKSLAM_SANITIZE=ON -DVKSLAM_WERROR=OFF >/dev/null
	@$(SANITIZER_ENV) cmake --build $(ASAN_BUILD) -j $(JOBS)
	cd $(ASAN_BUILD) && $(SANITIZER_ENV) ctest --output-on-failure -j $(JOBS) --timeout 900

# Long KinectFusion (10,000 frames) and segmentation runs; fails when resident memory or the live
# Vulkan objects grow after the warm-up. Writes $(BUILD)/soak/soak.{csv,png} (docs/reliability.md).
SOAK_ARGS ?=
soak: build
	$(BUILD)/bin/vkslam_soak --out $(BUILD)/soak $(SOAK_ARGS)

demo: build
	$(BUILD)/bin/vkslam demo

# libvkslam, its headers and CMake package, the CLI, the shaders and the Python module.
install: build
	cmake --install $(BUILD) --prefix $(PREFIX)

# docs/images/report.png: the default demo's report.html in headless chromium (checked as the
# report test checks it), reduced to 256 colours to keep the repository small.
screenshot: build
	$(BUILD)/bin/vkslam demo --out $(BUILD)/screenshot-demo
	/usr/bin/python3 tests/report/report_browser_test.py $(BUILD)/screenshot-demo --screenshot docs/images/report.png
	/usr/bin/python3 -c "from PIL import Image; Image.open('docs/images/report.png').convert('RGB').quantize(256).save('docs/images/report.png', optimize=True)"

# The libFuzzer targets of fuzz/, built by clang with ASan and UBSan in their own folder, each run
# for SECONDS (FUZZ_TARGETS="onnx ply" runs only those); prints executions per target.
FUZZ_BUILD ?= build-fuzz
SECONDS ?= 60
FUZZ_TARGETS ?=
fuzz: bootstrap
	@cmake -S . -B $(FUZZ_BUILD) -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) \
	  -DVKSLAM_FUZZ=ON -DBUILD_TESTING=OFF >/dev/null
	@cmake --build $(FUZZ_BUILD) -j $(JOBS) --target vkslam_fuzz
	@scripts/run-fuzz $(FUZZ_BUILD) $(SECONDS) $(FUZZ_TARGETS)

bench: build
	$(BUILD)/bin/vkslam_bench

format:
	@git ls-files '*.cpp' '*.hpp' | xargs clang-format -i

tidy: configure
	@cmake -S . -B $(BUILD) -DCMAKE_EXPORT_COMPILE_COMMANDS=ON >/dev/null
	@git ls-files 'src/*.cpp' | xargs clang-tidy -p $(BUILD) --quiet

clean:
	rm -rf $(BUILD)
