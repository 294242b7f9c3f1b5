// The pipeline for Python: rassl.simulate (a scenario rendered into records,
// a map and a recording), rassl.Localizer (frame by frame), rassl.doa
// (directions from a numpy recording).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "core/doa/doa.h"
#include "core/doa/doa_observations.h"
#include "core/error.h"
#include "core/formats/estimate_io.h"
#include "core/formats/microphone_array.h"
#include "core/formats/observation_io.h"
#include "core/formats/truth_io.h"
#include "core/localize/localizer.h"
#include "python/json_bridge.h"
#include "python/recording.h"
#include "sim/scenario/scenario.h"
#include "sim/simulator.h"
#include "tools/localizer_options.h"

namespace rassl::python {

namespace fs = std::filesystem;

MicrophoneArray ArrayFromDict(const py::dict& d);
py::dict ArrayDict(const MicrophoneArray& array);

namespace {

py::dict Simulate(const fs::path& scenario_path, std::optional<uint64_t> seed) {
  const sim::Scenario scenario = sim::LoadScenario(scenario_path);
  const uint64_t s = seed.value_or(scenario.seed);
  const sim::Simulator simulator(scenario);
  py::list observations;
  py::list truth;
  {
    const std::vector<sim::SimulatedFrame> frames = simulator.Run(s);
    for (const sim::SimulatedFrame& f : frames) {
      observations.append(ToDict(f.observation, WriteObservationLine));
      truth.append(ToDict(f.truth, WriteTruthLine));
    }
  }
  py::dict out;
  out["observations"] = observations;
  out["truth"] = truth;
  out["map"] = simulator.RenderMap(s);
  out["recording"] = py::none();
  out["array"] = py::none();
  if (scenario.audio) {
    sim::AudioRecording recording = simulator.RenderAudio(s);
    out["array"] = ArrayDict(recording.array);
    out["sample_rate"] = recording.audio.sample_rate;
    out["recording"] = ToNumpy(std::move(recording.audio));
  }
  return out;
}

// A localizer that owns its map, so that Python's garbage collector cannot
// free the map under it.
class PyLocalizer {
 public:
  PyLocalizer(VoxelMap map, const LocalizerOptions& options)
      : map_(std::make_unique<VoxelMap>(std::move(map))) {
    if (map_->empty()) throw Error("map", 0, "the map has no occupied voxel");
    if (const std::string bad = options.Validate(); !bad.empty()) throw Error("options", 0, bad);
    localizer_ = std::make_unique<Localizer>(*map_, options);
  }

  py::object Process(const py::handle& frame) {
    const Observation o = ParseObservationLine(DumpsRecord(frame), "frame", ++frames_);
    return ToDict(localizer_->ProcessFrame(o), WriteEstimateLine);
  }

 private:
  std::unique_ptr<VoxelMap> map_;
  std::unique_ptr<Localizer> localizer_;
  long frames_ = 0;
};

py::list Doa(const py::array_t<float, py::array::c_style | py::array::forcecast>& recording,
             const py::dict& array_dict, double frame_rate, double window, int max_directions,
             double speed_of_sound, double activity_db, double activity_rise_db) {
  const MicrophoneArray array = ArrayFromDict(array_dict);
  const AudioBuffer audio = FromNumpy(recording, array.sample_rate);
  tools::CheckRecordingFitsArray(audio, "recording", array, "array");
  DoaOptions options;
  options.frame_rate = frame_rate;
  options.window = window;
  options.max_directions = max_directions;
  options.speed_of_sound = speed_of_sound;
  options.activity_db = activity_db;
  options.activity_rise_db = activity_rise_db;
  if (!options.IsValid()) throw Error("doa options", 0, "out of range (see rassl doa --help)");
  if (audio.Duration() * frame_rate > static_cast<double>(kMaxDoaFrames)) {
    throw Error("recording", 0, "more frames than a run may have (10^7)");
  }
  const DirectionFinder finder(array, options);
  py::list out;
  for (const Observation& o :
       tools::ToObservations(finder.Run(audio), [](double) { return Pose{}; })) {
    out.append(ToDict(o, WriteObservationLine));
  }
  return out;
}

}  // namespace

void AddPipeline(py::module_& m) {
  m.def("simulate", &Simulate, py::arg("scenario"), py::arg("seed") = py::none(),
        "Render a scenario file: {'observations': [dict], 'truth': [dict], 'map': Map, "
        "'recording': float32 array (channels, samples) or None, 'array': dict or None, "
        "'sample_rate': Hz (with audio)}. seed defaults to the scenario's.");

  py::class_<PyLocalizer>(m, "Localizer",
                          "The reflection-aware localizer, frame by frame (rassl localize).")
      // The defaults are `rassl localize`'s (tools/localizer_options.h), by
      // construction: the same struct, finished by the same function.
      .def(py::init([](VoxelMap map, uint64_t seed, int max_order, int particles, int pool_frames,
                       double process_noise, const std::string& likelihood, const std::string& init,
                       int edge_branches) {
             tools::LocalizerCliOptions cli;
             cli.options.seed = seed;
             cli.options.tracer.max_order = max_order;
             cli.options.tracer.max_edge_branches = edge_branches;
             cli.options.filter.num_particles = particles;
             cli.options.pool_frames = pool_frames;
             cli.options.process_noise = process_noise;
             cli.likelihood = likelihood;
             cli.init = init;
             if (likelihood != "robust" && likelihood != "paper") {
               throw Error("likelihood", 0, "must be \"robust\" or \"paper\"");
             }
             if (init != "rays" && init != "uniform") {
               throw Error("init", 0, "must be \"rays\" or \"uniform\"");
             }
             try {
               tools::FinishLocalizerOptions("Localizer", cli);
             } catch (const CLI::ValidationError& e) {
               throw Error("Localizer", 0, e.what());
             }
             return std::make_unique<PyLocalizer>(std::move(map), cli.options);
           }),
           py::arg("map"), py::arg("seed") = 0,
           py::arg("max_order") = tools::LocalizerCliOptions{}.options.tracer.max_order,
           py::arg("particles") = tools::LocalizerCliOptions{}.options.filter.num_particles,
           py::arg("pool_frames") = tools::LocalizerCliOptions{}.options.pool_frames,
           py::arg("process_noise") = tools::LocalizerCliOptions{}.options.process_noise,
           py::arg("likelihood") = tools::LocalizerCliOptions{}.likelihood,
           py::arg("init") = tools::LocalizerCliOptions{}.init,
           py::arg("edge_branches") = tools::LocalizerCliOptions{}.options.tracer.max_edge_branches)
      .def("process", &PyLocalizer::Process, py::arg("frame"),
           "One observation (dict, rassl.observation/1) in, its estimate (dict, "
           "rassl.estimate/1) out.");

  m.def("doa", &Doa, py::arg("recording"), py::arg("array"),
        py::arg("frame_rate") = DoaOptions{}.frame_rate, py::arg("window") = DoaOptions{}.window,
        py::arg("max_directions") = DoaOptions{}.max_directions,
        py::arg("speed_of_sound") = DoaOptions{}.speed_of_sound,
        py::arg("activity_db") = DoaOptions{}.activity_db,
        py::arg("activity_rise_db") = DoaOptions{}.activity_rise_db,
        "Directions of arrival per frame from a float32 recording (channels, samples) of "
        "`array` (a dict as read_array gives), as observation dicts (array at the origin); "
        "the options as rassl doa's (--activity-db, --activity-rise-db, ...).");
}

}  // namespace rassl::python
