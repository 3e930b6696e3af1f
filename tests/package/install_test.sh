#!/usr/bin/env bash
# The installed package as an outside project uses it: `cmake --install` into a staging prefix,
# which is then moved (the install must be relocatable: shaders are found relative to libvkslam
# and the vkslam executable, not at a path fixed at build time); examples/ configured with
# find_package(vkslam), built and run on a tiny TUM folder from the installed `vkslam synth`;
# the installed Python module imported and run. Any Vulkan validation message fails the test.
#   install_test.sh <build dir> <source dir>
set -euo pipefail
build=$1
source=$2
# A fixed folder in the build tree (not mktemp): the same paths each run let ccache reuse the
# examples' objects.
work=$build/install-test
rm -rf "$work"
mkdir -p "$work"
trap 'rm -rf "$work/stage" "$work/prefix" "$work/tum"' EXIT
fail() { echo "install test: $*" >&2; exit 1; }
unset VKSLAM_SHADER_DIR

cmake --install "$build" --prefix "$work/stage" >/dev/null
mv "$work/stage" "$work/prefix"
prefix=$work/prefix
for f in bin/vkslam include/vkslam/vkslam.hpp include/vkslam/context.hpp include/vkslam/graph.hpp \
  include/vkslam/kinect_fusion.hpp include/vkslam/orb_extractor.hpp include/vkslam/version.hpp \
  share/vkslam/shaders/kfusion/track.spv share/vkslam/shaders/orb/rbrief.spv; do
  [[ -e $prefix/$f ]] || fail "missing $f in the installed prefix"
done
libvkslam=$(find "$prefix" -name 'libvkslam.so*' -type f | head -1)
[[ -n $libvkslam ]] || fail "no libvkslam.so in the installed prefix"
config=$(find "$prefix" -name vkslamConfig.cmake | head -1)
[[ -n $config ]] || fail "no vkslamConfig.cmake in the installed prefix"
[[ ! -e $prefix/share/vkslam/shaders/test ]] || fail "the runtime tests' shaders were installed"

# Under `make test-asan` libvkslam is built with AddressSanitizer: the programs built here without
# it, and python3, need the ASan runtime loaded first, so it is preloaded for them (the Python
# interpreter without leak checking: CPython's own allocations live until exit).
preload=()
python_preload=()
asan_runtime=$(ldd "$libvkslam" | awk '/libasan/ {print $3}')
if [[ -n $asan_runtime ]]; then
  preload=(env "LD_PRELOAD=$asan_runtime")
  # libstdc++ after it, so that ASan's __cxa_throw interceptor finds the real one (tests/CMakeLists.txt).
  libstdcxx=$(ldd "$libvkslam" | awk '/libstdc\+\+/ {print $3}')
  python_preload=(env "LD_PRELOAD=$asan_runtime:$libstdcxx" "ASAN_OPTIONS=${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0")
fi

launcher=()
if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
cmake -S "$source/examples" -B "$work/examples" -DCMAKE_PREFIX_PATH="$prefix" \
  -DCMAKE_BUILD_TYPE=Debug "${launcher[@]}" >"$work/configure.log" 2>&1 ||
  { cat "$work/configure.log"; fail "examples/ does not configure against the installed package"; }
echo "install test: installed in ${SECONDS} s"
cmake --build "$work/examples" -j 2 >"$work/build.log" 2>&1 ||
  { cat "$work/build.log"; fail "examples/ does not build against the installed package"; }

check_log() {  # <log>: no validation message, printed for the reader
  cat "$1"
  if grep -q '\[vulkan validation\]' "$1"; then fail "Vulkan validation messages in $1"; fi
}

echo "install test: examples configured and built in ${SECONDS} s"
cd "$work"  # nothing may depend on the working directory
"$prefix/bin/vkslam" synth --frames 8 --width 160 --height 120 --people 0 --noise off \
  --out "$work/tum" --quiet >"$work/synth.log" 2>&1 || { cat "$work/synth.log"; fail "vkslam synth"; }
check_log "$work/synth.log"

"${preload[@]}" "$work/examples/kfusion_tum" "$work/tum" "$work/mesh.ply" 8 128 >"$work/kfusion.log" 2>&1 ||
  { cat "$work/kfusion.log"; fail "kfusion_tum failed"; }
check_log "$work/kfusion.log"
vertices=$(grep -a -m1 '^element vertex ' "$work/mesh.ply" | awk '{print $3}')
[[ ${vertices:-0} -gt 100 ]] || fail "mesh.ply has ${vertices:-no} vertices"
# SLAMBench's KinectFusion tracks from frame 4 on (it raycasts the first reference in frame 3).
grep -q "tracked 4 of 8 frames" "$work/kfusion.log" || fail "kfusion_tum lost track"

rgb=$(awk '!/^#/ {print $2; exit}' "$work/tum/rgb.txt")
"${preload[@]}" "$work/examples/orb_image" "$work/tum/$rgb" "$work/keypoints.png" >"$work/orb.log" 2>&1 ||
  { cat "$work/orb.log"; fail "orb_image failed (or differs from cv::ORB)"; }
check_log "$work/orb.log"
grep -Eq "cv::ORB: ([0-9]+) keypoints; \1 of ours" "$work/orb.log" ||
  fail "orb_image: not identical to cv::ORB"
[[ -s $work/keypoints.png ]] || fail "orb_image wrote no keypoints.png"

# A bad input is one line and exit code 2.
set +e
"${preload[@]}" "$work/examples/kfusion_tum" "$work/nowhere" "$work/x.ply" >/dev/null 2>"$work/bad.log"
rc=$?
set -e
[[ $rc -eq 2 ]] || fail "kfusion_tum on a missing folder exited $rc, expected 2"
grep -q "nowhere/depth.txt: cannot be read" "$work/bad.log" || fail "unexpected error: $(cat "$work/bad.log")"

module=$(find "$prefix" -name 'vkslam*.so' -path '*-packages*' | head -1)
if [[ -z $module ]]; then
  echo "install test: no Python module installed (pybind11-dev missing); skipping its check"
else
  PYTHONPATH=$(dirname "$module") "${python_preload[@]}" /usr/bin/python3 - "$prefix" <<'PY'
import os, sys
import numpy as np
import vkslam
prefix = os.path.realpath(sys.argv[1])
assert os.path.realpath(vkslam.__file__).startswith(prefix), vkslam.__file__
assert os.path.realpath(vkslam.shader_dir()).startswith(prefix), vkslam.shader_dir()
context = vkslam.Context()
orb = vkslam.OrbExtractor(context, 160, 120)
keypoints, descriptors = orb.detect_and_compute(
    (np.random.default_rng(1).random((120, 160)) * 255).astype(np.uint8))
assert descriptors.shape == (len(keypoints), 32) and len(keypoints) > 0
# The shipped person network is found beside the installed shaders.
segmentation = vkslam.Segmenter(context, "builtin:person").segment(np.zeros((48, 80, 3), np.uint8))
assert segmentation["classes"].shape == (48, 80), segmentation["classes"].shape
assert context.validation_messages == 0, context.validation_messages
print("installed Python module:", vkslam.__file__, len(keypoints), "keypoints")
PY
fi
echo "install test: installed, relocated, examples built and run against $prefix in ${SECONDS} s"
