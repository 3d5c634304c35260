# All find_package calls of uvs. ViSP's config rewrites CMAKE_CXX_STANDARD and
# appends -fopenmp -fPIC to CMAKE_CXX_FLAGS; we save and restore the global
# state around it and set the standard per target instead (uvs_add_library).
foreach(v CMAKE_CXX_FLAGS CMAKE_CXX_FLAGS_DEBUG CMAKE_CXX_FLAGS_RELEASE CMAKE_CXX_STANDARD
          CMAKE_CXX_STANDARD_REQUIRED CMAKE_CXX_EXTENSIONS)
  set(_uvs_defined_${v} FALSE)
  if(DEFINED ${v})
    set(_uvs_defined_${v} TRUE)
  endif()
  set(_uvs_saved_${v} "${${v}}")
endforeach()
find_package(VISP 3.5 REQUIRED COMPONENTS visp_core visp_vision visp_visual_features visp_vs visp_robot visp_blob visp_detection visp_io)
foreach(v CMAKE_CXX_FLAGS CMAKE_CXX_FLAGS_DEBUG CMAKE_CXX_FLAGS_RELEASE CMAKE_CXX_STANDARD
          CMAKE_CXX_STANDARD_REQUIRED CMAKE_CXX_EXTENSIONS)
  if(_uvs_defined_${v})
    set(${v} "${_uvs_saved_${v}}")
  else()
    unset(${v})
  endif()
endforeach()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(MathGL2 REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core calib3d imgproc imgcodecs videoio)
find_package(NLopt 2.7 REQUIRED)
find_package(Ceres 2.1 REQUIRED)
if(UVS_BUILD_APPS)
  find_package(CLI11 2.1 REQUIRED)
endif()
if(UVS_BUILD_TESTS OR UVS_BUILD_BENCHMARKS)
  find_package(OpenCV 4 REQUIRED COMPONENTS core calib3d imgproc imgcodecs videoio ccalib)  # ccalib: cv::omnidir, a reference
endif()
if(UVS_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(UVS_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# The Python module: Debian's interpreter (its numpy, pytest and cv2 packages), pybind11 2.10. A sanitizer build
# skips it (the interpreter is not instrumented).
if(UVS_BUILD_PYTHON AND NOT UVS_SANITIZE)
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python interpreter of the module")
  endif()
  set(PYBIND11_FINDPYTHON ON)
  find_package(Python 3.9 COMPONENTS Interpreter Development.Module)
  find_package(pybind11 2.10 CONFIG QUIET)
  if(NOT pybind11_FOUND)
    message(STATUS "uvs: the Python module is skipped (no pybind11; scripts/install-deps.sh installs pybind11-dev)")
  endif()
  set(UVS_PYTHON_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages/uvs
      CACHE STRING "Where the Python package is installed (relative to the prefix)")
endif()
