# Fuzz harnesses: tests/fuzz/<name>_fuzz.cpp defines LLVMFuzzerTestOneInput.
# With RASSL_FUZZ=ON (clang) each becomes a libFuzzer binary <name>_fuzzer.
# Always, each is also linked with replay_main.cpp into <name>_replay, which
# feeds it every file of tests/fuzz/corpus/<name>/ and runs in the normal
# suite (label "fuzz-replay"), so the suite needs no clang.
# The library each harness reads with.
set(rassl_fuzz_library_array_reader rassl::formats)
set(rassl_fuzz_library_map_loader rassl::formats)
set(rassl_fuzz_library_mesh_loader rassl::sim)
set(rassl_fuzz_library_observation_reader rassl::formats)
set(rassl_fuzz_library_odas_reader rassl::odas)
set(rassl_fuzz_library_pose_track rassl::formats)
set(rassl_fuzz_library_scenario rassl::sim)
set(rassl_fuzz_library_suite_file rassl::sim)
set(rassl_fuzz_library_wav_reader rassl::formats)
file(GLOB RASSL_FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_fuzz.cpp)
foreach(source ${RASSL_FUZZ_SOURCES})
  get_filename_component(name ${source} NAME_WE)
  string(REGEX REPLACE "_fuzz$" "" harness ${name})
  if(NOT DEFINED rassl_fuzz_library_${harness})
    message(FATAL_ERROR "tests/fuzz/${name}.cpp: name its library in tests/fuzz/CMakeLists.txt")
  endif()
  set(library ${rassl_fuzz_library_${harness}})
  add_executable(${harness}_replay ${source} replay_main.cpp)
  target_link_libraries(${harness}_replay PRIVATE rassl_test_support ${library} rassl::warnings)
  add_test(NAME fuzz_replay.${harness}
    COMMAND ${harness}_replay ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${harness})
  set_tests_properties(fuzz_replay.${harness} PROPERTIES LABELS "fuzz-replay")
  if(RASSL_FUZZ)
    add_executable(${harness}_fuzzer ${source})
    target_compile_options(${harness}_fuzzer PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_options(${harness}_fuzzer PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_libraries(${harness}_fuzzer PRIVATE rassl_test_support ${library})
  endif()
endforeach()
