# Google Benchmark programs, one per bench/<name>_benchmark.cpp. They report
# items per second and are never part of the test pass/fail.
find_package(benchmark REQUIRED)
file(GLOB RASSL_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_benchmark.cpp)
foreach(source ${RASSL_BENCH_SOURCES})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_compile_definitions(${name} PRIVATE RASSL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(${name} PRIVATE rassl::tools rassl::sim rassl::core
    benchmark::benchmark benchmark::benchmark_main rassl::warnings)
endforeach()
