# rassl::localize: the inverse method (An et al., ICRA 2018, Sec. IV): voxel
# traversal, SVD surface normals, inverse acoustic ray tracing, the particle
# filter and the frame-by-frame localizer, and the scores of its estimates.
# sim/ never links it: the forward world shares no geometry code with it.
file(GLOB RASSL_LOCALIZE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(rassl_localize STATIC ${RASSL_LOCALIZE_SOURCES})
add_library(rassl::localize ALIAS rassl_localize)
target_link_libraries(rassl_localize PUBLIC rassl::core)
rassl_precompile_headers(rassl_localize)
