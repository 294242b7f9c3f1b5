// Microphone-array geometry and its file, rassl.array/1 (see
// core/formats/microphone_array.h).
//
// The default array is a 0.3 m cube of eight microphones. The paper's robot
// carries a cube-shaped eight-microphone array with the embedded auditory
// system of Briere et al. (2008) running ManyEars, but gives no size; the
// direction-level `paper` front-end model (sim/scenario/presets.cpp) assumes the same
// 0.3 m cube for its merge angle, and the audio chain must hear through the
// same array. Its longest baseline, 0.52 m, is 24 samples of delay at 16 kHz.
#include "core/formats/microphone_array.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>

#include "core/check.h"
#include "core/error.h"
#include "core/formats/input_file.h"
#include "core/formats/json_checks.h"

namespace rassl {

double MicrophoneArray::Aperture() const {
  double aperture = 0.0;
  for (size_t i = 0; i < positions_array.size(); ++i) {
    for (size_t j = i + 1; j < positions_array.size(); ++j) {
      aperture = std::max(aperture, (positions_array[i] - positions_array[j]).norm());
    }
  }
  return aperture;
}

MicrophoneArray CubeArray(double edge, double sample_rate) {
  RASSL_CHECK_MSG(edge > 0 && sample_rate > 0, "edge " << edge << ", rate " << sample_rate);
  MicrophoneArray array;
  array.sample_rate = sample_rate;
  const double h = 0.5 * edge;
  for (int corner = 0; corner < 8; ++corner) {
    array.positions_array.emplace_back((corner & 1) ? h : -h, (corner & 2) ? h : -h,
                                       (corner & 4) ? h : -h);
  }
  return array;
}

}  // namespace rassl

// ---------------------------------------------------------------------------
// The rassl.array/1 file.

namespace rassl {
namespace {

using internal::Json;
using internal::ParseJson;
using internal::Place;
using internal::Require;
using internal::RequireNumber;

// The limits of a plausible array are in core/audio.h (sample rates, as
// ReadWav's) and core/formats/microphone_array.h (microphones).
constexpr double kMinSampleRate = kMinAudioSampleRate;
constexpr double kMaxSampleRate = kMaxAudioSampleRate;
constexpr double kMinSpacing = kMinMicrophoneSpacing;
constexpr double kMaxAperture = kMaxArrayAperture;

std::string Key(int i) { return "microphones[" + std::to_string(i) + "]"; }

Eigen::Vector3d ParsePosition(const Json& value, int i, const Place& place) {
  if (!value.is_array() || value.size() != 3) {
    place.Fail(Key(i), "must be an array of 3 numbers (x, y, z in m)");
  }
  Eigen::Vector3d p;
  for (int k = 0; k < 3; ++k) {
    p[k] =
        RequireNumber(value[static_cast<size_t>(k)], Key(i) + "[" + std::to_string(k) + "]", place);
  }
  return p;
}

// A number as the shortest text that reads back as the same double.
std::string Number(double value) { return Json(value).dump(); }

}  // namespace

MicrophoneArray ParseMicrophoneArray(const std::string& text, const std::string& name) {
  // A whole-file format: no line in the messages.
  const Place place{name, 0};
  const Json root = ParseJson(text, place);
  if (!root.is_object()) {
    place.Fail("", std::string("the file must be a JSON object, got ") + root.type_name());
  }

  // Schema and sample rate.
  const Json& schema = Require(root, "schema", "schema", place);
  if (!schema.is_string()) {
    place.Fail("schema", std::string("must be a string, got ") + schema.type_name());
  }
  if (schema.get_ref<const std::string&>() != kArraySchema) {
    place.Fail("schema", fmt::format("must be \"{}\", got \"{}\"", kArraySchema,
                                     schema.get_ref<const std::string&>()));
  }
  MicrophoneArray array;
  array.sample_rate =
      RequireNumber(Require(root, "sample_rate", "sample_rate", place), "sample_rate", place);
  if (array.sample_rate < kMinSampleRate || array.sample_rate > kMaxSampleRate) {
    place.Fail("sample_rate", fmt::format("{:g} Hz is implausible ({:g} .. {:g} Hz)",
                                          array.sample_rate, kMinSampleRate, kMaxSampleRate));
  }

  // The microphones, each finite.
  const Json& microphones = Require(root, "microphones", "microphones", place);
  if (!microphones.is_array()) {
    place.Fail("microphones", std::string("must be an array, got ") + microphones.type_name());
  }
  if (microphones.size() < static_cast<size_t>(kMinMicrophones) ||
      microphones.size() > static_cast<size_t>(kMaxMicrophones)) {
    place.Fail("microphones", fmt::format("must list {} .. {} microphones, got {}", kMinMicrophones,
                                          kMaxMicrophones, microphones.size()));
  }
  for (size_t i = 0; i < microphones.size(); ++i) {
    array.positions_array.push_back(ParsePosition(microphones[i], static_cast<int>(i), place));
  }

  // Spacing and size.
  for (int i = 0; i < array.size(); ++i) {
    for (int j = i + 1; j < array.size(); ++j) {
      const double distance = (array.positions_array[i] - array.positions_array[j]).norm();
      if (distance < kMinSpacing) {
        place.Fail(Key(j),
                   fmt::format("is {:g} m from {} (microphones must be at least {:g} m apart)",
                               distance, Key(i), kMinSpacing));
      }
    }
  }
  const double aperture = array.Aperture();
  if (aperture > kMaxAperture) {
    place.Fail("microphones", fmt::format("span {:g} m, more than {:g} m (metres expected)",
                                          aperture, kMaxAperture));
  }
  return array;
}

MicrophoneArray ReadMicrophoneArray(const std::filesystem::path& path) {
  const std::string name = path.string();
  CheckInputFile(path, "an array file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(name, 0, "cannot open the array file");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw Error(name, 0, "read error");
  return ParseMicrophoneArray(text, name);
}

void WriteMicrophoneArray(std::ostream& out, const MicrophoneArray& array) {
  RASSL_CHECK_MSG(std::isfinite(array.sample_rate) && array.sample_rate > 0,
                  "sample rate " << array.sample_rate);
  // One microphone per line, so the file reads as a table.
  out << "{\"schema\": \"" << kArraySchema << "\", \"sample_rate\": " << Number(array.sample_rate)
      << ",\n \"microphones\": [";
  for (int i = 0; i < array.size(); ++i) {
    const Eigen::Vector3d& p = array.positions_array[i];
    RASSL_CHECK_MSG(p.allFinite(), "microphone " << i << " at " << p.transpose());
    out << (i == 0 ? "" : ",\n  ") << "[" << Number(p.x()) << ", " << Number(p.y()) << ", "
        << Number(p.z()) << "]";
  }
  out << "]}\n";
}

}  // namespace rassl
