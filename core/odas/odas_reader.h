// ODAS's JSON output (introlab/odas, src/sink/snk_pots.c and snk_tracks.c),
// read one hop at a time: the stream of a file, a socket dump or standard
// input is a sequence of multi-line JSON objects, one per hop, with nothing
// between them but white space:
//
//   SSL (potential sources):            SST (tracked sources):
//   {                                   {
//       "timeStamp": 45,                    "timeStamp": 45,
//       "src": [                            "src": [
//           { "x": 0.132, "y": 0.851,           { "id": 3, "tag": "dynamic",
//             "z": 0.508, "E": 0.312 },           "x": 0.132, "y": 0.851,
//           ...                                   "z": 0.508, "activity": 0.974 },
//       ]                                       ...
//   }                                   }
//
// `timeStamp` counts hops from 1; every hop lists the same number of
// sources, in silence too (SSL: (0, 0, 1) with E 0.000; SST: id 0 and
// (0, 0, 0) for an empty track slot). Values are printed with 3 decimals.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <istream>
#include <optional>
#include <string>
#include <vector>

namespace rassl::odas {

enum class OdasStream {
  kPotentials,  // SSL: "E", the normalised SRP-PHAT power
  kTracks,      // SST: "id", "tag", "activity"
};

struct OdasSource {
  Eigen::Vector3d direction;  // as printed, in ODAS's array frame; may be zero
  double value = 0.0;         // E (SSL, >= 0) or activity (SST, a probability in [0, 1])
  int64_t id = -1;            // SST's track id; -1 for SSL
};

struct OdasHop {
  uint64_t time_stamp = 0;  // hops since the start, from 1
  std::vector<OdasSource> sources;
  long line = 0;  // where the hop's object starts in the input (1-based)
};

// Caps (shared/spec/bad-input.md "sizes"): ODAS prints a few hundred bytes
// per hop (nPots = 4 sources); an object of more than 4 MiB, or one with more
// than 1024 sources, is not ODAS output and is refused before it is held.
inline constexpr size_t kMaxOdasObjectBytes = size_t{4} << 20;
inline constexpr size_t kMaxOdasSources = 1024;

// Reads hops one by one. Next() throws rassl::Error "NAME:LINE: what" (the
// line of the offending value where the JSON parser tells it, else of the
// object's start) for anything that is not an ODAS hop of `kind`: text
// outside an object, an unterminated object, invalid JSON, a missing or
// ill-typed key, a non-finite coordinate, a negative or non-finite E, an
// activity outside [0, 1], a timeStamp that is not an integer >= 1 or does not increase,
// and the caps above. Unknown keys are ignored.
class OdasReader {
 public:
  // `in` must outlive the reader; `name` is used in messages.
  OdasReader(std::istream& in, std::string name, OdasStream kind);

  std::optional<OdasHop> Next();

  const std::string& name() const { return name_; }

 private:
  // The next top-level object's text and the line it starts on, or nullopt
  // at the end of the input.
  std::optional<std::string> NextObjectText(long& start_line);

  std::istream* in_;
  std::string name_;
  OdasStream kind_;
  long line_ = 1;  // the line the reader is on
  std::optional<uint64_t> last_time_stamp_;
};

}  // namespace rassl::odas
