# rassl::sim: the forward acoustic world (scenes, Embree image sources, the
# front-end and map models, the voxelizer, the audio renderer). It uses core's
# value types and file formats (rassl::core, rassl::formats), never the inverse
# method (core/localize/): the two halves share no geometry code. assimp and
# Embree are linked PRIVATE, each included by one file.
file(GLOB RASSL_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(rassl_sim STATIC ${RASSL_SIM_SOURCES})
add_library(rassl::sim ALIAS rassl_sim)
target_include_directories(rassl_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rassl_sim
  PUBLIC rassl::core rassl::formats Eigen3::Eigen rassl::warnings
  PRIVATE embree assimp::assimp tomlplusplus::tomlplusplus
          nlohmann_json::nlohmann_json fmt::fmt TBB::tbb)
rassl_precompile_headers(rassl_sim)
