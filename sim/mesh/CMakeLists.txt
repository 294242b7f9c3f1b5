# rassl::sim_mesh: rooms as triangles (see sim/CMakeLists.txt).
rassl_sim_library(mesh rassl::core rassl::formats Eigen3::Eigen)
target_link_libraries(rassl_sim_mesh PRIVATE assimp::assimp)
