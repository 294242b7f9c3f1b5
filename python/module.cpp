// `import rassl`: the file formats (this file) and the pipeline
// (pipeline.cpp: simulate, Localizer, doa) for Python. Records are the
// dicts of their JSON lines (json_bridge.h); recordings are numpy arrays of
// shape (channels, samples), float32; maps are rassl.Map objects.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/formats/atomic_file.h"
#include "core/formats/estimate_io.h"
#include "core/formats/microphone_array.h"
#include "core/formats/observation_io.h"
#include "core/formats/octomap_io.h"
#include "core/formats/pose_track.h"
#include "core/formats/truth_io.h"
#include "core/formats/wav_io.h"
#include "python/json_bridge.h"
#include "python/recording.h"

namespace rassl::python {

namespace fs = std::filesystem;

void AddPipeline(py::module_& m);

namespace {

// Every line of `records` (Python dicts) as rassl reads them back, written
// atomically: rassl's reader checks each one as it would a file's line.
template <typename Read, typename Write>
void WriteRecords(const fs::path& path, const py::iterable& records, Read read, Write write) {
  std::vector<std::string> lines;
  for (const py::handle& record : records) lines.push_back(DumpsRecord(record));
  WriteFileAtomically(path, [&](std::ostream& out) {
    for (size_t i = 0; i < lines.size(); ++i) write(out, read(lines[i], path.string(), i + 1));
  });
}

py::list ReadObservations(const fs::path& path) {
  ObservationReader reader(path);
  py::list out;
  while (const auto o = reader.Next()) out.append(ToDict(*o, WriteObservationLine));
  return out;
}

py::list ReadEstimates(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw Error(path.string(), 0, "cannot open the estimates file");
  EstimateReader reader(in, path.string());
  py::list out;
  while (const auto e = reader.Next()) out.append(ToDict(*e, WriteEstimateLine));
  return out;
}

Estimate ParseEstimate(const std::string& line, const std::string& name, size_t number) {
  std::istringstream in(line + "\n");
  EstimateReader reader(in, name + " record " + std::to_string(number));
  const auto e = reader.Next();
  if (!e) throw Error(name, static_cast<long>(number), "not an estimate");
  return *e;
}

TruthFrame ParseTruth(const std::string& line, const std::string& name, size_t number) {
  std::istringstream in(line + "\n");
  std::vector<TruthFrame> frames = ReadTruth(in, name + " record " + std::to_string(number));
  if (frames.size() != 1) throw Error(name, static_cast<long>(number), "not one truth frame");
  return frames[0];
}

py::dict ArrayToDict(const MicrophoneArray& array) {
  py::array_t<double> mics({array.size(), 3});
  auto m = mics.mutable_unchecked<2>();
  for (int k = 0; k < array.size(); ++k) {
    for (int a = 0; a < 3; ++a) m(k, a) = array.positions_array[k][a];
  }
  py::dict d;
  d["sample_rate"] = array.sample_rate;
  d["microphones"] = mics;
  return d;
}

}  // namespace

MicrophoneArray ArrayFromDict(const py::dict& d) {
  std::ostringstream json;
  json << "{\"schema\": \"rassl.array/1\", \"sample_rate\": " << DumpsRecord(d["sample_rate"])
       << ", \"microphones\": "
       << DumpsRecord(
              py::module_::import("numpy").attr("asarray")(d["microphones"]).attr("tolist")())
       << "}";
  return ParseMicrophoneArray(json.str(), "array dict");
}

py::dict ArrayDict(const MicrophoneArray& array) { return ArrayToDict(array); }

PYBIND11_MODULE(rassl, m) {
  m.doc() =
      "rassl: reflection-aware sound source localization (An et al., ICRA 2018), and the "
      "synthetic acoustic world that measures it. Records (observations, truth, estimates) are "
      "the dicts of their JSON lines; recordings are float32 numpy arrays (channels, samples).";
  py::register_exception<Error>(m, "Error", PyExc_ValueError);

  py::class_<VoxelMap>(m, "Map", "An occupancy map: the occupied voxels of a room's surfaces.")
      .def_property_readonly("resolution", &VoxelMap::resolution, "voxel edge, m")
      .def("__len__", &VoxelMap::size)
      .def(
          "centers",
          [](const VoxelMap& map) {
            py::array_t<double> out({static_cast<py::ssize_t>(map.size()), py::ssize_t{3}});
            auto o = out.mutable_unchecked<2>();
            py::ssize_t i = 0;
            for (const VoxelKey& key : map.occupied()) {
              const Eigen::Vector3d c = map.CenterOf(key);
              for (int a = 0; a < 3; ++a) o(i, a) = c[a];
              ++i;
            }
            return out;
          },
          "the occupied voxels' centres, an (N, 3) array in m (in no particular order)");

  m.def("read_map", &ReadOccupancyMap, py::arg("path"), "an OctoMap .bt or .ot file");
  m.def(
      "write_map", [](const VoxelMap& map, const fs::path& path) { WriteOccupancyMap(map, path); },
      py::arg("map"), py::arg("path"));
  m.def("read_observations", &ReadObservations, py::arg("path"),
        "observations.jsonl as a list of dicts (rassl.observation/1)");
  m.def(
      "write_observations",
      [](const fs::path& path, const py::iterable& frames) {
        WriteRecords(
            path, frames,
            [](const std::string& line, const std::string& name, size_t i) {
              return ParseObservationLine(line, name + " record", static_cast<long>(i));
            },
            WriteObservationLine);
      },
      py::arg("path"), py::arg("frames"));
  m.def(
      "read_truth",
      [](const fs::path& path) {
        py::list out;
        for (const TruthFrame& t : ReadTruthFile(path)) out.append(ToDict(t, WriteTruthLine));
        return out;
      },
      py::arg("path"), "truth.jsonl as a list of dicts (rassl.truth/1)");
  m.def(
      "write_truth",
      [](const fs::path& path, const py::iterable& frames) {
        WriteRecords(path, frames, ParseTruth, WriteTruthLine);
      },
      py::arg("path"), py::arg("frames"));
  m.def("read_estimates", &ReadEstimates, py::arg("path"),
        "estimates.jsonl as a list of dicts (rassl.estimate/1)");
  m.def(
      "write_estimates",
      [](const fs::path& path, const py::iterable& estimates) {
        WriteRecords(path, estimates, ParseEstimate, WriteEstimateLine);
      },
      py::arg("path"), py::arg("estimates"));
  m.def(
      "read_array", [](const fs::path& path) { return ArrayToDict(ReadMicrophoneArray(path)); },
      py::arg("path"), "array.json as {'sample_rate': Hz, 'microphones': (M, 3) array, m}");
  m.def(
      "write_array",
      [](const fs::path& path, const py::dict& array) {
        const MicrophoneArray a = ArrayFromDict(array);
        WriteFileAtomically(path, [&](std::ostream& out) { WriteMicrophoneArray(out, a); });
      },
      py::arg("path"), py::arg("array"));
  m.def(
      "read_poses",
      [](const fs::path& path) {
        py::list out;
        // Held by name: a range-for over a temporary's member would outlive
        // the temporary (GCC 12 warned of it as maybe-uninitialized).
        const PoseTrack track = ReadPoseTrack(path);
        for (const TimedPose& p : track.poses()) {
          py::dict d;
          d["time"] = p.time;
          const Eigen::Quaterniond& q = p.world_T_array.orientation;
          d["array"] =
              py::dict(py::arg("position") = std::vector<double>{p.world_T_array.position.x(),
                                                                 p.world_T_array.position.y(),
                                                                 p.world_T_array.position.z()},
                       py::arg("orientation") = std::vector<double>{q.w(), q.x(), q.y(), q.z()});
          out.append(d);
        }
        return out;
      },
      py::arg("path"), "a pose track as a list of {'time', 'array'} dicts");
  m.def(
      "read_wav",
      [](const fs::path& path) {
        AudioBuffer audio = ReadWav(path);
        const double rate = audio.sample_rate;
        return py::make_tuple(ToNumpy(std::move(audio)), rate);
      },
      py::arg("path"), "a WAV file as (float32 array (channels, samples), sample rate Hz)");
  m.def(
      "write_wav",
      [](const fs::path& path,
         const py::array_t<float, py::array::c_style | py::array::forcecast>& samples,
         double sample_rate) { WriteWav(FromNumpy(samples, sample_rate), path); },
      py::arg("path"), py::arg("samples"), py::arg("sample_rate"));

  AddPipeline(m);
}

}  // namespace rassl::python
