# A project that uses an installed asymbot (.ci/run builds it against a temporary prefix):
# find_package, then the shared and the static target; the static one also links the 10 kHz
# loop of examples/c/control_loop.c.
cmake_minimum_required(VERSION 3.16)
project(asymbot_consumer LANGUAGES C CXX)
set(CMAKE_C_STANDARD 11)
set(CMAKE_CXX_STANDARD 17)
find_package(asymbot 0.1 REQUIRED)
add_executable(consumer_cpp consumer.cpp)
target_link_libraries(consumer_cpp PRIVATE asymbot::asymbot)
add_executable(consumer_c_static consumer.c)
target_link_libraries(consumer_c_static PRIVATE asymbot::asymbot_static)
add_executable(control_loop ../../../examples/c/control_loop.c)
target_link_libraries(control_loop PRIVATE asymbot::asymbot_static)
