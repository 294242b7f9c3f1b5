# Google Benchmark programs, one line each: bench/<name>_benchmark.cpp and the
# library it measures. They report items per second and are never part of the
# test pass/fail.
find_package(benchmark REQUIRED)
function(rassl_benchmark name library)
  add_executable(${name}_benchmark ${name}_benchmark.cpp)
  target_compile_definitions(${name}_benchmark PRIVATE RASSL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # The tests' headers (tests/core/...) build some inputs.
  target_include_directories(${name}_benchmark PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name}_benchmark PRIVATE ${library}
    benchmark::benchmark benchmark::benchmark_main rassl::warnings)
endfunction()

rassl_benchmark(doa rassl::doa)
rassl_benchmark(image_sources rassl::sim_acoustics)
# A frame of `rassl simulate` in parts; TBB to run the simulator on one thread.
rassl_benchmark(simulate_frame rassl::sim)
target_link_libraries(simulate_frame_benchmark PRIVATE TBB::tbb)
rassl_benchmark(inverse_tracer rassl::localize)
rassl_benchmark(particle_filter rassl::localize)
rassl_benchmark(voxelize rassl::sim_models)
# The segmentation is localize's; sim voxelizes the classroom it segments.
rassl_benchmark(surface_segmentation rassl::sim)
target_link_libraries(surface_segmentation_benchmark PRIVATE rassl::localize)
# The tracer's paths against the simulator's truth: localize traces what sim renders.
rassl_benchmark(ray_accuracy rassl::sim)
target_link_libraries(ray_accuracy_benchmark PRIVATE rassl::localize)
rassl_benchmark(odas_import rassl::odas)
# The live pipeline drives the real program on pipes (tests/tools/live_process.h).
rassl_benchmark(live_pipeline rassl::formats)
target_link_libraries(live_pipeline_benchmark PRIVATE rassl::localize)
target_compile_definitions(live_pipeline_benchmark PRIVATE RASSL_BINARY="$<TARGET_FILE:rassl>")
add_dependencies(live_pipeline_benchmark rassl)
