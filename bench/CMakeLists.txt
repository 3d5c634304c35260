# Google Benchmark programs (not run by ctest). Each pits uvs against its peer
# in the same binary and prints peer/uvs time ratios at the end.
add_library(uvs_bench_main STATIC bench_main.cpp)
uvs_target_defaults(uvs_bench_main)
target_link_libraries(uvs_bench_main PUBLIC benchmark::benchmark)

add_executable(bench_camera bench_camera.cpp)
uvs_target_defaults(bench_camera)
target_link_libraries(bench_camera PRIVATE uvs::camera uvs_bench_main opencv_core opencv_calib3d opencv_ccalib)

add_executable(bench_ibvs bench_ibvs.cpp)
uvs_target_defaults(bench_ibvs)
target_link_libraries(bench_ibvs PRIVATE uvs::servo uvs_bench_main visp_core visp_visual_features visp_vs)

add_executable(bench_planning bench_planning.cpp)
uvs_target_defaults(bench_planning)
target_link_libraries(bench_planning PRIVATE uvs::experiments uvs_bench_main)

add_executable(bench_homography bench_homography.cpp)
uvs_target_defaults(bench_homography)
target_link_libraries(bench_homography PRIVATE uvs::homography uvs_bench_main opencv_core opencv_calib3d)

add_executable(bench_projective bench_projective.cpp)
uvs_target_defaults(bench_projective)
target_link_libraries(bench_projective PRIVATE uvs::experiments uvs_bench_main visp_core visp_robot visp_visual_features visp_vs)

add_executable(bench_imaging bench_imaging.cpp)
uvs_target_defaults(bench_imaging)
target_link_libraries(bench_imaging PRIVATE uvs::experiments uvs::imaging uvs::servo uvs_bench_main visp_core visp_robot)
target_compile_definitions(bench_imaging PRIVATE UVS_EXAMPLES="${PROJECT_SOURCE_DIR}/examples")
