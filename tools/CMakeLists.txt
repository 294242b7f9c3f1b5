# The rassl program: argument parsing and file writing only; no algorithms.
file(GLOB RASSL_TOOL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER RASSL_TOOL_SOURCES EXCLUDE REGEX ".*/main\\.cpp$")
add_library(rassl_tools STATIC ${RASSL_TOOL_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/command.h)
add_library(rassl::tools ALIAS rassl_tools)
target_include_directories(rassl_tools PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rassl_tools
  PUBLIC rassl::core rassl::sim CLI11::CLI11 rassl::warnings
  PRIVATE nlohmann_json::nlohmann_json fmt::fmt TBB::tbb Threads::Threads)

set_target_properties(rassl_tools PROPERTIES LINKER_LANGUAGE CXX)
add_executable(rassl main.cpp)
target_link_libraries(rassl PRIVATE rassl::tools)
