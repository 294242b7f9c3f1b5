# rassl::odas: the adapter between ODAS (introlab/odas) and rassl's files:
# ODAS's SSL/SST JSON hop streams read and framed into observations, and an
# ODAS configuration written for a rassl array file.
file(GLOB RASSL_ODAS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(rassl_odas STATIC ${RASSL_ODAS_SOURCES})
add_library(rassl::odas ALIAS rassl_odas)
target_link_libraries(rassl_odas
  PUBLIC rassl::formats rassl::core
  PRIVATE nlohmann_json::nlohmann_json fmt::fmt)
