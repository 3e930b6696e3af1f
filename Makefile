# The two set-up commands: `make demo` and `make test`. Both bootstrap, configure and build first.
BUILD ?= build
JOBS ?= $(shell nproc)
BUILD_TYPE ?= RelWithDebInfo
# Warnings are errors in CI (CI=true) and whenever WERROR=ON is given.
WERROR ?= $(if $(CI),ON,OFF)

.PHONY: all bootstrap configure build test demo bench install screenshot format tidy clean fuzz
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
