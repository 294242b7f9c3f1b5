# rassl::sim_models: the front-end, map and voxel models (see sim/CMakeLists.txt).
rassl_sim_library(models rassl::sim_mesh rassl::sim_scenario rassl::core rassl::formats)
