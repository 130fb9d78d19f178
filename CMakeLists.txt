cmake_minimum_required(VERSION 3.25)
project(dockmpc VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(DOCKMPC_BUILD_TESTS "Build the test suite" ON)
option(DOCKMPC_BUILD_BENCHMARKS "Build the benchmarks" ON)

find_package(Eigen3 3.4 REQUIRED CONFIG)
find_package(nlohmann_json 3.10 REQUIRED CONFIG)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)

add_library(dockmpc
  src/closed_loop.cpp
  src/collocation.cpp
  src/controller.cpp
  src/problem.cpp
  src/region.cpp
  src/vessel.cpp
  src/scenario.cpp
  src/simulator.cpp
  src/solver.cpp
  src/warm_start.cpp
  src/ipopt/ipopt_adapter.cpp
)
add_library(dockmpc::dockmpc ALIAS dockmpc)
target_include_directories(dockmpc
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(dockmpc PUBLIC Eigen3::Eigen PRIVATE PkgConfig::IPOPT nlohmann_json::nlohmann_json)
target_compile_options(dockmpc PRIVATE -Wall -Wextra)
set_target_properties(dockmpc PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_executable(dockmpc_cli src/cli/main.cpp)
target_link_libraries(dockmpc_cli PRIVATE dockmpc nlohmann_json::nlohmann_json)
target_include_directories(dockmpc_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
set_target_properties(dockmpc_cli PROPERTIES OUTPUT_NAME dockmpc)

if(DOCKMPC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
