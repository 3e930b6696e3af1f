# The Python module `vkslam` (pybind11 over libvkslam's public API): build/python/vkslam.*.so,
# used with PYTHONPATH=build/python; installed into <prefix>/${VKSLAM_PYTHON_INSTALL_DIR}.
# One binding file per public header; each registers itself (binding.hpp), so a new front type is
# one more file here.
set(VKSLAM_PYTHON /usr/bin/python3 CACHE FILEPATH "The Python the module is built for")
set(VKSLAM_PYTHON_INSTALL_DIR lib/python3/dist-packages CACHE STRING
    "Where `cmake --install` puts the Python module, relative to the prefix")
if(EXISTS ${VKSLAM_PYTHON})
  set(Python_EXECUTABLE ${VKSLAM_PYTHON})
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python COMPONENTS Interpreter Development.Module QUIET)
find_package(pybind11 CONFIG QUIET)
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  message(STATUS "vkslam: no Python module (needs pybind11-dev and python3-dev; scripts/bootstrap installs them)")
  return()
endif()

file(GLOB binding_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
pybind11_add_module(vkslam_python ${binding_sources})
set_target_properties(vkslam_python PROPERTIES OUTPUT_NAME vkslam
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
target_link_libraries(vkslam_python PRIVATE vkslam::vkslam)
# Installed, the module finds libvkslam by a path relative to itself.
file(RELATIVE_PATH module_to_lib /${VKSLAM_PYTHON_INSTALL_DIR} /${CMAKE_INSTALL_LIBDIR})
set_target_properties(vkslam_python PROPERTIES INSTALL_RPATH "$ORIGIN/${module_to_lib}")
install(TARGETS vkslam_python LIBRARY DESTINATION ${VKSLAM_PYTHON_INSTALL_DIR})
set(VKSLAM_PYTHON_MODULE_BUILT ON PARENT_SCOPE)
