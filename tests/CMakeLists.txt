# Tests are registered by their location, so adding a test file needs no
# edit here:
#   tests/<module>/<name>_test.cpp              label "unit"
#   tests/<module>/<name>_property_test.cpp     label "property"
#   tests/<module>/<name>_integration_test.cpp  label "integration"
#   ..._slow_... anywhere in the name appends "_slow" (e.g. integration_slow).
# The files of one module and label build one executable (e.g.
# tests/sim_unit_tests): 74 links were a sixth of a sanitizer build. ctest
# still runs every test on its own. A quick run: ctest -LE slow. Integration
# tests may read scenes/; the working directory of every test is the source
# tree's root.
find_package(GTest REQUIRED)
include(GoogleTest)

# What every test has: GoogleTest, the source directory, JSON and fmt. A test
# links the library of the folder it mirrors (below), nothing more.
add_library(rassl_test_support INTERFACE)
target_compile_definitions(rassl_test_support INTERFACE
  RASSL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(rassl_test_support INTERFACE
  GTest::gtest GTest::gtest_main GTest::gmock nlohmann_json::nlohmann_json fmt::fmt)
target_include_directories(rassl_test_support INTERFACE ${PROJECT_SOURCE_DIR})

pkg_check_modules(LIBCONFIG REQUIRED IMPORTED_TARGET libconfig)

# The library each test folder tests.
set(rassl_test_library_core rassl::core)
set(rassl_test_library_core/formats rassl::formats)
set(rassl_test_library_core/localize rassl::localize)
set(rassl_test_library_core/doa rassl::doa)
set(rassl_test_library_core/odas rassl::odas)
# tests/sim/ stays one folder for sim/'s five (one executable per label, not five).
set(rassl_test_library_sim rassl::sim)
set(rassl_test_library_tools rassl::tools)

# A test file's module (its folder under tests/) and label.
function(rassl_test_group source out_module out_label)
  get_filename_component(name ${source} NAME_WE)
  get_filename_component(dir ${source} DIRECTORY)
  file(RELATIVE_PATH module ${CMAKE_CURRENT_SOURCE_DIR} ${dir})
  if(NOT DEFINED rassl_test_library_${module})
    message(FATAL_ERROR "tests/${module}/ mirrors no library (add it to tests/CMakeLists.txt)")
  endif()
  set(label unit)
  if(name MATCHES "_property_test$")
    set(label property)
  elseif(name MATCHES "_integration_test$")
    set(label integration)
  endif()
  # One label per test (the discovery script cannot pass a list): a slow
  # test's label is e.g. "integration_slow", which both `ctest -L integration`
  # and `ctest -LE slow` (regular expressions) match.
  if(name MATCHES "_slow_")
    set(label ${label}_slow)
  endif()
  set(${out_module} ${module} PARENT_SCOPE)
  set(${out_label} ${label} PARENT_SCOPE)
endfunction()

# One executable for the test files of one module and label.
function(rassl_test_executable module label)
  string(REPLACE "/" "_" prefix ${module})
  set(target ${prefix}_${label}_tests)
  add_executable(${target} ${ARGN})
  target_link_libraries(${target} PRIVATE rassl_test_support ${rassl_test_library_${module}}
                                          rassl::warnings)
  if(label MATCHES "^integration")
    # Integration tests read scenes/ and may render them with the simulator.
    target_link_libraries(${target} PRIVATE rassl::sim)
  endif()
  if(module STREQUAL "core/formats" OR module STREQUAL "core/localize")
    # These tests call a library directly to cross-check a wrapper (OctoMap's
    # castRay against rassl's traversal, libsndfile writing the WAV files that
    # ReadWav must refuse); the one-wrapper rule is for the libraries, not for
    # their tests.
    target_link_libraries(${target} PRIVATE octomap octomath PkgConfig::SNDFILE)
    target_include_directories(${target} SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
  endif()
  if(module STREQUAL "core/odas")
    # The ODAS configuration is read back with libconfig, as ODAS reads it.
    target_link_libraries(${target} PRIVATE PkgConfig::LIBCONFIG)
  endif()
  if(module STREQUAL "tools")
    # Tools tests drive the real program, to check exit statuses and files.
    target_compile_definitions(${target} PRIVATE RASSL_BINARY="$<TARGET_FILE:rassl>")
    add_dependencies(${target} rassl)
  endif()
  # GCC 12 reports std::string's operator+ on a literal as a copy out of
  # bounds wherever a test joins RASSL_SOURCE_DIR with a path, once the
  # standard headers come precompiled (a false positive of GCC 12's
  # -Warray-bounds and -Wstringop-overflow on basic_string; 22 and more in a
  # clean build, none before).
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    target_compile_options(${target} PRIVATE -Wno-array-bounds -Wno-stringop-overflow)
  endif()
  # One precompiled header for every test executable (each compiling its own
  # took 18-21 s, 15 times per build): core_unit_tests makes it, the others
  # reuse it. Their flags differ only in definitions and include folders that
  # the header does not read; GCC would parse the headers instead of a
  # mismatched one.
  if(target STREQUAL "core_unit_tests")
    rassl_precompile_headers(${target} <gtest/gtest.h> <gmock/gmock.h> <random>)
  else()
    target_precompile_headers(${target} REUSE_FROM core_unit_tests)
  endif()
  gtest_discover_tests(${target}
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    PROPERTIES LABELS "${label}"
    DISCOVERY_TIMEOUT 60)
endfunction()

file(GLOB_RECURSE RASSL_TEST_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
list(SORT RASSL_TEST_SOURCES)
set(rassl_test_groups)
foreach(source ${RASSL_TEST_SOURCES})
  rassl_test_group(${source} module label)
  set(group "${module}|${label}")
  list(APPEND rassl_test_groups "${group}")
  list(APPEND rassl_test_sources_${module}_${label} ${source})
endforeach()
list(REMOVE_DUPLICATES rassl_test_groups)
foreach(group ${rassl_test_groups})
  string(REPLACE "|" ";" parts "${group}")
  list(GET parts 0 module)
  list(GET parts 1 label)
  rassl_test_executable(${module} ${label} ${rassl_test_sources_${module}_${label}})
endforeach()

add_subdirectory(fuzz)
if(RASSL_PYTHON)
  add_subdirectory(python)
endif()
