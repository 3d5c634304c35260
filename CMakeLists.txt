cmake_minimum_required(VERSION 3.22)
project(uvs VERSION 0.1.0 DESCRIPTION "Visual servoing for unified-model cameras" LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(UVS_BUILD_APPS "Build the uvs command-line program" ON)
option(UVS_BUILD_TESTS "Build the GoogleTest suite (ctest)" ON)
option(UVS_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(UVS_WARNINGS_AS_ERRORS "Treat compiler warnings in uvs code as errors" OFF)
option(UVS_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer (tests; slower)" OFF)
option(UVS_BUILD_PYTHON "Build the Python module uvs (pybind11), when pybind11 is found" ON)
if(UVS_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(GNUInstallDirs)
include(uvsDependencies)   # find_package calls, shielding our flags from ViSP's
include(uvsTargets)        # uvs_add_library()

add_subdirectory(src)
if(UVS_BUILD_APPS)
  add_subdirectory(apps)
endif()
if(UVS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(UVS_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(UVS_BUILD_PYTHON AND pybind11_FOUND)
  add_subdirectory(python)
endif()

# --- installation and CMake package -----------------------------------------
include(CMakePackageConfigHelpers)
install(DIRECTORY include/uvs DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT uvsTargets NAMESPACE uvs:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/uvs)
configure_package_config_file(cmake/uvsConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/uvsConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/uvs)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/uvsConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/uvsConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/uvsConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/uvs)
