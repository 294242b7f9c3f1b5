# rassl::sim_scenario: scenarios, presets, trajectories (see sim/CMakeLists.txt).
rassl_sim_library(scenario rassl::sim_mesh rassl::core rassl::formats)
target_link_libraries(rassl_sim_scenario PRIVATE tomlplusplus::tomlplusplus)
