// The geometry of a microphone array and its file, rassl.array/1:
//   {"schema": "rassl.array/1", "sample_rate": 16000,
//    "microphones": [[0.1, 0.1, 0.1], [-0.1, 0.1, 0.1], ...]}
// Positions are in the array frame (metres, from the array centre, the point
// whose pose observations give), one per WAV channel, in channel order.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include "core/audio.h"

namespace rassl {

inline constexpr const char* kArraySchema = "rassl.array/1";

// What a plausible array is: 2 .. kMaxAudioChannels microphones (one WAV
// channel each); 1 mm is far below any real spacing, so two microphones
// closer than that are a typing error (a repeated line); 10 m is larger than
// any array on a robot, so it is a unit error (mm for m).
inline constexpr int kMinMicrophones = 2;
inline constexpr int kMaxMicrophones = kMaxAudioChannels;
inline constexpr double kMinMicrophoneSpacing = 1e-3;  // m
inline constexpr double kMaxArrayAperture = 10.0;      // m

struct MicrophoneArray {
  double sample_rate = 16000.0;                  // Hz, of its recordings
  std::vector<Eigen::Vector3d> positions_array;  // m, in the array frame, per channel

  int size() const { return static_cast<int>(positions_array.size()); }
  // The largest distance between two microphones, m.
  double Aperture() const;
};

// Eight microphones on the corners of a cube of the given edge (m), centred on
// the array origin, in the order (-,-,-), (+,-,-), (-,+,-), (+,+,-), then the
// same with z = +edge/2. See the comment in core/formats/microphone_array.cpp for
// why 0.3 m is the default edge.
inline constexpr double kDefaultCubeEdge = 0.3;  // m
MicrophoneArray CubeArray(double edge = kDefaultCubeEdge, double sample_rate = 16000.0);

// Reads and checks an array file; throws rassl::Error naming the file and key
// for text that is not JSON, another schema, a missing or ill-typed key, a
// sample rate outside 1 kHz .. 768 kHz, fewer than 2 or more than 64
// microphones, a non-finite position, two microphones closer than 1 mm, or
// an aperture above 10 m. Unknown keys are ignored.
MicrophoneArray ReadMicrophoneArray(const std::filesystem::path& path);

// The same from text in memory; `name` is used in messages.
MicrophoneArray ParseMicrophoneArray(const std::string& text, const std::string& name);

// Writes the file's JSON (one object, a trailing newline).
void WriteMicrophoneArray(std::ostream& out, const MicrophoneArray& array);

}  // namespace rassl
