# Programs that use uvs as an installed package, as a user's project would:
#   cmake -S examples/cpp -B build-examples -DCMAKE_PREFIX_PATH=<uvs install prefix> && cmake --build build-examples
cmake_minimum_required(VERSION 3.22)
project(uvs_examples LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(uvs 0.1 REQUIRED)

# The unified IBVS controller driving a vpRobot this program defines.
add_executable(ibvs_my_robot ibvs_my_robot.cpp)
target_link_libraries(ibvs_my_robot PRIVATE uvs::servo)

# The projective servo controller driving an arm interface this program defines, from a model file.
add_executable(projective_servo_my_arm projective_servo_my_arm.cpp)
target_link_libraries(projective_servo_my_arm PRIVATE uvs::arm uvs::io uvs::sim)

# The main job: two measured images, plan or decline, then the planned image trajectory tracked by IBVS, on a
# vpRobot and a tracker this program defines.
add_executable(plan_my_robot plan_my_robot.cpp)
target_link_libraries(plan_my_robot PRIVATE uvs::planning uvs::servo)
