# Installs the uvs build tree into a scratch prefix, then configures, builds and runs
# - the README's library example (compiled and linked as printed),
# - a tiny downstream project (tests/downstream) that links one layer alone and every layer, and
# - the example programs of examples/cpp, as a user's project would build them: the IBVS controller on a
#   user-defined robot (the light interface), and the projective servo on a user-defined arm with a model file written by the
#   installed `uvs projective calibrate`.
file(REMOVE_RECURSE ${WORK_DIR})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${UVS_BUILD_DIR} --prefix ${WORK_DIR}/prefix
                RESULT_VARIABLE rc OUTPUT_QUIET)
if(rc)
  message(FATAL_ERROR "cmake --install failed (${rc})")
endif()
if(NOT EXISTS ${WORK_DIR}/prefix/bin/uvs)
  message(FATAL_ERROR "the uvs program was not installed")
endif()

function(build_project name source_dir)
  execute_process(COMMAND ${CMAKE_COMMAND} -S ${source_dir} -B ${WORK_DIR}/${name} -G ${GENERATOR}
                          -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix -DCMAKE_BUILD_TYPE=Release
                  RESULT_VARIABLE rc OUTPUT_QUIET)
  if(rc)
    message(FATAL_ERROR "configuring ${name} failed (${rc})")
  endif()
  execute_process(COMMAND ${CMAKE_COMMAND} --build ${WORK_DIR}/${name} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(rc)
    message(FATAL_ERROR "building ${name} failed (${rc}): ${out} ${err}")
  endif()
endfunction()

function(run_program)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err WORKING_DIRECTORY ${WORK_DIR})
  if(rc)
    message(FATAL_ERROR "${ARGN} failed (${rc}): ${out} ${err}")
  endif()
  message(STATUS "${out}")
endfunction()

# The README's library example, as it is printed: its first C++ block after "## Use it as a library",
# compiled and linked against the installed package.
file(READ ${UVS_SOURCE_DIR}/README.md readme)
string(FIND "${readme}" "## Use it as a library" at)
string(SUBSTRING "${readme}" ${at} -1 readme)
string(FIND "${readme}" "```cpp\n" begin)
string(FIND "${readme}" "\n```\n" end)
if(at LESS 0 OR begin LESS 0 OR end LESS begin)
  message(FATAL_ERROR "README.md: no C++ block after '## Use it as a library'")
endif()
math(EXPR begin "${begin} + 7")
math(EXPR length "${end} - ${begin} + 1")
string(SUBSTRING "${readme}" ${begin} ${length} snippet)
file(WRITE ${WORK_DIR}/readme-src/readme_example.cpp "${snippet}\nint main() { return 0; }\n")
file(WRITE ${WORK_DIR}/readme-src/CMakeLists.txt
     "cmake_minimum_required(VERSION 3.22)\nproject(readme_example LANGUAGES CXX)\nset(CMAKE_CXX_STANDARD 17)\n"
     "find_package(uvs 0.1 REQUIRED)\nadd_executable(readme_example readme_example.cpp)\n"
     "target_link_libraries(readme_example PRIVATE uvs::planning uvs::servo)\n")
build_project(readme ${WORK_DIR}/readme-src)

build_project(downstream ${UVS_SOURCE_DIR}/tests/downstream)
run_program(${WORK_DIR}/downstream/camera_only)
run_program(${WORK_DIR}/downstream/full)

build_project(examples ${UVS_SOURCE_DIR}/examples/cpp)
run_program(${WORK_DIR}/examples/ibvs_my_robot)
run_program(${WORK_DIR}/examples/plan_my_robot)
run_program(${WORK_DIR}/prefix/bin/uvs projective calibrate --out ${WORK_DIR}/calibration -q)
run_program(${WORK_DIR}/examples/projective_servo_my_arm ${WORK_DIR}/calibration/model.json)

# The Python module from the installed prefix (when it was built): `import uvs` with the prefix's package on
# PYTHONPATH, the package found there (not the build tree's), a projection against the unified model's closed
# form, and the installed program found beside it.
if(PYTHON)
  set(site ${WORK_DIR}/prefix/${PYTHON_DIR}/..)
  get_filename_component(site ${site} ABSOLUTE)
  set(check [=[
import pathlib, sys
import numpy as np
import uvs
prefix = pathlib.Path(sys.argv[1]).resolve()
assert pathlib.Path(uvs.__file__).resolve().is_relative_to(prefix), uvs.__file__
X = np.array([[0.2, -0.1, 0.5]])
p, valid = uvs.UnifiedCamera(400, 410, 400, 300, 0.8, 800, 600).project(X)
r = np.linalg.norm(X[0]); m = X[0, :2] / (X[0, 2] + 0.8 * r)
assert valid[0] and np.allclose(p[0], [400 * m[0] + 400, 410 * m[1] + 300], atol=1e-9), p
assert pathlib.Path(uvs.uvs_program()).resolve() == prefix / "bin" / "uvs", uvs.uvs_program()
print("import uvs from", pathlib.Path(uvs.__file__).parent)
]=])
  file(WRITE ${WORK_DIR}/python_check.py "${check}")
  execute_process(COMMAND ${CMAKE_COMMAND} -E env --unset=UVS_EXE PYTHONPATH=${site} ${PYTHON} ${WORK_DIR}/python_check.py ${WORK_DIR}/prefix
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err WORKING_DIRECTORY ${WORK_DIR})
  if(rc)
    message(FATAL_ERROR "import uvs from the installed prefix failed (${rc}): ${out} ${err}")
  endif()
  message(STATUS "${out}")
endif()
