# `import rassl`: the Python module (pybind11 and numpy from Debian), for
# Debian's own interpreter (/usr/bin/python3), whose numpy and pytest are the
# Debian packages scripts/install-deps.sh installs. Built into
# build/<preset>/python/; scripts/run.sh installs it for that interpreter.
set(PYBIND11_FINDPYTHON ON)
set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "the interpreter the module is for")
find_package(pybind11 2.10 CONFIG REQUIRED)
pybind11_add_module(rassl_python module.cpp pipeline.cpp)
set_target_properties(rassl_python PROPERTIES OUTPUT_NAME rassl
                                              LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
target_include_directories(rassl_python PRIVATE ${PROJECT_SOURCE_DIR})
# rassl::tools for the localizer's options as `rassl localize` sets them.
target_link_libraries(rassl_python PRIVATE rassl::tools rassl::sim rassl::localize rassl::doa
                                           rassl::formats rassl::core rassl::warnings)
