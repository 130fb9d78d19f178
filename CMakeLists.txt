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
# A second build for CI: AddressSanitizer and UndefinedBehaviorSanitizer on everything built
# here, no recovery (the first finding fails the test).
option(DOCKMPC_SANITIZE "Build with -fsanitize=address,undefined" OFF)
if(DOCKMPC_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined -fno-sanitize-recover=all)
endif()
# The libFuzzer build (clang only): everything instrumented for coverage and the sanitizers;
# tests/fuzz adds the fuzz targets. CI builds it apart, without the test suite.
option(DOCKMPC_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
if(DOCKMPC_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "DOCKMPC_FUZZ needs clang (cmake -DCMAKE_CXX_COMPILER=clang++), got ${CMAKE_CXX_COMPILER_ID}")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED CONFIG)
find_package(nlohmann_json 3.10 REQUIRED CONFIG)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
find_package(PROJ REQUIRED CONFIG)
include(cmake/dockmpcUmfpack.cmake)

# The model alone, header-only: the vessel model BasicVesselModel<Scalar> with T(alpha) and its
# analytic derivatives, and the collocation scheme (include/dockmpc/model). Needs Eigen only,
# so another optimiser can embed it without Ipopt, UMFPACK or PROJ.
add_library(dockmpc_model INTERFACE)
add_library(dockmpc::model ALIAS dockmpc_model)
target_include_directories(dockmpc_model
  INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(dockmpc_model INTERFACE Eigen3::Eigen)
target_compile_features(dockmpc_model INTERFACE cxx_std_20)
# Instruction-set flags (e.g. "-mavx2;-mfma") belong here, not in CMAKE_CXX_FLAGS: on the model's
# target they reach the library and every consumer of the installed package, which must compile
# Eigen's types as the library did (Eigen aligns its fixed-size types for AVX with AVX: a library
# built with -mavx2 in CMAKE_CXX_FLAGS and a consumer without it corrupt each other's heap; the
# installed-package test measured "double free or corruption").
set(DOCKMPC_ARCH_FLAGS "" CACHE STRING "Instruction-set flags for dockmpc and its consumers, e.g. -mavx2;-mfma")
target_compile_options(dockmpc_model INTERFACE ${DOCKMPC_ARCH_FLAGS})

add_library(dockmpc
  src/closed_loop.cpp
  src/braking_stop.cpp
  src/fault_stop_sweep.cpp
  src/controller.cpp
  src/problem.cpp
  src/region.cpp
  src/scenario.cpp
  src/simulator.cpp
  src/solver.cpp
  src/warm_start.cpp
  src/backend/riccati_backend.cpp
  src/ipopt/ipopt_adapter.cpp
  src/ipopt/ipopt_backend.cpp
  src/ipm/interior_point.cpp
  src/ipm/barrier_update.cpp
  src/ipm/initial_point.cpp
  src/ipm/riccati_kkt.cpp
  src/sensitivity/kkt_sensitivity.cpp
  src/estimation/disturbance_estimator.cpp
  src/io/json_reader.cpp
  src/io/geojson_land.cpp
  src/regions/geometry.cpp
  src/regions/safe_region.cpp
  src/regions/range_sensor.cpp
  src/regions/corridor.cpp
  src/regions/route.cpp
  src/regions/region_planner.cpp
)
add_library(dockmpc::dockmpc ALIAS dockmpc)
target_include_directories(dockmpc
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(dockmpc PUBLIC dockmpc_model PRIVATE PkgConfig::IPOPT dockmpc::umfpack nlohmann_json::nlohmann_json PROJ::proj)
target_compile_options(dockmpc PRIVATE -Wall -Wextra)
set_target_properties(dockmpc PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The default scenario (Trondheim) is embedded in the program, so `dockmpc dock` needs no file;
# an edit of the file re-runs the configuration, so the program never flies a stale copy.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS data/trondheim.json)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/data/trondheim.json DOCKMPC_DEFAULT_SCENARIO_JSON)
configure_file(src/cli/default_scenario.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/default_scenario.hpp @ONLY)
include(GNUInstallDirs)
# The program's parts other than main(), as a library for its tests and fuzz targets.
add_library(dockmpc_cli_core STATIC
  src/cli/campaign.cpp
  src/cli/command_line.cpp
  src/cli/log_files.cpp
  src/cli/output_files.cpp
  src/cli/plotting.cpp
  src/cli/report.cpp
)
target_include_directories(dockmpc_cli_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(dockmpc_cli_core PUBLIC dockmpc nlohmann_json::nlohmann_json)
target_compile_options(dockmpc_cli_core PRIVATE -Wall -Wextra)
target_compile_definitions(dockmpc_cli_core PRIVATE
  DOCKMPC_SOURCE_SCRIPTS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/scripts"
  DOCKMPC_INSTALLED_SCRIPTS_DIR="${CMAKE_INSTALL_FULL_DATADIR}/dockmpc")
add_executable(dockmpc_cli src/cli/main.cpp)
target_include_directories(dockmpc_cli PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(dockmpc_cli PRIVATE dockmpc_cli_core)
target_compile_options(dockmpc_cli PRIVATE -Wall -Wextra)
set_target_properties(dockmpc_cli PROPERTIES OUTPUT_NAME dockmpc)

add_subdirectory(examples)

# The Python module (python/, docs/python.md), by default wherever Python's headers and pybind11
# are found. Debian's /usr/bin/python3 is the interpreter with numpy and pytest; another python3
# first on PATH may lack them, so it is the default (-DPython_EXECUTABLE=... chooses another).
# Not with the sanitizers: an instrumented module does not load into an uninstrumented interpreter.
option(DOCKMPC_BUILD_PYTHON "Build the Python module where python3-dev and pybind11-dev are found" ON)
if(DOCKMPC_BUILD_PYTHON AND NOT DOCKMPC_SANITIZE)
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python 3 COMPONENTS Interpreter Development.Module)
  find_package(pybind11 2.10 CONFIG QUIET)
  if(Python_FOUND AND pybind11_FOUND)
    set_target_properties(dockmpc dockmpc_cli_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
    pybind11_add_module(dockmpc_python python/dockmpc_module.cpp)
    target_link_libraries(dockmpc_python PRIVATE dockmpc_cli_core)
    set_target_properties(dockmpc_python PROPERTIES OUTPUT_NAME dockmpc
      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/python)
    configure_file(python/dockmpc.pyi ${CMAKE_CURRENT_BINARY_DIR}/python/dockmpc.pyi COPYONLY)
    # Under the install prefix where Debian's interpreter looks (/usr/local/lib/python3.11/dist-packages).
    set(DOCKMPC_PYTHON_INSTALL_DIR "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages"
      CACHE STRING "Where cmake --install puts the Python module, relative to the prefix")
    install(TARGETS dockmpc_python LIBRARY DESTINATION ${DOCKMPC_PYTHON_INSTALL_DIR})
    install(FILES python/dockmpc.pyi DESTINATION ${DOCKMPC_PYTHON_INSTALL_DIR})
  else()
    message(STATUS "dockmpc: no Python module (python3-dev or pybind11-dev not found)")
  endif()
endif()

if(DOCKMPC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
elseif(DOCKMPC_FUZZ)
  enable_testing()
  add_subdirectory(tests/fuzz)
endif()

# Installation and the CMake package: find_package(dockmpc CONFIG REQUIRED) gives dockmpc::dockmpc
# and the header-only dockmpc::model.
include(CMakePackageConfigHelpers)
set_target_properties(dockmpc PROPERTIES EXPORT_NAME dockmpc)
set_target_properties(dockmpc_model PROPERTIES EXPORT_NAME model)
install(TARGETS dockmpc_model EXPORT dockmpcModelTargets)
install(TARGETS dockmpc EXPORT dockmpcTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS dockmpc_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/dockmpc DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(PROGRAMS scripts/plot_docking.py scripts/plot_campaign.py DESTINATION ${CMAKE_INSTALL_DATADIR}/dockmpc)
install(FILES data/reference.json data/trondheim.json data/lundevagen.json data/pier.json DESTINATION ${CMAKE_INSTALL_DATADIR}/dockmpc/data)
install(EXPORT dockmpcModelTargets NAMESPACE dockmpc:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/dockmpc)
install(EXPORT dockmpcTargets NAMESPACE dockmpc:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/dockmpc)
configure_package_config_file(cmake/dockmpcConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/dockmpcConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/dockmpc)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/dockmpcConfigVersion.cmake COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/dockmpcConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/dockmpcConfigVersion.cmake
  cmake/dockmpcUmfpack.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/dockmpc)
