# The Python module `uvs` (pybind11): the public C++ API, NumPy-first. Built into ${CMAKE_BINARY_DIR}/python
# (PYTHONPATH=build/python imports it from the build tree) and installed beside the interpreter's packages
# under the prefix (lib/pythonX.Y/dist-packages/uvs).
pybind11_add_module(uvs_python MODULE
  src/module.cpp src/bind_camera.cpp src/bind_servo.cpp src/bind_planning.cpp src/bind_homography.cpp src/bind_arm.cpp
  src/bind_imaging.cpp)
set_target_properties(uvs_python PROPERTIES OUTPUT_NAME _uvs LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/uvs
                                            CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
target_compile_options(uvs_python PRIVATE ${UVS_WARNING_FLAGS})
target_link_libraries(uvs_python PRIVATE uvs::camera uvs::servo uvs::planning uvs::homography uvs::arm uvs::io uvs::sim
  uvs::imaging)

# The package's Python files beside the extension, so that the build tree imports as the installed package.
file(GLOB UVS_PYTHON_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/uvs/*.py)
foreach(f ${UVS_PYTHON_FILES})
  get_filename_component(name ${f} NAME)
  configure_file(${f} ${CMAKE_BINARY_DIR}/python/uvs/${name} COPYONLY)
endforeach()

install(TARGETS uvs_python LIBRARY DESTINATION ${UVS_PYTHON_INSTALL_DIR})
install(FILES ${UVS_PYTHON_FILES} DESTINATION ${UVS_PYTHON_INSTALL_DIR})

# The pytest suites, one ctest each, on the build tree's package (the README's test command runs them).
if(UVS_BUILD_TESTS)
  file(GLOB UVS_PYTESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
  foreach(t ${UVS_PYTESTS})
    get_filename_component(name ${t} NAME_WE)
    add_test(NAME python.${name} COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${t}
             WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/tests)
    set(env "PYTHONPATH=${CMAKE_BINARY_DIR}/python" "UVS_EXAMPLES=${PROJECT_SOURCE_DIR}/examples")
    if(TARGET uvs_app)
      list(APPEND env "UVS_EXE=$<TARGET_FILE:uvs_app>")
    endif()
    set_tests_properties(python.${name} PROPERTIES ENVIRONMENT "${env}" TIMEOUT 300)
  endforeach()
endif()
