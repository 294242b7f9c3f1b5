# rassl::evaluation: simulate + localize + score (issue 4), the report (tables,
# metrics files) and its SVG pictures. `rassl evaluate` is a thin layer on it.
file(GLOB RASSL_EVALUATION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(rassl_evaluation STATIC ${RASSL_EVALUATION_SOURCES})
add_library(rassl::evaluation ALIAS rassl_evaluation)
target_link_libraries(rassl_evaluation
  PUBLIC rassl::sim rassl::localize rassl::doa rassl::formats rassl::warnings
  PRIVATE nlohmann_json::nlohmann_json fmt::fmt TBB::tbb Threads::Threads)
rassl_precompile_headers(rassl_evaluation)
