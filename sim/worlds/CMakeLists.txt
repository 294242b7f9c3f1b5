# rassl::sim_worlds: generated worlds for suites (see sim/CMakeLists.txt).
rassl_sim_library(worlds rassl::sim_mesh rassl::sim_scenario rassl::sim_acoustics rassl::core
                  rassl::formats)
target_link_libraries(rassl_sim_worlds PRIVATE tomlplusplus::tomlplusplus)
