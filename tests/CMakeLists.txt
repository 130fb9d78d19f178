find_package(GTest REQUIRED CONFIG)
include(GoogleTest)

# Internal headers (src/) are visible to the tests, which check the internals directly.
function(dockmpc_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE dockmpc PkgConfig::IPOPT dockmpc::umfpack nlohmann_json::nlohmann_json GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE DOCKMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

dockmpc_test(collocation_test)
dockmpc_test(model_test)
dockmpc_test(region_test)
dockmpc_test(nlp_derivatives_test)
dockmpc_test(solve_test)
dockmpc_test(scenario_test)
dockmpc_test(simulator_test)
dockmpc_test(estimator_test)
dockmpc_test(closed_loop_test)
dockmpc_test(harbour_test)
dockmpc_test(sensitivity_test)
dockmpc_test(riccati_kkt_test)
dockmpc_test(interior_point_test)
dockmpc_test(warm_start_test)
dockmpc_test(allocation_test)

if(DOCKMPC_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

add_test(NAME InstalledPackage.ConsumerProjectBuildsAndRuns
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/consumer_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(InstalledPackage.ConsumerProjectBuildsAndRuns PROPERTIES PASS_REGULAR_EXPRESSION "consumer ok" TIMEOUT 600)

add_test(NAME Cli.SensitivityPrintsTheGainAndNamesBadInput
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_sensitivity_test.sh $<TARGET_FILE:dockmpc_cli> ${PROJECT_SOURCE_DIR})
set_tests_properties(Cli.SensitivityPrintsTheGainAndNamesBadInput PROPERTIES PASS_REGULAR_EXPRESSION "cli ok" TIMEOUT 300)
