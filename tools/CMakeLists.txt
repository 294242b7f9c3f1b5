# The rassl program: one thin file per command (argument parsing and files, no
# algorithms), over the libraries; the evaluation library is tools/evaluate/.
add_subdirectory(evaluate)

file(GLOB RASSL_TOOL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER RASSL_TOOL_SOURCES EXCLUDE REGEX ".*/main\\.cpp$")
add_library(rassl_tools STATIC ${RASSL_TOOL_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/command.h)
add_library(rassl::tools ALIAS rassl_tools)
target_link_libraries(rassl_tools
  PUBLIC rassl::evaluation rassl::sim rassl::localize rassl::doa rassl::odas rassl::formats rassl::core
         CLI11::CLI11 rassl::warnings
  PRIVATE nlohmann_json::nlohmann_json fmt::fmt TBB::tbb Threads::Threads)

set_target_properties(rassl_tools PROPERTIES LINKER_LANGUAGE CXX)
add_executable(rassl main.cpp)
target_link_libraries(rassl PRIVATE rassl::tools)
rassl_precompile_headers(rassl_tools <CLI/CLI.hpp>)
