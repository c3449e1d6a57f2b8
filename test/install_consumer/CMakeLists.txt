# A project outside cacti that uses an installed cacti through find_package(cacti).
cmake_minimum_required(VERSION 3.16)
project(cacti_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(cacti 0.1 REQUIRED)
add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE cacti::opencv_cacti)
