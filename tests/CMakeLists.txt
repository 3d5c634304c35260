include(GoogleTest)
# A sanitizer build runs several times slower.
if(UVS_SANITIZE)
  set(UVS_TEST_TIMEOUT 900)
else()
  set(UVS_TEST_TIMEOUT 120)
endif()

# uvs_add_test(<name> SOURCES ... DEPS ...): one GoogleTest executable, tests discovered by ctest.
function(uvs_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  uvs_target_defaults(${name})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT ${UVS_TEST_TIMEOUT})
endfunction()

uvs_add_test(test_camera SOURCES camera/test_unified_camera.cpp camera/test_central_camera.cpp camera/test_opencv_pinhole.cpp
  DEPS uvs::camera visp_core opencv_core opencv_calib3d opencv_ccalib)
uvs_add_test(test_servo SOURCES servo/test_feature_point_unified.cpp servo/test_ibvs_law.cpp servo/test_broyden_jacobian.cpp
  servo/test_ibvs_controller.cpp servo/test_fault_handling.cpp
  DEPS uvs::servo uvs::sim visp_robot)
uvs_add_test(test_experiments SOURCES experiments/test_scenario.cpp experiments/test_ibvs_simulation.cpp
  experiments/test_plan_simulation.cpp experiments/test_homography_simulation.cpp experiments/test_faults_simulation.cpp
  experiments/test_photo_plan_tags.cpp
  DEPS uvs::experiments yaml-cpp)
if(UVS_BUILD_APPS)
  uvs_add_test(test_app SOURCES apps/test_uvs_app.cpp DEPS nlohmann_json::nlohmann_json opencv_core opencv_calib3d
    opencv_imgproc opencv_imgcodecs)
  target_compile_definitions(test_app PRIVATE UVS_EXE="$<TARGET_FILE:uvs_app>"
                                              UVS_EXAMPLES="${PROJECT_SOURCE_DIR}/examples"
                                              UVS_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data")
  add_dependencies(test_app uvs_app)
endif()

# find_package(uvs) from an installed tree, in a downstream project that builds the example programs of
# examples/cpp. A sanitizer build skips it: the downstream project would need the same instrumentation.
if(UVS_SANITIZE)
  message(STATUS "uvs: downstream_find_package skipped (sanitizer build; the installed package is tested without)")
else()
  add_test(NAME downstream_find_package
    COMMAND ${CMAKE_COMMAND} -DUVS_BUILD_DIR=${PROJECT_BINARY_DIR} -DUVS_SOURCE_DIR=${PROJECT_SOURCE_DIR}
            -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/downstream-work -DGENERATOR=${CMAKE_GENERATOR}
            "-DPYTHON=$<$<TARGET_EXISTS:uvs_python>:${Python_EXECUTABLE}>" -DPYTHON_DIR=${UVS_PYTHON_INSTALL_DIR}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/downstream/run_downstream.cmake)
  set_tests_properties(downstream_find_package PROPERTIES TIMEOUT 300)
endif()

# The API reference builds without a warning (docs/Doxyfile, Debian's doxygen).
find_program(UVS_DOXYGEN doxygen)
if(UVS_DOXYGEN)
  add_test(NAME docs_doxygen_without_warnings
    COMMAND ${CMAKE_COMMAND} -DDOXYGEN=${UVS_DOXYGEN} -DUVS_SOURCE_DIR=${PROJECT_SOURCE_DIR}
            -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/doxygen-work -P ${CMAKE_CURRENT_SOURCE_DIR}/docs/run_doxygen.cmake)
else()
  message(STATUS "uvs: docs_doxygen_without_warnings skipped (no doxygen; scripts/install-deps.sh installs it)")
endif()

# Functions of one job: none in src/ or apps/ longer than 100 lines (scripts/function-lengths.py).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME style_functions_at_most_100_lines
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/function-lengths.py --max 100 src apps
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
else()
  message(STATUS "uvs: style_functions_at_most_100_lines skipped (no python3; scripts/install-deps.sh installs it)")
endif()

uvs_add_test(test_arm SOURCES arm/test_arm_servo_controller.cpp arm/test_arm_fault_handling.cpp DEPS uvs::arm uvs::sim)

uvs_add_test(test_io SOURCES io/test_projective_model_file.cpp io/test_camera_files.cpp io/test_opencv_calibration_files.cpp
  DEPS uvs::io uvs::experiments opencv_core opencv_calib3d opencv_ccalib visp_core)
target_compile_definitions(test_io PRIVATE UVS_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data")

uvs_add_test(test_planning SOURCES planning/test_polynomial_path.cpp planning/test_planner.cpp planning/test_robust_certificate.cpp
  planning/test_two_view_planner.cpp planning/test_planar_ambiguity.cpp planning/test_real_fisheye_board.cpp
  planning/test_wide_view.cpp
  DEPS uvs::planning uvs::sim opencv_core opencv_calib3d opencv_ccalib)
target_compile_definitions(test_planning PRIVATE UVS_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data")
uvs_add_test(test_geometry SOURCES geometry/test_two_view.cpp geometry/test_two_view_bearings.cpp geometry/test_two_view_bundle.cpp geometry/test_model_bundle.cpp
                            geometry/test_two_view_calibration.cpp DEPS uvs::geometry)
uvs_add_test(test_homography SOURCES homography/test_homography.cpp homography/test_visibility_evidence.cpp
  DEPS uvs::homography visp_vs opencv_core opencv_calib3d)
uvs_add_test(test_projective SOURCES projective/test_projective_geometry.cpp projective/test_projective_kinematics.cpp
  projective/test_calibration.cpp projective/test_projective_servo.cpp projective/test_servo_baselines.cpp
  projective/test_metric_upgrade.cpp
  DEPS uvs::projective uvs::experiments)

uvs_add_test(test_study SOURCES study/test_study.cpp DEPS uvs::study)

uvs_add_test(test_imaging SOURCES imaging/test_imaging.cpp
  DEPS uvs::imaging uvs::io opencv_core opencv_ccalib)
uvs_add_test(test_real_photos SOURCES imaging/test_real_photos.cpp
  DEPS uvs::imaging uvs::io uvs::planning uvs::projective uvs::homography opencv_core opencv_calib3d opencv_aruco
       visp_blob)
target_compile_definitions(test_real_photos PRIVATE UVS_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data")

# Every public options struct refuses a bad value with a message naming the field.
uvs_add_test(test_options SOURCES common/test_options.cpp DEPS uvs::uvs)
