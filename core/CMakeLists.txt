# rassl::core: the inverse method of the paper and the value types that cross
# the boundary (observations, poses, estimates), and direction finding from
# audio. OctoMap, FFTW and libsndfile are linked PRIVATE, each included by one
# file: core/octomap_io.cpp, core/fft.cpp and core/wav_io.cpp.
file(GLOB RASSL_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(rassl_core STATIC ${RASSL_CORE_SOURCES})
add_library(rassl::core ALIAS rassl_core)
target_include_directories(rassl_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rassl_core
  PUBLIC Eigen3::Eigen rassl::warnings
  PRIVATE octomap octomath nlohmann_json::nlohmann_json fmt::fmt
          PkgConfig::FFTW3 PkgConfig::SNDFILE)
target_include_directories(rassl_core SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
