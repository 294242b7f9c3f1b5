// Room statistics for the diffuse late tail (sim/acoustics/audio_renderer.cpp): the
// air volume of a closed mesh, the area of each surface, the mean free path
// and the reverberation time by Eyring's formula, per octave band.
#pragma once

#include <array>
#include <vector>

#include "sim/mesh/mesh.h"
#include "sim/scenario/scenario.h"

namespace rassl::sim {

struct RoomStatistics {
  double volume = 0.0;                      // m^3 of air (shell minus occluders)
  double area = 0.0;                        // m^2, all surfaces
  std::vector<double> surface_areas;        // m^2, per mesh surface index
  std::array<double, 7> mean_absorption{};  // area-weighted, per octave band
  std::array<double, 7> t60{};              // s, Eyring with air absorption, per octave band
  double mean_free_path = 0.0;              // 4 V / S, m
};

// The air volume enclosed by a closed mesh whose normals point into the air
// (OrientTowardAir), by the divergence theorem: V = -(1/6) sum v0 . (v1 x v2).
double AirVolume(const TriangleMesh& mesh);

// The area of every surface of the mesh, indexed as mesh.surface_names.
std::vector<double> SurfaceAreas(const TriangleMesh& mesh);

// Eyring's reverberation time T60 = 24 ln(10) V / (c (-S ln(1 - a) + 4 m V))
// for volume V, area S, mean absorption a and air energy attenuation m (1/m);
// 0 for a fully absorbing room (a >= 1).
double EyringT60(double volume, double area, double mean_absorption, double air_attenuation,
                 double speed_of_sound);

// The statistics of a closed, air-oriented mesh: `surface_absorption` per
// mesh surface (octave bands), `air_attenuation` per band (1/m; zeros when
// air absorption is off).
RoomStatistics ComputeRoomStatistics(const TriangleMesh& mesh,
                                     const std::vector<std::array<double, 7>>& surface_absorption,
                                     const std::array<double, 7>& air_attenuation,
                                     double speed_of_sound);

}  // namespace rassl::sim
