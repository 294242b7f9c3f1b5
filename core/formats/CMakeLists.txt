# rassl::formats: the files that cross the boundary between rassl and its users
# (shared/spec/interfaces.md): observations, truth and estimates as JSON lines,
# OctoMap maps, WAV recordings, array files and pose tracks, written atomically.
file(GLOB RASSL_FORMATS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(rassl_formats STATIC ${RASSL_FORMATS_SOURCES})
add_library(rassl::formats ALIAS rassl_formats)
target_link_libraries(rassl_formats
  PUBLIC rassl::core
  PRIVATE octomap octomath nlohmann_json::nlohmann_json fmt::fmt PkgConfig::SNDFILE)
target_include_directories(rassl_formats SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
rassl_precompile_headers(rassl_formats)
