# rassl::doa: direction finding from a multichannel recording (STFT, SRP-PHAT
# over a sphere grid) and its result as observations.
file(GLOB RASSL_DOA_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(rassl_doa STATIC ${RASSL_DOA_SOURCES})
add_library(rassl::doa ALIAS rassl_doa)
target_link_libraries(rassl_doa PUBLIC rassl::core rassl::formats)
rassl_precompile_headers(rassl_doa)
