find_package(benchmark REQUIRED CONFIG)
# Built with the tests, never run by ctest: benchmarks are run by hand (docs/benchmarks.md).
add_executable(dockmpc_benchmarks solve_benchmark.cpp sensitivity_benchmark.cpp region_benchmark.cpp)
target_link_libraries(dockmpc_benchmarks PRIVATE dockmpc PkgConfig::IPOPT nlohmann_json::nlohmann_json benchmark::benchmark)
target_include_directories(dockmpc_benchmarks PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(dockmpc_benchmarks PRIVATE DOCKMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
