# A tiny project that uses an installed dockmpc the way another controller would.
cmake_minimum_required(VERSION 3.25)
project(dockmpc_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(dockmpc CONFIG REQUIRED)
add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE dockmpc::dockmpc)
