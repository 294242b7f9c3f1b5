// Statistical room acoustics for the late tail: volume by the divergence
// theorem over the closed mesh, surface areas, the mean free path 4V/S
// (Kosten) and Eyring's reverberation time (C. F. Eyring, "Reverberation
// time in 'dead' rooms", JASA 1, 1930; with the air term 4mV as in
// Kuttruff, "Room Acoustics", 5th ed., eq. 5.32), per octave band.
#include "sim/acoustics/room_acoustics.h"

#include <cmath>
#include <limits>
#include <numbers>

#include "core/check.h"

namespace rassl::sim {

double AirVolume(const TriangleMesh& mesh) {
  // Signed tetrahedra from the origin; normals into the air make the shell
  // negative and occluders positive, so the sum is minus the air volume.
  double sum = 0.0;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d& v0 = mesh.vertices[t[0]];
    const Eigen::Vector3d& v1 = mesh.vertices[t[1]];
    const Eigen::Vector3d& v2 = mesh.vertices[t[2]];
    sum += v0.dot(v1.cross(v2));
  }
  return -sum / 6.0;
}

std::vector<double> SurfaceAreas(const TriangleMesh& mesh) {
  std::vector<double> areas(mesh.surface_names.size(), 0.0);
  for (size_t i = 0; i < mesh.triangles.size(); ++i) {
    const Eigen::Vector3i& t = mesh.triangles[i];
    const Eigen::Vector3d e1 = mesh.vertices[t[1]] - mesh.vertices[t[0]];
    const Eigen::Vector3d e2 = mesh.vertices[t[2]] - mesh.vertices[t[0]];
    areas[static_cast<size_t>(mesh.triangle_surfaces[i])] += 0.5 * e1.cross(e2).norm();
  }
  return areas;
}

double EyringT60(double volume, double area, double mean_absorption, double air_attenuation,
                 double speed_of_sound) {
  RASSL_CHECK_MSG(volume > 0.0 && area > 0.0 && speed_of_sound > 0.0,
                  "V = " << volume << ", S = " << area << ", c = " << speed_of_sound);
  RASSL_CHECK_MSG(mean_absorption >= 0.0 && air_attenuation >= 0.0,
                  "a = " << mean_absorption << ", m = " << air_attenuation);
  if (mean_absorption >= 1.0) return 0.0;
  const double losses = -area * std::log1p(-mean_absorption) + 4.0 * air_attenuation * volume;
  if (!(losses > 0.0)) return std::numeric_limits<double>::infinity();
  return 24.0 * std::numbers::ln10 * volume / (speed_of_sound * losses);
}

RoomStatistics ComputeRoomStatistics(const TriangleMesh& mesh,
                                     const std::vector<std::array<double, 7>>& surface_absorption,
                                     const std::array<double, 7>& air_attenuation,
                                     double speed_of_sound) {
  RASSL_CHECK_EQ(surface_absorption.size(), mesh.surface_names.size());
  RoomStatistics room;
  room.volume = AirVolume(mesh);
  room.surface_areas = SurfaceAreas(mesh);
  for (double a : room.surface_areas) room.area += a;
  RASSL_CHECK_MSG(room.volume > 0.0 && room.area > 0.0,
                  "V = " << room.volume << ", S = " << room.area << " (mesh not air-oriented?)");
  room.mean_free_path = 4.0 * room.volume / room.area;
  // Area-weighted absorption and Eyring's T60, band by band.
  for (size_t b = 0; b < kOctaveBandsHz.size(); ++b) {
    double absorbed = 0.0;
    for (size_t s = 0; s < room.surface_areas.size(); ++s) {
      absorbed += room.surface_areas[s] * surface_absorption[s][b];
    }
    room.mean_absorption[b] = absorbed / room.area;
    room.t60[b] = EyringT60(room.volume, room.area, room.mean_absorption[b], air_attenuation[b],
                            speed_of_sound);
  }
  return room;
}

}  // namespace rassl::sim
