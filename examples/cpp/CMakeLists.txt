# The C++ examples, built against the installed C API (scripts/install-capi):
#
#     cmake -S examples/cpp -B build -DCMAKE_PREFIX_PATH=/usr/local && cmake --build build
cmake_minimum_required(VERSION 3.16)
project(multipoint_examples LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

find_package(multipoint 0.1 REQUIRED)

add_executable(ros2_control_style ros2_control_style.cpp)
target_link_libraries(ros2_control_style multipoint::multipoint)

add_executable(franka_style franka_style.cpp)
target_link_libraries(franka_style multipoint::static)

foreach(example ros2_control_style franka_style)
  target_compile_options(${example} PRIVATE -Wall -Wextra -Wpedantic -Werror)
endforeach()
