// Scenario files: their sections, read strictly (issue 2 section 2,
// bad-input.md row "scenario file") with the reader of sim/scenario/strict_toml.h.
// Every table is read through a KeyReader that knows the table's allowed keys
// and refuses any other at once, and every value is checked for type,
// finiteness and range where it is read, with the line and column toml++
// recorded for it. The format is documented, key by key, in scenes/README.md.
#include "sim/scenario/scenario.h"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <initializer_list>
#include <iterator>
#include <set>
#include <sstream>

#include "core/audio.h"
#include "core/check.h"
#include "core/error.h"
#include "core/formats/input_file.h"
#include "core/formats/microphone_array.h"
#include "sim/scenario/presets.h"
#include "sim/scenario/strict_toml.h"

namespace rassl::sim {
namespace {

// Limits that keep a run finite and meaningful: a periodic schedule faster
// than 100 Hz is far below any front end's frame; front ends run at up to
// some hundred frames per second; a day of simulated time is more than any
// experiment here needs.
constexpr double kMinPeriod = 0.01;  // s
// The finest map: a SLAM map's voxels are centimetres at best, and below
// that the voxelizer's column cap refuses a classroom (issue 11: 0.001 m was
// accepted here, then refused by the voxelizer without file or line).
constexpr double kMinMapResolution = 0.01;  // m
constexpr double kMaxFrameRate = 1000.0;    // frames/s
constexpr double kMaxDuration = 86400.0;    // s
constexpr double kMaxFrames = 1e7;          // duration x frame_rate
// Audio: telephone band to studio rates; an SNR beyond 200 dB is below
// float resolution anyway; the microphones obey the array file's limits
// (core/formats/microphone_array.h).
constexpr double kMinSampleRate = 8000.0;    // Hz
constexpr double kMaxSampleRate = 192000.0;  // Hz
constexpr double kMaxSnrDb = 200.0;
constexpr double kMaxSoundLevel = 1e6;
// A source's power is relative (1: the default); 1e12 is 120 dB above it,
// and 1e308 overflowed its paths' energies to infinity (a hostile sweep:
// an abort in the front-end model).
constexpr double kMaxSourcePower = 1e12;
// The front-end model's energy error: 60 dB of standard deviation is already
// no information; 1e308 dB overflowed the energies (an abort in the writer).
constexpr double kMaxEnergyNoiseDb = 60.0;
// Spurious directions per frame (Poisson mean): far above any front end's,
// and under the observation reader's 1024 signals a frame; 1e9 ran out of
// memory drawing them.
constexpr double kMaxClutterRate = 100.0;

using namespace strict_toml;  // the reader this file is written in

// ---- Sections.

// One absorption entry: a number for every band, or an array of 7.
std::array<double, 7> ReadAbsorption(const Context& ctx, const toml::node& node,
                                     const std::string& path) {
  std::array<double, 7> bands{};
  if (node.is_array()) {
    const toml::array& a = ToArray(ctx, node, path, bands.size());
    for (size_t i = 0; i < bands.size(); ++i) {
      bands[i] = ToDouble(ctx, a[i], Index(path, i));
      CheckClosedRange(ctx, a[i], Index(path, i), bands[i], 0.0, 1.0);
    }
    return bands;
  }
  if (!node.is_number()) {
    Fail(ctx, node, path,
         "expected a number or an array of 7 numbers (125 Hz .. 8 kHz), got " + TypeName(node));
  }
  const double value = ToDouble(ctx, node, path);
  CheckClosedRange(ctx, node, path, value, 0.0, 1.0);
  bands.fill(value);
  return bands;
}

void ReadMaterials(const Context& ctx, const toml::node& node, Scenario& scenario) {
  const toml::table& table = ToTable(ctx, node, "materials");
  for (const auto& [key, value] : table) {
    const std::string name(key.str());
    const std::string path = "materials." + name;
    if (name.empty()) FailAt(ctx, key.source(), "materials: empty surface name");
    const std::array<double, 7> bands = ReadAbsorption(ctx, value, path);
    if (name == "default") {
      scenario.default_absorption = bands;
    } else {
      scenario.materials.push_back({name, bands});
    }
  }
}

void ReadAir(const Context& ctx, const toml::node& node, AirSpec& air) {
  KeyReader r(
      ctx, ToTable(ctx, node, "air"), "air",
      {"temperature_c", "relative_humidity", "pressure_kpa", "speed_of_sound", "absorption"});
  // ISO 9613-1's formulae are stated for about -20 .. 50 degrees C; a little
  // beyond is still physics, much beyond is a typo.
  ReadDouble(r, "temperature_c", air.conditions.temperature_c, InRange(-50.0, 60.0));
  ReadDouble(r, "relative_humidity", air.conditions.relative_humidity, InRange(0.0, 100.0));
  ReadDouble(r, "pressure_kpa", air.conditions.pressure_kpa, Positive());
  double c = 0.0;
  // The range the direction finder accepts (core/doa/doa.h), which
  // `evaluate --front-end audio` hands it to.
  if (ReadDouble(r, "speed_of_sound", c, InRange(100.0, 5000.0))) air.speed_of_sound = c;
  if (const toml::node* n = r.Get("absorption"))
    air.absorption = ToBool(ctx, *n, r.Path("absorption"));
}

// Waypoint times must be strictly increasing.
void CheckIncreasing(const Context& ctx, const toml::node& node, const std::string& path,
                     double previous, double time, size_t index) {
  if (index > 0 && !(time > previous)) {
    std::ostringstream what;
    what << "times must increase strictly (previous waypoint at " << previous << " s)";
    Fail(ctx, node, path, what.str());
  }
}

// At least one waypoint in [0, duration]: a trajectory wholly outside the run
// is never sampled, most likely a unit mistake.
template <typename W>
void CheckSampled(const Context& ctx, const toml::node& node, const std::string& path,
                  const std::vector<W>& trajectory, double duration) {
  const bool sampled = std::any_of(trajectory.begin(), trajectory.end(),
                                   [&](const W& w) { return w.time >= 0.0 && w.time <= duration; });
  if (!sampled) {
    std::ostringstream what;
    what << "no waypoint time in [0, duration = " << duration << " s]";
    FailAt(ctx, node.source(), path + ": " + what.str());
  }
}

std::vector<Waypoint> ReadTrajectory(const Context& ctx, const toml::node& node,
                                     const std::string& path) {
  const toml::array& a = ToArray(ctx, node, path);
  if (a.empty()) FailAt(ctx, node.source(), path + ": needs at least one waypoint");
  std::vector<Waypoint> trajectory;
  for (size_t i = 0; i < a.size(); ++i) {
    KeyReader w(ctx, ToTable(ctx, a[i], Index(path, i)), Index(path, i), {"time", "position"});
    Waypoint waypoint;
    const toml::node& time = w.Require("time");
    waypoint.time = ToDouble(ctx, time, w.Path("time"));
    CheckIncreasing(ctx, time, w.Path("time"), i > 0 ? trajectory.back().time : 0.0, waypoint.time,
                    i);
    waypoint.position = ToVector3(ctx, w.Require("position"), w.Path("position"));
    trajectory.push_back(waypoint);
  }
  return trajectory;
}

std::vector<PoseWaypoint> ReadPoseTrajectory(const Context& ctx, const toml::node& node,
                                             const std::string& path) {
  const toml::array& a = ToArray(ctx, node, path);
  if (a.empty()) FailAt(ctx, node.source(), path + ": needs at least one waypoint");
  std::vector<PoseWaypoint> trajectory;
  for (size_t i = 0; i < a.size(); ++i) {
    KeyReader w(ctx, ToTable(ctx, a[i], Index(path, i)), Index(path, i),
                {"time", "position", "orientation"});
    PoseWaypoint waypoint;
    const toml::node& time = w.Require("time");
    waypoint.time = ToDouble(ctx, time, w.Path("time"));
    CheckIncreasing(ctx, time, w.Path("time"), i > 0 ? trajectory.back().time : 0.0, waypoint.time,
                    i);
    waypoint.pose.position = ToVector3(ctx, w.Require("position"), w.Path("position"));
    if (const toml::node* q = w.Get("orientation")) {
      waypoint.pose.orientation = ToQuaternion(ctx, *q, w.Path("orientation"));
    }
    trajectory.push_back(waypoint);
  }
  return trajectory;
}

SignalSchedule ReadSchedule(const Context& ctx, const toml::node& node, const std::string& path) {
  SignalSchedule schedule;
  // "continuous" is the only string form.
  if (node.is_string()) {
    if (ToText(ctx, node, path) != "continuous") {
      Fail(ctx, node, path, "expected \"continuous\" or a table with period or intervals");
    }
    return schedule;
  }
  KeyReader r(ctx, ToTable(ctx, node, path), path, {"period", "intervals"});
  const toml::node* period = r.Get("period");
  const toml::node* intervals = r.Get("intervals");
  if ((period == nullptr) == (intervals == nullptr)) {
    FailAt(ctx, node.source(), path + ": give exactly one of period or intervals");
  }
  // Periodic: on for `on` s, off for `off` s, from `start`.
  if (period != nullptr) {
    KeyReader p(ctx, ToTable(ctx, *period, r.Path("period")), r.Path("period"),
                {"on", "off", "start"});
    schedule.kind = SignalSchedule::Kind::kPeriodic;
    const toml::node& on = p.Require("on");
    schedule.on_duration = ToDouble(ctx, on, p.Path("on"));
    CheckPositive(ctx, on, p.Path("on"), schedule.on_duration);
    const toml::node& off = p.Require("off");
    schedule.off_duration = ToDouble(ctx, off, p.Path("off"));
    CheckNonNegative(ctx, off, p.Path("off"), schedule.off_duration);
    if (!(schedule.on_duration + schedule.off_duration >= kMinPeriod)) {
      std::ostringstream what;
      what << "on + off must be >= " << kMinPeriod << " s";
      Fail(ctx, off, p.Path("off"), what.str());
    }
    ReadDouble(p, "start", schedule.start, AnyFinite());
    return schedule;
  }
  // Intervals: [[begin, end], ...], each begin < end, in increasing order.
  schedule.kind = SignalSchedule::Kind::kIntervals;
  const std::string ipath = r.Path("intervals");
  const toml::array& a = ToArray(ctx, *intervals, ipath);
  for (size_t i = 0; i < a.size(); ++i) {
    const toml::array& span = ToArray(ctx, a[i], Index(ipath, i), 2);
    const double begin = ToDouble(ctx, span[0], Index(Index(ipath, i), 0));
    const double end = ToDouble(ctx, span[1], Index(Index(ipath, i), 1));
    if (!(begin < end)) Fail(ctx, span[1], Index(Index(ipath, i), 1), "end must be > begin");
    if (!schedule.intervals.empty() && begin < schedule.intervals.back().second) {
      Fail(ctx, span[0], Index(Index(ipath, i), 0),
           "intervals must be in increasing order and must not overlap");
    }
    schedule.intervals.emplace_back(begin, end);
  }
  return schedule;
}

// [sources.sound]: kind (clap, tone, file), duration, level, file. A burst
// lasts at most one frame (one burst starts at every frame); a file plays
// continuously and has no duration.
SoundSpec ReadSound(const Context& ctx, const toml::node& node, const std::string& path,
                    const std::filesystem::path& scenario_file, double frame_period,
                    bool check_files) {
  KeyReader r(ctx, ToTable(ctx, node, path), path, {"kind", "duration", "level", "file"});
  SoundSpec sound;
  if (const toml::node* n = r.Get("kind")) {
    const std::string kind = ToText(ctx, *n, r.Path("kind"));
    if (kind == "clap") {
      sound.kind = SoundSpec::Kind::kClap;
    } else if (kind == "tone") {
      sound.kind = SoundSpec::Kind::kTone;
      sound.duration = 0.05;
    } else if (kind == "file") {
      sound.kind = SoundSpec::Kind::kFile;
      sound.duration = 0.0;
    } else {
      Fail(ctx, *n, r.Path("kind"), "expected \"clap\", \"tone\" or \"file\"");
    }
  }
  const bool is_file = sound.kind == SoundSpec::Kind::kFile;
  // A burst's length: > 0 and within one frame.
  if (const toml::node* n = r.Get("duration")) {
    if (is_file) Fail(ctx, *n, r.Path("duration"), "a file source has no duration (it plays on)");
    sound.duration = ToDouble(ctx, *n, r.Path("duration"));
    CheckPositive(ctx, *n, r.Path("duration"), sound.duration);
    if (!(sound.duration <= frame_period * (1.0 + 1e-12))) {
      std::ostringstream what;
      what << "must be <= the frame period 1 / frame_rate = " << frame_period << " s";
      Fail(ctx, *n, r.Path("duration"), what.str());
    }
  } else if (!is_file && sound.duration > frame_period) {
    sound.duration = frame_period;
  }
  ReadDouble(r, "level", sound.level, InRange(0.0, kMaxSoundLevel));
  if (const toml::node* n = r.Get("level")) CheckPositive(ctx, *n, r.Path("level"), sound.level);
  // The WAV file, relative to the scenario's folder.
  const toml::node* file = r.Get("file");
  if (file != nullptr && !is_file) {
    Fail(ctx, *file, r.Path("file"), "only a sound of kind = \"file\" names a file");
  }
  if (is_file) {
    const toml::node& f = r.Require("file", "the WAV file of kind = \"file\"");
    const std::string text = ToText(ctx, f, r.Path("file"));
    if (text.empty()) Fail(ctx, f, r.Path("file"), "must name a WAV file");
    sound.file = std::filesystem::path(text);
    if (sound.file.is_relative()) sound.file = scenario_file.parent_path() / sound.file;
    if (check_files && !std::filesystem::is_regular_file(sound.file)) {
      Fail(ctx, f, r.Path("file"), "no such file: " + sound.file.string());
    }
  }
  return sound;
}

SourceSpec ReadSource(const Context& ctx, const toml::node& node, const std::string& path,
                      size_t index, double duration, double frame_period,
                      const std::filesystem::path& scenario_file, bool check_files) {
  KeyReader r(ctx, ToTable(ctx, node, path), path,
              {"name", "frequency", "power", "position", "trajectory", "schedule", "sound"});
  SourceSpec source;
  source.name = "source" + std::to_string(index);
  if (const toml::node* n = r.Get("name")) source.name = ToText(ctx, *n, r.Path("name"));
  ReadDouble(r, "frequency", source.frequency, Positive());
  ReadDouble(r, "power", source.power, PositiveAtMost(kMaxSourcePower));
  // Either a fixed position or a trajectory.
  const toml::node* position = r.Get("position");
  const toml::node* trajectory = r.Get("trajectory");
  if ((position == nullptr) == (trajectory == nullptr)) {
    FailAt(ctx, node.source(), path + ": give exactly one of position or trajectory");
  }
  if (position != nullptr) {
    source.trajectory = {{0.0, ToVector3(ctx, *position, r.Path("position"))}};
  } else {
    source.trajectory = ReadTrajectory(ctx, *trajectory, r.Path("trajectory"));
    CheckSampled(ctx, *trajectory, r.Path("trajectory"), source.trajectory, duration);
  }
  if (const toml::node* s = r.Get("schedule")) {
    source.schedule = ReadSchedule(ctx, *s, r.Path("schedule"));
  }
  if (const toml::node* s = r.Get("sound")) {
    source.sound = ReadSound(ctx, *s, r.Path("sound"), scenario_file, frame_period, check_files);
  } else {
    source.sound.duration = std::min(source.sound.duration, frame_period);
  }
  return source;
}

// [audio]: sample_rate, snr_db, reverb_tail, microphones (array frame).
AudioSpec ReadAudio(const Context& ctx, const toml::node& node) {
  KeyReader r(ctx, ToTable(ctx, node, "audio"), "audio",
              {"sample_rate", "snr_db", "reverb_tail", "random_onsets", "microphones"});
  AudioSpec audio;
  ReadDouble(r, "sample_rate", audio.sample_rate, WholeInRange(kMinSampleRate, kMaxSampleRate));
  ReadDouble(r, "snr_db", audio.snr_db, InRange(-kMaxSnrDb, kMaxSnrDb));
  if (const toml::node* n = r.Get("reverb_tail")) {
    audio.reverb_tail = ToBool(ctx, *n, r.Path("reverb_tail"));
  }
  if (const toml::node* n = r.Get("random_onsets")) {
    audio.random_onsets = ToBool(ctx, *n, r.Path("random_onsets"));
  }
  const toml::node* mics = r.Get("microphones");
  if (mics == nullptr) return audio;
  // Between 2 and 64 microphones, 1 mm apart at least, within 10 m.
  const toml::array& a = ToArray(ctx, *mics, "audio.microphones");
  if (a.size() < static_cast<size_t>(kMinMicrophones) ||
      a.size() > static_cast<size_t>(kMaxMicrophones)) {
    Fail(ctx, *mics, "audio.microphones",
         fmt::format("needs {} to {} microphones, got {}", kMinMicrophones, kMaxMicrophones,
                     a.size()));
  }
  for (size_t i = 0; i < a.size(); ++i) {
    const std::string path = Index("audio.microphones", i);
    const Eigen::Vector3d p = ToVector3(ctx, a[i], path);
    for (size_t j = 0; j < audio.microphones.size(); ++j) {
      const double distance = (p - audio.microphones[j]).norm();
      if (distance < kMinMicrophoneSpacing) {
        Fail(ctx, a[i], path,
             fmt::format("closer than {:g} mm to microphone {}", 1e3 * kMinMicrophoneSpacing, j));
      }
      if (distance > kMaxArrayAperture) {
        Fail(ctx, a[i], path,
             fmt::format("more than {:g} m from microphone {}", kMaxArrayAperture, j));
      }
    }
    audio.microphones.push_back(p);
  }
  return audio;
}

std::vector<PoseWaypoint> ReadArray(const Context& ctx, const toml::node& node, double duration) {
  KeyReader r(ctx, ToTable(ctx, node, "array"), "array", {"position", "orientation", "trajectory"});
  const toml::node* position = r.Get("position");
  const toml::node* orientation = r.Get("orientation");
  const toml::node* trajectory = r.Get("trajectory");
  if ((position == nullptr) == (trajectory == nullptr)) {
    FailAt(ctx, node.source(), "array: give exactly one of position or trajectory");
  }
  // A fixed pose.
  if (position != nullptr) {
    PoseWaypoint waypoint;
    waypoint.pose.position = ToVector3(ctx, *position, "array.position");
    if (orientation != nullptr) {
      waypoint.pose.orientation = ToQuaternion(ctx, *orientation, "array.orientation");
    }
    return {waypoint};
  }
  if (orientation != nullptr) {
    Fail(ctx, *orientation, "array.orientation",
         "with a trajectory, give orientation in each waypoint");
  }
  std::vector<PoseWaypoint> poses = ReadPoseTrajectory(ctx, *trajectory, "array.trajectory");
  CheckSampled(ctx, *trajectory, "array.trajectory", poses, duration);
  return poses;
}

// The preset named by `preset` (default "paper"), then the overrides.
FrontEndSpec ReadFrontEnd(const Context& ctx, const toml::node* node) {
  if (node == nullptr) return *FrontEndPreset("paper");
  KeyReader r(ctx, ToTable(ctx, *node, "front_end"), "front_end",
              {"preset", "detection_floor_db", "merge_angle_deg", "max_directions",
               "angular_noise_deg", "energy_noise_db", "miss_probability", "clutter_rate",
               "delay_noise", "report_direction_std"});
  std::string name = "paper";
  const toml::node* preset = r.Get("preset");
  if (preset != nullptr) name = ToText(ctx, *preset, "front_end.preset");
  std::optional<FrontEndSpec> spec = FrontEndPreset(name);
  if (!spec) Fail(ctx, *preset, "front_end.preset", "expected \"ideal\" or \"paper\"");
  // Overrides of single fields, each recorded.
  auto note = [&](bool set, const char* key) {
    if (set) spec->overrides.emplace_back(key);
  };
  note(ReadDouble(r, "detection_floor_db", spec->detection_floor_db, AnyFinite()),
       "detection_floor_db");
  note(ReadDouble(r, "merge_angle_deg", spec->merge_angle_deg, InRange(0.0, 180.0)),
       "merge_angle_deg");
  if (const toml::node* n = r.Get("max_directions")) {
    const int64_t value = ToInteger(ctx, *n, "front_end.max_directions");
    if (value < 0 || value > 1000) {
      Fail(ctx, *n, "front_end.max_directions", "must be in [0, 1000] (0: no cap)");
    }
    spec->max_directions = static_cast<int>(value);
    note(true, "max_directions");
  }
  note(ReadDouble(r, "angular_noise_deg", spec->angular_noise_deg, InRange(0.0, 180.0)),
       "angular_noise_deg");
  note(ReadDouble(r, "energy_noise_db", spec->energy_noise_db, InRange(0.0, kMaxEnergyNoiseDb)),
       "energy_noise_db");
  note(ReadDouble(r, "miss_probability", spec->miss_probability, InRange(0.0, 1.0)),
       "miss_probability");
  note(ReadDouble(r, "clutter_rate", spec->clutter_rate, InRange(0.0, kMaxClutterRate)),
       "clutter_rate");
  note(ReadDouble(r, "delay_noise", spec->delay_noise, InRange(0.0, 1.0)), "delay_noise");
  if (const toml::node* n = r.Get("report_direction_std")) {
    spec->report_direction_std = ToBool(ctx, *n, r.Path("report_direction_std"));
    note(true, "report_direction_std");
  }
  return *spec;
}

MapModelSpec ReadMap(const Context& ctx, const toml::node* node) {
  std::string name = "slam";
  if (node == nullptr) {
    MapModelSpec spec = *MapModelPreset(name);
    spec.preset = name;
    return spec;
  }
  KeyReader r(ctx, ToTable(ctx, *node, "map"), "map",
              {"preset", "resolution", "jitter", "hole_rate", "outlier_rate", "pose_error_position",
               "pose_error_angle_deg"});
  const toml::node* preset = r.Get("preset");
  if (preset != nullptr) name = ToText(ctx, *preset, "map.preset");
  std::optional<MapModelSpec> spec = MapModelPreset(name);
  if (!spec) Fail(ctx, *preset, "map.preset", "expected \"ideal\" or \"slam\"");
  spec->preset = name;
  // Overrides of single fields, each recorded.
  auto note = [&](bool set, const char* key) {
    if (set) spec->overrides.emplace_back(key);
  };
  // 1 cm .. 10 m; the simulator also refuses, at this line, a resolution too
  // fine for the mesh (the voxelizer's column cap, sim/models/voxelizer.h).
  note(ReadDouble(r, "resolution", spec->resolution, InRange(kMinMapResolution, 10.0)),
       "resolution");
  note(ReadDouble(r, "jitter", spec->jitter, InRange(0.0, 1.0)), "jitter");
  note(ReadDouble(r, "hole_rate", spec->hole_rate, InRange(0.0, 1.0)), "hole_rate");
  note(ReadDouble(r, "outlier_rate", spec->outlier_rate, InRange(0.0, 1.0)), "outlier_rate");
  note(ReadDouble(r, "pose_error_position", spec->pose_error_position,
                  InRange(0.0, kMaxPoseErrorPosition)),
       "pose_error_position");
  note(ReadDouble(r, "pose_error_angle_deg", spec->pose_error_angle_deg, InRange(0.0, 180.0)),
       "pose_error_angle_deg");
  return *spec;
}

std::vector<TimeWindow> ReadWindows(const Context& ctx, const toml::node& node, double duration) {
  const toml::array& a = ToArray(ctx, node, "windows");
  std::vector<TimeWindow> windows;
  std::set<std::string> names;
  for (size_t i = 0; i < a.size(); ++i) {
    const std::string path = Index("windows", i);
    KeyReader r(ctx, ToTable(ctx, a[i], path), path, {"name", "begin", "end"});
    TimeWindow window;
    const toml::node& name = r.Require("name");
    window.name = ToText(ctx, name, r.Path("name"));
    if (window.name.empty() || !names.insert(window.name).second) {
      Fail(ctx, name, r.Path("name"), "window names must be non-empty and unique");
    }
    const toml::node& begin = r.Require("begin");
    window.begin = ToDouble(ctx, begin, r.Path("begin"));
    CheckClosedRange(ctx, begin, r.Path("begin"), window.begin, 0.0, duration);
    const toml::node& end = r.Require("end");
    window.end = ToDouble(ctx, end, r.Path("end"));
    CheckClosedRange(ctx, end, r.Path("end"), window.end, 0.0, duration);
    if (!(window.begin < window.end)) Fail(ctx, end, r.Path("end"), "end must be > begin");
    windows.push_back(window);
  }
  return windows;
}

Scenario ReadScenario(const Context& ctx, const toml::table& root,
                      const std::filesystem::path& file, bool check_files) {
  KeyReader r(
      ctx, root, "",
      {"name", "mesh", "mesh_up", "mesh_unit_scale", "duration", "frame_rate", "max_order", "seed",
       "materials", "air", "sources", "array", "front_end", "map", "windows", "audio"});
  Scenario scenario;
  scenario.file = file;
  scenario.name = file.stem().string();
  if (const toml::node* n = r.Get("name")) scenario.name = ToText(ctx, *n, "name");

  // The run's length and rate come first: other checks refer to them.
  const toml::node& duration = r.Require("duration");
  scenario.duration = ToDouble(ctx, duration, "duration");
  CheckPositive(ctx, duration, "duration", scenario.duration);
  CheckClosedRange(ctx, duration, "duration", scenario.duration, 0.0, kMaxDuration);
  if (ReadDouble(r, "frame_rate", scenario.frame_rate, Positive())) {
    const toml::node& rate = *r.Get("frame_rate");
    CheckClosedRange(ctx, rate, "frame_rate", scenario.frame_rate, 0.0, kMaxFrameRate);
    if (!(scenario.duration * scenario.frame_rate <= kMaxFrames)) {
      std::ostringstream what;
      what << "duration x frame_rate must be <= " << kMaxFrames << " frames";
      Fail(ctx, rate, "frame_rate", what.str());
    }
  }
  if (const toml::node* n = r.Get("max_order")) {
    const int64_t order = ToInteger(ctx, *n, "max_order");
    if (order < 0 || order > kMaxReflectionOrder) {
      Fail(ctx, *n, "max_order", "must be in [0, " + std::to_string(kMaxReflectionOrder) + "]");
    }
    scenario.max_order = static_cast<int>(order);
  }
  if (const toml::node* n = r.Get("seed")) {
    const int64_t seed = ToInteger(ctx, *n, "seed");
    if (seed < 0) Fail(ctx, *n, "seed", "must be >= 0");
    scenario.seed = static_cast<uint64_t>(seed);
  }

  // The mesh, relative to the scenario's folder.
  const toml::node& mesh = r.Require("mesh");
  const std::string mesh_text = ToText(ctx, mesh, "mesh");
  if (mesh_text.empty()) Fail(ctx, mesh, "mesh", "must name a mesh file");
  scenario.mesh = std::filesystem::path(mesh_text);
  if (scenario.mesh.is_relative()) scenario.mesh = file.parent_path() / scenario.mesh;
  if (check_files && !std::filesystem::is_regular_file(scenario.mesh)) {
    Fail(ctx, mesh, "mesh", "no such file: " + scenario.mesh.string());
  }

  // The mesh's up axis and unit (default z-up metres, rassl's own frame).
  if (const toml::node* n = r.Get("mesh_up")) {
    const std::string up = ToText(ctx, *n, "mesh_up");
    if (up != "x" && up != "y" && up != "z") {
      Fail(ctx, *n, "mesh_up", "must be \"x\", \"y\" or \"z\" (the mesh's up axis)");
    }
    scenario.mesh_frame.up = up[0];
  }
  ReadDouble(r, "mesh_unit_scale", scenario.mesh_frame.unit_scale, Positive());

  if (const toml::node* n = r.Get("materials")) ReadMaterials(ctx, *n, scenario);
  if (const toml::node* n = r.Get("air")) ReadAir(ctx, *n, scenario.air);

  // Sources: at least one, names unique.
  const toml::node& sources = r.Require("sources", "at least one [[sources]] table");
  const toml::array& list = ToArray(ctx, sources, "sources");
  if (list.empty()) FailAt(ctx, sources.source(), "sources: needs at least one source");
  std::set<std::string> names;
  for (size_t i = 0; i < list.size(); ++i) {
    scenario.sources.push_back(ReadSource(ctx, list[i], Index("sources", i), i, scenario.duration,
                                          1.0 / scenario.frame_rate, file, check_files));
    if (!names.insert(scenario.sources.back().name).second) {
      FailAt(ctx, list[i].source(),
             Index("sources", i) + ".name: duplicate source name (\"" +
                 scenario.sources.back().name + "\")");
    }
  }

  scenario.array = ReadArray(ctx, r.Require("array", "an [array] table"), scenario.duration);
  scenario.front_end = ReadFrontEnd(ctx, r.Get("front_end"));
  scenario.map = ReadMap(ctx, r.Get("map"));
  if (const toml::node* map = r.Get("map"); map != nullptr && map->is_table()) {
    if (const toml::node* resolution = map->as_table()->get("resolution")) {
      scenario.map_resolution_line = static_cast<long>(resolution->source().begin.line);
    }
  }
  if (const toml::node* n = r.Get("windows")) {
    scenario.windows = ReadWindows(ctx, *n, scenario.duration);
  }
  if (const toml::node* n = r.Get("audio")) {
    scenario.audio = ReadAudio(ctx, *n);
    // The recording is held in memory: at most kMaxAudioSamples samples
    // (duration x sample rate x microphones; 8 for the default cube).
    const double microphones = scenario.audio->microphones.empty()
                                   ? 8.0
                                   : static_cast<double>(scenario.audio->microphones.size());
    const double samples = std::ceil(scenario.duration * scenario.audio->sample_rate) * microphones;
    if (samples > static_cast<double>(kMaxAudioSamples)) {
      FailAt(
          ctx, n->source(),
          fmt::format("audio: duration {:g} s x sample_rate {:g} Hz x {:g} microphones is {:.3g} "
                      "samples, more than the {} a recording may have",
                      scenario.duration, scenario.audio->sample_rate, microphones, samples,
                      kMaxAudioSamples));
    }
  }
  return scenario;
}

}  // namespace

Scenario ParseScenario(std::string_view text, const std::filesystem::path& file, bool check_files) {
  const Context ctx{file.string()};
  const toml::table root = ParseDocument(ctx, text);
  return ReadScenario(ctx, root, file, check_files);
}

Scenario LoadScenario(const std::filesystem::path& path) {
  CheckInputFile(path, "a scenario file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path.string(), 0, "cannot open scenario file");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw Error(path.string(), 0, "cannot read scenario file");
  return ParseScenario(text, path);
}

double SpeedOfSound(const AirSpec& air) {
  return air.speed_of_sound ? *air.speed_of_sound : rassl::SpeedOfSound(air.conditions);
}

std::optional<std::array<double, 7>> FindAbsorption(const Scenario& scenario,
                                                    std::string_view surface) {
  for (const MaterialSpec& material : scenario.materials) {
    if (material.surface == surface) return material.absorption;
  }
  return scenario.default_absorption;
}

double AbsorptionAt(const std::array<double, 7>& bands, double frequency) {
  RASSL_CHECK_MSG(std::isfinite(frequency) && frequency > 0.0, "frequency = " << frequency);
  // Octave bands are equally spaced in log2(f): round to the nearest one.
  const double octaves = std::log2(frequency / kOctaveBandsHz[0]);
  const double index = std::clamp(std::round(octaves), 0.0, static_cast<double>(bands.size() - 1));
  return bands[static_cast<size_t>(index)];
}

}  // namespace rassl::sim
