# One test executable per folder (mirroring src/), each test case a ctest entry. Every test runs
# with Vulkan validation and synchronization validation on; any validation message fails it.
include(GoogleTest)

add_library(vkslam_test_support STATIC support/cli.cpp support/main.cpp)
target_include_directories(vkslam_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(vkslam_test_support PUBLIC vkslam_util GTest::gtest GTest::gmock)
target_compile_definitions(vkslam_test_support PUBLIC
  VKSLAM_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
  VKSLAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/support/vulkan.cpp)
  add_library(vkslam_test_vulkan STATIC support/vulkan.cpp)
  target_link_libraries(vkslam_test_vulkan PUBLIC vkslam_test_support vkslam_vk)
endif()

vkslam_add_shaders(vkslam_test_shaders ${CMAKE_CURRENT_SOURCE_DIR}/vk/shaders test)

# vkslam_add_test_folder(<name> <folder> <libraries>...): every *.cpp in <folder> becomes
# test_<name>, linked with the test support and <libraries>.
function(vkslam_add_test_folder name folder)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(test_${name} ${sources})
  target_link_libraries(test_${name} PRIVATE vkslam_test_support ${ARGN})
  gtest_discover_tests(test_${name}
    PROPERTIES ENVIRONMENT "VKSLAM_VALIDATION=1" TIMEOUT 300
    DISCOVERY_TIMEOUT 60)
endfunction()

vkslam_add_test_folder(util util vkslam_util)
vkslam_add_test_folder(fpga fpga vkslam_fpga)
vkslam_add_test_folder(datasets slam/datasets vkslam_datasets)
vkslam_add_test_folder(eval slam/eval vkslam_eval)
vkslam_add_test_folder(viz slam/viz vkslam_viz)
if(TARGET vkslam_test_vulkan)
  vkslam_add_test_folder(vk vk vkslam_test_vulkan)
  if(TARGET test_vk)
    add_dependencies(test_vk vkslam_test_shaders)
  endif()
  vkslam_add_test_folder(synth pipelines/synth vkslam_test_vulkan vkslam_synthetic)
  vkslam_add_test_folder(synthetic slam/synthetic vkslam_test_vulkan vkslam_synthetic)
  vkslam_add_test_folder(kfusion pipelines/kfusion vkslam_test_vulkan vkslam_kfusion)
  vkslam_add_test_folder(dense slam/dense vkslam_test_vulkan vkslam_dense vkslam_synthetic)
  vkslam_add_test_folder(orb pipelines/orb vkslam_test_vulkan vkslam_orb vkslam_synthetic)
  vkslam_add_test_folder(cnn pipelines/cnn vkslam_test_vulkan vkslam_cnn vkslam_synthetic opencv_dnn)
  vkslam_add_test_folder(dynfilter pipelines/dynfilter vkslam_test_vulkan vkslam_dynfilter
                         vkslam_synthetic)
  vkslam_add_test_folder(flow pipelines/flow vkslam_test_vulkan vkslam_flow vkslam_synthetic
                         opencv_video)
  vkslam_add_test_folder(fastslam pipelines/fastslam vkslam_test_vulkan vkslam_fastslam)
  vkslam_add_test_folder(fastslam_run slam/fastslam vkslam_test_vulkan vkslam_fastslam_run)
  vkslam_add_test_folder(features slam/features vkslam_test_vulkan vkslam_features vkslam_synthetic)
  vkslam_add_test_folder(dsslam slam/dsslam vkslam_test_vulkan vkslam_dsslam vkslam_synthetic)
endif()
# The public API through libvkslam, linked as an outside program links it.
vkslam_add_test_folder(api api vkslam::vkslam opencv_imgcodecs opencv_imgproc opencv_features2d
                       opencv_dnn)
# The Segmenter's test renders its frames with `vkslam synth`.
if(TARGET test_api)
  add_dependencies(test_api vkslam)
endif()

# The CLI tests run build/bin/vkslam as a user would.
vkslam_add_test_folder(cli cli ${OpenCV_LIBS})
if(TARGET test_cli)
  add_dependencies(test_cli vkslam vkslam_shaders)
endif()

# The build itself: a shader that does not compile fails it, naming the file and line.
add_test(NAME Build.ShaderErrorNamesFileAndLine
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DWORK_DIR=${CMAKE_BINARY_DIR}/shader-error-test
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/build/shader_error_test.cmake)

# The installed package used from outside: install, relocate, build examples/ with
# find_package(vkslam), run them and import the installed Python module.
add_test(NAME Package.InstallBuildAndRunExamples
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package/install_test.sh ${CMAKE_BINARY_DIR}
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(Package.InstallBuildAndRunExamples PROPERTIES
  ENVIRONMENT "VKSLAM_VALIDATION=1" TIMEOUT 300)

# Under VKSLAM_SANITIZE the Python module is instrumented but python3 is not: the ASan runtime has
# to be the first library in the process, so the Python tests preload it, and leak checking is
# off for them (CPython's own allocations that live until exit would be reported; our code's
# leaks are caught by the C++ tests, which run the same code with leak checking on). libstdc++ is
# preloaded after it: ASan's __cxa_throw interceptor looks for the real one when the runtime
# starts, and python3 does not load libstdc++ itself ("CHECK failed: real___cxa_throw != 0" at the
# module's first C++ exception otherwise).
set(python_sanitizer_env "")
if(VKSLAM_SANITIZE)
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so
                  OUTPUT_VARIABLE libasan OUTPUT_STRIP_TRAILING_WHITESPACE)
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libstdc++.so
                  OUTPUT_VARIABLE libstdcxx OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(python_sanitizer_env
      ";LD_PRELOAD=${libasan}:${libstdcxx};ASAN_OPTIONS=detect_leaks=0:suppressions=${PROJECT_SOURCE_DIR}/tools/sanitizers/asan.supp")
endif()

# The Python module from the build tree, as the README says: PYTHONPATH=build/python.
if(TARGET vkslam_python)
  add_test(NAME Python.Bindings
           COMMAND ${VKSLAM_PYTHON} -m unittest discover -s ${CMAKE_CURRENT_SOURCE_DIR}/python -v)
  set_tests_properties(Python.Bindings PROPERTIES
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;VKSLAM_VALIDATION=1;VKSLAM_BIN=${CMAKE_BINARY_DIR}/bin/vkslam${python_sanitizer_env}"
    TIMEOUT 300)
endif()

# The reports in a real browser: a short `vkslam demo` (fixture), then every report.html it wrote
# in headless chromium; skipped (exit 77, saying why) where chromium is not installed.
set(report_demo ${CMAKE_BINARY_DIR}/report-test/demo)
add_test(NAME Report.WriteDemo
         COMMAND ${CMAKE_BINARY_DIR}/bin/vkslam demo --frames 3 --width 160 --height 120
                 --out ${report_demo})
set_tests_properties(Report.WriteDemo PROPERTIES FIXTURES_SETUP report_demo TIMEOUT 300)
add_test(NAME Report.LoadsInHeadlessChromium
         COMMAND ${VKSLAM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/report/report_browser_test.py
                 ${report_demo} --screenshot ${CMAKE_BINARY_DIR}/report-test/report.png)
set_tests_properties(Report.LoadsInHeadlessChromium PROPERTIES
  FIXTURES_REQUIRED report_demo SKIP_RETURN_CODE 77 TIMEOUT 300)

# The Python example on the demo's TUM folder (3 frames, 160x120).
if(TARGET vkslam_python)
  add_test(NAME Python.Example
           COMMAND ${VKSLAM_PYTHON} ${PROJECT_SOURCE_DIR}/examples/python/tum_kfusion_orb.py
                   ${report_demo}/synthetic ${CMAKE_BINARY_DIR}/report-test/python-mesh.ply)
  set_tests_properties(Python.Example PROPERTIES FIXTURES_REQUIRED report_demo
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;VKSLAM_VALIDATION=1${python_sanitizer_env}"
    PASS_REGULAR_EXPRESSION "ORB: [1-9][0-9]* keypoints"
    FAIL_REGULAR_EXPRESSION "vulkan validation|Traceback" TIMEOUT 300)
endif()

# The soak (`make soak`, tools/soak) as a short smoke run: both phases, a few hundred frames, the
# live Vulkan objects must stay constant (the resident-memory limit is loose at this length).
if(TARGET vkslam_soak)
  add_test(NAME Soak.Smoke
           COMMAND ${CMAKE_BINARY_DIR}/bin/vkslam_soak --out ${CMAKE_BINARY_DIR}/soak-smoke
                   --kfusion-frames 120 --segment-frames 12 --sequence-frames 10
                   --sample-every 10 --warmup 0.5 --max-growth-mib 64)
  set_tests_properties(Soak.Smoke PROPERTIES ENVIRONMENT "VKSLAM_VALIDATION=1"
    PASS_REGULAR_EXPRESSION "kfusion: FLAT.*segment: FLAT" TIMEOUT 300)
endif()
