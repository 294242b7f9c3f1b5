# rassl::sim_acoustics: image sources and the audio renderer (see sim/CMakeLists.txt).
rassl_sim_library(acoustics rassl::sim_mesh rassl::sim_scenario rassl::core rassl::formats)
target_link_libraries(rassl_sim_acoustics PRIVATE embree TBB::tbb)
