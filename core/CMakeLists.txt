# rassl's core, one target per concern (a test, benchmark or tool links what it uses):
#   rassl::core      core/*.cpp: the value types that cross the sim/core boundary
#                    (observations, poses, estimates, truth, voxel maps, audio
#                    limits), checks and errors, and the numeric primitives both
#                    halves use (ISO 9613-1 air absorption, the FFTW wrapper).
#   rassl::formats   core/formats/: the files that cross the boundary (JSON lines,
#                    OctoMap, WAV, array files, pose tracks, atomic writes).
#   rassl::localize  core/localize/: the inverse method of the paper (traversal,
#                    SVD normals, inverse ray tracing, particle filter, localizer)
#                    and the scores of its estimates.
#   rassl::doa       core/doa/: direction finding from audio (STFT, SRP-PHAT).
#   rassl::odas      core/odas/: ODAS's output read into observations, and an
#                    ODAS configuration written for an array file.
# FFTW, OctoMap and libsndfile are linked PRIVATE, each included by one file:
# core/fft.cpp, core/formats/octomap_io.cpp and core/formats/wav_io.cpp.
add_library(rassl_core STATIC air.cpp check.cpp estimate.cpp fft.cpp)
add_library(rassl::core ALIAS rassl_core)
target_include_directories(rassl_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rassl_core
  PUBLIC Eigen3::Eigen rassl::warnings
  PRIVATE PkgConfig::FFTW3)

add_subdirectory(formats)
add_subdirectory(localize)
add_subdirectory(doa)
add_subdirectory(odas)
