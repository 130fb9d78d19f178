find_package(benchmark REQUIRED CONFIG)
# Built with the tests; run by hand (scripts/benchmarks.py, docs/benchmarks.md), and by ctest
# only in the smoke mode below.
add_executable(dockmpc_benchmarks solve_benchmark.cpp sensitivity_benchmark.cpp region_benchmark.cpp
                                  stage_kernel_benchmark.cpp)
target_link_libraries(dockmpc_benchmarks PRIVATE dockmpc PkgConfig::IPOPT nlohmann_json::nlohmann_json benchmark::benchmark)
target_include_directories(dockmpc_benchmarks PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(dockmpc_benchmarks PRIVATE DOCKMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The speed tables' command (scripts/benchmarks.py) once, small, so that it always builds and
# runs; its figures are not benchmarks and nothing is asserted of them.
find_program(DOCKMPC_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(DOCKMPC_PYTHON3 python3)
if(DOCKMPC_PYTHON3)
  add_test(NAME Benchmarks.TheSpeedTablesCommandRunsInSmokeMode
    COMMAND ${DOCKMPC_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/benchmarks.py --smoke
            --cli $<TARGET_FILE:dockmpc_cli> --benchmarks $<TARGET_FILE:dockmpc_benchmarks>)
  set_tests_properties(Benchmarks.TheSpeedTablesCommandRunsInSmokeMode PROPERTIES TIMEOUT 900 LABELS benchmark COST 60)
endif()
