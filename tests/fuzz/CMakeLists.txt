# Fuzz targets. Each NAME_fuzzer.cpp defines LLVMFuzzerTestOneInput; it is built
#  - always as NAME_replay (with replay_main.cpp), which ctest runs on the committed corpus
#    corpus/NAME/ (seeds and every input that once found a defect), and
#  - with DOCKMPC_FUZZ (clang) as the libFuzzer binary NAME_fuzzer, which .ci/run runs for a
#    bounded time (scripts/fuzz.sh).
foreach(target scenario region safe_region command_line)
  set(library dockmpc)
  if(target STREQUAL "command_line")
    set(library dockmpc_cli_core)
  endif()
  add_executable(${target}_replay ${target}_fuzzer.cpp replay_main.cpp)
  target_link_libraries(${target}_replay PRIVATE ${library})
  target_include_directories(${target}_replay PRIVATE ${PROJECT_SOURCE_DIR}/src)
  add_test(NAME Fuzz.${target}_corpus_replays COMMAND ${target}_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target})
  set_tests_properties(Fuzz.${target}_corpus_replays PROPERTIES LABELS fast PASS_REGULAR_EXPRESSION "replayed [1-9]")
  if(DOCKMPC_FUZZ)
    add_executable(${target}_fuzzer ${target}_fuzzer.cpp)
    target_link_libraries(${target}_fuzzer PRIVATE ${library})
    target_include_directories(${target}_fuzzer PRIVATE ${PROJECT_SOURCE_DIR}/src)
    target_link_options(${target}_fuzzer PRIVATE -fsanitize=fuzzer)
  endif()
endforeach()
