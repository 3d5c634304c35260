cmake_minimum_required(VERSION 3.22)
project(uvs_downstream LANGUAGES CXX)
find_package(uvs 0.1 REQUIRED)
# Only the camera layer: links neither the simulator nor the report libraries.
add_executable(camera_only camera_only.cpp)
target_link_libraries(camera_only PRIVATE uvs::camera)
add_executable(full full.cpp)
target_link_libraries(full PRIVATE uvs::uvs)
