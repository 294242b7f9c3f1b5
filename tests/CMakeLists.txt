# One executable per test file, registered by its location (Ceres-style
# one-line registration is replaced by a convention, so adding a test file
# needs no edit here):
#   tests/<module>/<name>_test.cpp              label "unit"
#   tests/<module>/<name>_property_test.cpp     label "property"
#   tests/<module>/<name>_integration_test.cpp  label "integration"
#   ..._slow_... anywhere in the name appends "_slow" (e.g. integration_slow).
# A quick run: ctest -LE slow. Integration tests may read scenes/; the
# working directory of every test is the source tree's root.
find_package(GTest REQUIRED)
include(GoogleTest)

add_library(rassl_test_support INTERFACE)
target_compile_definitions(rassl_test_support INTERFACE
  RASSL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(rassl_test_support INTERFACE
  rassl::sim rassl::core GTest::gtest GTest::gtest_main GTest::gmock
  nlohmann_json::nlohmann_json fmt::fmt)
# Tests may call a library directly to cross-check a wrapper (for example
# OctoMap's castRay against rassl's traversal, or libsndfile writing the
# WAV files that ReadWav must refuse); the one-wrapper rule is for
# the libraries, not for their tests.
target_link_libraries(rassl_test_support INTERFACE octomap octomath PkgConfig::SNDFILE)
target_include_directories(rassl_test_support SYSTEM INTERFACE ${OCTOMAP_INCLUDE_DIRS})

function(rassl_test source)
  get_filename_component(name ${source} NAME_WE)
  get_filename_component(dir ${source} DIRECTORY)
  get_filename_component(module ${dir} NAME)
  set(target ${module}_${name})
  add_executable(${target} ${source})
  target_link_libraries(${target} PRIVATE rassl_test_support rassl::warnings)
  if(module STREQUAL "tools")
    # Tools tests drive the real program, to check exit statuses and files.
    target_link_libraries(${target} PRIVATE rassl::tools)
    target_compile_definitions(${target} PRIVATE RASSL_BINARY="$<TARGET_FILE:rassl>")
    add_dependencies(${target} rassl)
  endif()
  set(labels unit)
  if(name MATCHES "_property_test$")
    set(labels property)
  elseif(name MATCHES "_integration_test$")
    set(labels integration)
  endif()
  # One label per test (the discovery script cannot pass a list): a slow
  # test's label is e.g. "integration_slow", which both `ctest -L integration`
  # and `ctest -LE slow` (regular expressions) match.
  if(name MATCHES "_slow_")
    set(labels ${labels}_slow)
  endif()
  gtest_discover_tests(${target}
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    PROPERTIES LABELS "${labels}"
    DISCOVERY_TIMEOUT 60)
endfunction()

file(GLOB_RECURSE RASSL_TEST_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(source ${RASSL_TEST_SOURCES})
  rassl_test(${source})
endforeach()

add_subdirectory(fuzz)
