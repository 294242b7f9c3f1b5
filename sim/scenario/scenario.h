// A scenario: everything `rassl simulate` needs to render a synthetic
// experiment (room, materials, air, sources, array motion, front end, map
// model, seed). Read from TOML by LoadScenario (sim/scenario/scenario.cpp); every key,
// its unit and default is documented in scenes/README.md.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/air.h"
#include "core/pose.h"
#include "sim/mesh/mesh_frame.h"

namespace rassl::sim {

// The highest reflection order a scenario may ask for; the number of image
// sources grows as faces^order, so beyond this a frame takes minutes.
inline constexpr int kMaxReflectionOrder = 8;

// Octave bands 125 Hz .. 8 kHz, the centres of MaterialSpec::absorption.
inline constexpr std::array<double, 7> kOctaveBandsHz = {125, 250, 500, 1000, 2000, 4000, 8000};

struct MaterialSpec {
  std::string surface;                 // a surface name of the mesh
  std::array<double, 7> absorption{};  // energy absorption per octave band, each in [0, 1]
};

struct Waypoint {
  double time = 0.0;                                   // s
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // world, m
};

struct PoseWaypoint {
  double time = 0.0;  // s
  Pose pose;          // world_T_array
};

struct SignalSchedule {
  enum class Kind { kContinuous, kPeriodic, kIntervals };
  Kind kind = Kind::kContinuous;
  double on_duration = 0.0;                          // kPeriodic: s sounding ...
  double off_duration = 0.0;                         // ... then s silent, repeating
  double start = 0.0;                                // kPeriodic: s, time of the first onset
  std::vector<std::pair<double, double>> intervals;  // kIntervals: [begin, end) in s
};

// What a source emits when audio is rendered ([sources.sound]).
struct SoundSpec {
  enum class Kind { kClap, kTone, kFile };
  Kind kind = Kind::kClap;
  double duration = 0.01;      // s, a clap's or tone burst's length; 0 for a file
  double level = 1.0;          // relative amplitude of the emitted signal
  std::filesystem::path file;  // kFile: a mono WAV at the audio sample rate, resolved
};

struct SourceSpec {
  std::string name;
  SoundSpec sound;
  std::vector<Waypoint> trajectory;  // times increasing; held before the first and after the last
  SignalSchedule schedule;
  double frequency = 3150.0;  // representative frequency, Hz
  double power = 1.0;         // relative source energy per frame
};

struct AirSpec {
  AirConditions conditions;
  std::optional<double> speed_of_sound;  // m/s; overrides the value from temperature
  bool absorption = true;                // ISO 9613-1 attenuation on or off
};

struct FrontEndSpec {
  // The named preset the values start from ("ideal" or "paper"; "custom" for
  // a spec built in code). Overriding a field in a scenario keeps the name
  // and lists the field in `overrides`.
  std::string preset = "paper";
  double detection_floor_db = 30.0;    // drop arrivals this far below the strongest; <= 0: none
  double merge_angle_deg = 0.0;        // merge arrivals closer than this; 0: no merging
  int max_directions = 0;              // at most this many per frame; 0: no cap
  double angular_noise_deg = 0.0;      // std. deviation of the angular error (von Mises-Fisher)
  double energy_noise_db = 0.0;        // std. deviation of the energy error
  double miss_probability = 0.0;       // chance each reported arrival is missed
  double clutter_rate = 0.0;           // mean number of spurious directions per frame (Poisson)
  double delay_noise = 0.0;            // s, std. deviation of each arrival time (delays: x sqrt 2)
  bool report_direction_std = false;   // write direction_std_deg = angular_noise_deg per signal
  std::vector<std::string> overrides;  // scenario keys that replaced the preset's value
};

// A SLAM map's global offset is centimetres; 10 m of standard deviation
// already puts the map beside the room (1e6 m overflowed the voxel keys'
// conversion: a hostile sweep).
inline constexpr double kMaxPoseErrorPosition = 10.0;  // m

struct MapModelSpec {
  double resolution = 0.1;             // voxel edge, m
  double jitter = 0.0;                 // chance a surface voxel is moved to a random neighbour
  double hole_rate = 0.0;              // chance a surface voxel is dropped
  double outlier_rate = 0.0;           // spurious voxels, as a fraction of the surface voxels
  double pose_error_position = 0.0;    // std. deviation of the map's global offset, m
  double pose_error_angle_deg = 0.0;   // std. deviation of the map's global rotation, degrees
  std::string preset;                  // the named preset the values start from, if any
  std::vector<std::string> overrides;  // scenario keys that replaced the preset's value
};

// Audio rendering ([audio]); without the table no recording is rendered.
struct AudioSpec {
  double sample_rate = 16000.0;  // Hz
  double snr_db = 20.0;          // sensor noise below the arriving sound's power
  bool reverb_tail = true;       // a diffuse late tail after the rendered orders
  bool random_onsets = false;    // bursts start at a seeded random time in their frame
  // Microphone positions in the array frame, m; default: CubeArray's 0.3 m cube.
  std::vector<Eigen::Vector3d> microphones;
};

// A named time span scored on its own by `rassl evaluate` (the paper splits
// its moving-source run into the parts left and right of the robot).
struct TimeWindow {
  std::string name;
  double begin = 0.0;  // s
  double end = 0.0;    // s
};

struct Scenario {
  std::filesystem::path file;  // the scenario file itself
  std::string name;
  std::filesystem::path mesh;           // resolved relative to the scenario file's folder
  MeshFrame mesh_frame;                 // keys mesh_up, mesh_unit_scale (default z-up metres)
  std::vector<MaterialSpec> materials;  // in file order, surface names unique
  // Absorption of every mesh surface not named in `materials` ([materials]
  // key `default`); without it such a surface is an error at simulation.
  std::optional<std::array<double, 7>> default_absorption;
  AirSpec air;
  std::vector<SourceSpec> sources;
  std::vector<PoseWaypoint> array;  // the array's pose over time
  double frame_rate = 10.0;         // frames per second
  double duration = 10.0;           // s
  int max_order = 4;                // maximum reflection order of the rendered paths
  FrontEndSpec front_end;
  MapModelSpec map;
  long map_resolution_line = 0;  // the line of [map] resolution (0: the preset's)
  uint64_t seed = 1;
  std::vector<TimeWindow> windows;
  std::optional<AudioSpec> audio;
};

// Reads and checks a scenario; throws rassl::Error naming the file, line and
// key for an unknown key, a missing key, a wrong type or an impossible value.
// Also refuses a mesh file that does not exist.
Scenario LoadScenario(const std::filesystem::path& path);

// The same from text already in memory; `file` names it in errors and
// anchors the relative mesh path. With check_files false the mesh file need
// not exist (for the fuzzer and for tests that build scenarios in code).
Scenario ParseScenario(std::string_view text, const std::filesystem::path& file,
                       bool check_files = true);

// The scenario's speed of sound in m/s: `speed_of_sound` if given, else
// rassl::SpeedOfSound of the air's temperature.
double SpeedOfSound(const AirSpec& air);

// The octave-band absorption of a mesh surface: its [materials] entry, else
// the default, else nullopt.
std::optional<std::array<double, 7>> FindAbsorption(const Scenario& scenario,
                                                    std::string_view surface);

// The absorption at a frequency (Hz, > 0): the value of the octave band
// nearest on a log-frequency scale (clamped to the 125 Hz and 8 kHz bands).
double AbsorptionAt(const std::array<double, 7>& bands, double frequency);

}  // namespace rassl::sim
