find_package(GTest REQUIRED CONFIG)
include(GoogleTest)

# Internal headers (src/) are visible to the tests, which check the internals directly.
# Every test carries a label: "fast" (seconds; also run under the sanitizers in CI) or
# "closed_loop" (whole dockings, minutes in all).
function(dockmpc_test name label)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE dockmpc PkgConfig::IPOPT dockmpc::umfpack nlohmann_json::nlohmann_json GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE DOCKMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # NO_PRETTY_VALUES: a test is named by its parameter's name, never by the printed bytes of a
  # struct (which hold pointers: the names, and with them ctest's record of each test's cost,
  # would change from build to build).
  # COST: a clean build has no record of the tests' times, and ctest -j then starts them in the
  # order they are defined; the whole dockings (tens of seconds each) go first so that the
  # seconds-long ones fill in beside them instead of a docking running alone at the end.
  set(cost 1)
  if(label STREQUAL "closed_loop")
    set(cost 30)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 NO_PRETTY_VALUES PROPERTIES LABELS ${label} COST ${cost})
endfunction()

dockmpc_test(collocation_test fast)
# The header-only model on its own: linked against dockmpc::model and nothing of the library.
add_executable(model_parameters_test model_parameters_test.cpp)
target_link_libraries(model_parameters_test PRIVATE dockmpc::model GTest::gtest_main)
target_include_directories(model_parameters_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
gtest_discover_tests(model_parameters_test DISCOVERY_TIMEOUT 60 NO_PRETTY_VALUES PROPERTIES LABELS fast)
dockmpc_test(model_test fast)
dockmpc_test(statistics_test fast)
dockmpc_test(region_test fast)
dockmpc_test(land_region_test fast)
dockmpc_test(route_test fast)
dockmpc_test(chart_test fast)
dockmpc_test(continuous_safety_test fast)
dockmpc_test(speed_limit_test fast)
dockmpc_test(nlp_derivatives_test fast)
dockmpc_test(solve_test fast)
dockmpc_test(scenario_test fast)
dockmpc_test(simulator_test fast)
dockmpc_test(estimator_test fast)
dockmpc_test(closed_loop_test closed_loop)
dockmpc_test(harbour_test closed_loop)
dockmpc_test(way_in_test closed_loop)
dockmpc_test(sensitivity_test fast)
dockmpc_test(riccati_kkt_test fast)
dockmpc_test(interior_point_test fast)
dockmpc_test(warm_start_test fast)
dockmpc_test(allocation_test fast)
dockmpc_test(hostile_input_test fast)
dockmpc_test(braking_stop_test fast)
dockmpc_test(fault_stop_test fast)
dockmpc_test(campaign_spec_test fast)
target_link_libraries(campaign_spec_test PRIVATE dockmpc_cli_core)
dockmpc_test(log_files_test fast)
target_link_libraries(log_files_test PRIVATE dockmpc_cli_core)

add_subdirectory(fuzz)

if(DOCKMPC_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

# The scripts' exit codes decide (set -euo pipefail; each ends by saying what passed): a pass
# expression would ignore a failure after the phrase was printed.
add_test(NAME InstalledPackage.ConsumerProjectBuildsAndRuns
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/consumer_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(InstalledPackage.ConsumerProjectBuildsAndRuns PROPERTIES TIMEOUT 600 LABELS package COST 20)

add_test(NAME Cli.SensitivityPrintsTheGainAndNamesBadInput
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_sensitivity_test.sh $<TARGET_FILE:dockmpc_cli> ${PROJECT_SOURCE_DIR})
set_tests_properties(Cli.SensitivityPrintsTheGainAndNamesBadInput PROPERTIES TIMEOUT 300 LABELS cli COST 5)

add_test(NAME Cli.CampaignShardsResumesAndReplays
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/campaign_test.sh $<TARGET_FILE:dockmpc_cli> ${PROJECT_SOURCE_DIR})
set_tests_properties(Cli.CampaignShardsResumesAndReplays PROPERTIES TIMEOUT 600 LABELS cli COST 80)

add_test(NAME Cli.EveryPathWritesWhatItSays
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_paths_test.sh $<TARGET_FILE:dockmpc_cli> ${PROJECT_SOURCE_DIR})
set_tests_properties(Cli.EveryPathWritesWhatItSays PROPERTIES TIMEOUT 300 LABELS cli COST 45)

add_test(NAME Cli.BadInputIsRefusedBeforeAnyWork
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_bad_input_test.sh $<TARGET_FILE:dockmpc_cli> ${PROJECT_SOURCE_DIR})
set_tests_properties(Cli.BadInputIsRefusedBeforeAnyWork PROPERTIES TIMEOUT 300 LABELS cli COST 5)

# The Python module's suite (tests/python, pytest), where the module is built.
if(TARGET dockmpc_python)
  add_test(NAME Python.ModuleMatchesTheLibraryAndTheCli
    COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(Python.ModuleMatchesTheLibraryAndTheCli PROPERTIES TIMEOUT 600 LABELS python COST 40
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;DOCKMPC_SOURCE_DIR=${PROJECT_SOURCE_DIR};DOCKMPC_CLI=$<TARGET_FILE:dockmpc_cli>")
endif()
