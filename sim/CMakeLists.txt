# rassl's forward acoustic world, one target per concern (a test, benchmark or
# tool links what it uses):
#   rassl::sim_mesh       sim/mesh/: rooms as triangles; loading (assimp, with
#                         raw-text pre-scans), the up axis and unit, checks,
#                         builders, planar faces and their point-in-face index.
#   rassl::sim_scenario   sim/scenario/: scenarios (strict TOML), the front-end
#                         and map presets, trajectories, seed sequences.
#   rassl::sim_acoustics  sim/acoustics/: the Embree scene, image sources, the
#                         rooms' absorption and late tail, the audio renderer.
#   rassl::sim_models     sim/models/: the front-end model, the SLAM-like map
#                         model and the voxelizer.
#   rassl::sim_worlds     sim/worlds/: generated worlds for suites (suite files,
#                         room shapes, the materials table, the generator).
#   rassl::sim            sim/simulator.cpp: a scenario rendered frame by frame
#                         (observations, truth, map, recording), and all of the
#                         above.
# sim/ uses core's value types and file formats (rassl::core, rassl::formats),
# never the inverse method (core/localize/): the two halves share no geometry
# code. assimp and Embree are linked PRIVATE, each included by one file
# (sim/mesh/mesh_loader.cpp with its pre-scan, sim/acoustics/embree_scene.cpp).

# One precompiled header for sim's targets: sim_mesh makes it, the others reuse
# it (their flags differ only in include folders the header does not read).
function(rassl_sim_library name)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  add_library(rassl_sim_${name} STATIC ${sources})
  add_library(rassl::sim_${name} ALIAS rassl_sim_${name})
  target_include_directories(rassl_sim_${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(rassl_sim_${name} PUBLIC rassl::warnings ${ARGN})
  # fmt for all: its FMT_SHARED definition must match the precompiled header.
  target_link_libraries(rassl_sim_${name} PRIVATE fmt::fmt)
  if(name STREQUAL "mesh")
    rassl_precompile_headers(rassl_sim_${name})
  else()
    target_precompile_headers(rassl_sim_${name} REUSE_FROM rassl_sim_mesh)
  endif()
endfunction()

add_subdirectory(mesh)
add_subdirectory(scenario)
add_subdirectory(acoustics)
add_subdirectory(models)
add_subdirectory(worlds)

add_library(rassl_sim STATIC simulator.cpp)
add_library(rassl::sim ALIAS rassl_sim)
target_include_directories(rassl_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rassl_sim
  PUBLIC rassl::sim_mesh rassl::sim_scenario rassl::sim_acoustics rassl::sim_models
         rassl::sim_worlds rassl::core rassl::formats Eigen3::Eigen rassl::warnings
  PRIVATE fmt::fmt TBB::tbb)
target_precompile_headers(rassl_sim REUSE_FROM rassl_sim_mesh)
