# A project that uses an installed raylab: cmake -S examples/embed -B b -DCMAKE_PREFIX_PATH=<raylab prefix>
cmake_minimum_required(VERSION 3.22)
project(raylab_embed_example LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(raylab 0.1 REQUIRED)
add_executable(raylab-embed-example main.cpp)
target_link_libraries(raylab-embed-example PRIVATE raylab::raylab)
