# Fuzz harnesses: tests/fuzz/<name>_fuzz.cpp defines LLVMFuzzerTestOneInput.
# With RASSL_FUZZ=ON (clang) each becomes a libFuzzer binary <name>_fuzzer.
# Always, each is also linked with replay_main.cpp into <name>_replay, which
# feeds it every file of tests/fuzz/corpus/<name>/ and runs in the normal
# suite (label "fuzz-replay"), so the suite needs no clang.
file(GLOB RASSL_FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_fuzz.cpp)
foreach(source ${RASSL_FUZZ_SOURCES})
  get_filename_component(name ${source} NAME_WE)
  string(REGEX REPLACE "_fuzz$" "" harness ${name})
  add_executable(${harness}_replay ${source} replay_main.cpp)
  target_link_libraries(${harness}_replay PRIVATE rassl_test_support rassl::warnings)
  add_test(NAME fuzz_replay.${harness}
    COMMAND ${harness}_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${harness})
  set_tests_properties(fuzz_replay.${harness} PROPERTIES LABELS "fuzz-replay")
  if(RASSL_FUZZ)
    add_executable(${harness}_fuzzer ${source})
    target_compile_options(${harness}_fuzzer PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_options(${harness}_fuzzer PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_libraries(${harness}_fuzzer PRIVATE rassl_test_support)
  endif()
endforeach()
