// An ODAS configuration (odaslive's libconfig file, as in introlab/odas's
// config/odaslive/*.cfg) for a rassl microphone array, so that ODAS and
// rassl agree on the microphones without anyone typing their coordinates:
//
// - every microphone of the array file, in its order (channel k is
//   microphone k), at its position in the array frame, omnidirectional;
// - a spatial filter over the whole sphere: ODAS's sample configurations
//   keep only the upper hemisphere, where no floor reflection comes from,
//   and the floor reflection is one of the paths rassl localizes with;
// - the raw input from a file of interleaved signed integer samples;
// - SSL (potential sources) and SST (tracked sources) as JSON, each to a
//   file or a TCP socket, which `rassl import-odas` reads;
// - separation and classification off (blackhole): rassl needs directions.
//
// The remaining values (noise estimation, scan levels, the Kalman tracker)
// are those of ODAS's own sample configurations.
#pragma once

#include <ostream>
#include <string>

#include "core/formats/microphone_array.h"

namespace rassl::odas {

// Where ODAS writes one of its JSON streams: a file path, or a TCP socket
// (ODAS connects to it as a client) when port > 0.
struct OdasSink {
  std::string path;
  std::string ip = "127.0.0.1";
  int port = 0;
};

struct OdasConfigOptions {
  std::string raw_path = "recording.raw";  // interleaved signed integer samples
  int bits = 16;                           // per sample: 8, 16, 24 or 32
  int hop_size = 128;                      // samples
  int frame_size = 256;                    // samples
  double speed_of_sound = 343.0;           // m/s
  int potential_sources = 4;               // ssl.nPots
  OdasSink ssl{"ssl.json"};
  OdasSink sst{"sst.json"};
};

// Checks (throws rassl::Error naming the option) bits in {8, 16, 24, 32},
// sizes > 0 with frame_size a power of two >= hop_size, speed > 0,
// potential_sources in [1, 16], ports in [0, 65535], paths without a double
// quote or a newline (they are written into a quoted libconfig string).
void CheckOdasConfigOptions(const OdasConfigOptions& options);

// Writes the configuration for `array` (whose sample rate it uses).
void WriteOdasConfig(std::ostream& out, const MicrophoneArray& array,
                     const OdasConfigOptions& options);

}  // namespace rassl::odas
