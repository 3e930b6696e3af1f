# `cmake --install build --prefix <prefix>`: libvkslam with its public headers and CMake package,
# the vkslam command, the compiled shaders, the Python module (where built) and the examples.
include(CMakePackageConfigHelpers)
set(VKSLAM_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/vkslam)

install(TARGETS vkslam_library EXPORT vkslamTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/vkslam DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${PROJECT_BINARY_DIR}/include/vkslam/version.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/vkslam)
install(TARGETS vkslam RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The pipelines' shaders; the runtime tests' own shaders (test/) stay in the build tree.
install(DIRECTORY ${VKSLAM_SHADER_OUTPUT_DIR}/ DESTINATION ${VKSLAM_SHADER_SUBDIR}
        PATTERN test EXCLUDE)
install(DIRECTORY ${CMAKE_BINARY_DIR}/${VKSLAM_MODEL_SUBDIR}/ DESTINATION ${VKSLAM_MODEL_SUBDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/examples/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/examples)

install(EXPORT vkslamTargets NAMESPACE vkslam:: DESTINATION ${VKSLAM_CMAKE_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/vkslamConfig.cmake.in
  ${PROJECT_BINARY_DIR}/vkslamConfig.cmake INSTALL_DESTINATION ${VKSLAM_CMAKE_DIR}
  PATH_VARS VKSLAM_SHADER_SUBDIR CMAKE_INSTALL_BINDIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/vkslamConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/vkslamConfig.cmake ${PROJECT_BINARY_DIR}/vkslamConfigVersion.cmake
        DESTINATION ${VKSLAM_CMAKE_DIR})
