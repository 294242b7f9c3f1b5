cmake_minimum_required(VERSION 3.25)
project(rassl VERSION 0.1.0 LANGUAGES CXX)

# rassl: reflection-aware sound source localization (core/) and the synthetic
# acoustic world that measures it (sim/). See README.md.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(RASSL_BUILD_TESTS "Build the GoogleTest suite" ON)
option(RASSL_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(RASSL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(RASSL_FUZZ "Build libFuzzer harnesses (needs clang)" OFF)
# The Python module (`import rassl`, python/) is not built under the
# sanitizers or for fuzzing: an instrumented module cannot be loaded into an
# uninstrumented interpreter without preloading the sanitizer runtime.
if(RASSL_SANITIZE OR RASSL_FUZZ)
  set(rassl_python_default OFF)
else()
  set(rassl_python_default ON)
endif()
option(RASSL_PYTHON "Build the Python module (pybind11, Debian's python3)" ${rassl_python_default})
# The libraries are static; the Python module links them into a shared object.
set(CMAKE_POSITION_INDEPENDENT_CODE ${RASSL_PYTHON})

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(RasslWarnings)
include(RasslPrecompiledHeaders)

# Every dependency is a Debian package (scripts/install-deps.sh); nothing is downloaded.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(embree 3 REQUIRED)
find_package(assimp REQUIRED)
find_package(octomap REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(TBB REQUIRED)
find_package(Threads REQUIRED)
# FFTW and libsndfile ship pkg-config files only.
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
pkg_check_modules(SNDFILE REQUIRED IMPORTED_TARGET sndfile)

add_subdirectory(core)
add_subdirectory(sim)
add_subdirectory(tools)
if(RASSL_PYTHON)
  add_subdirectory(python)
endif()

if(RASSL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(RASSL_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
