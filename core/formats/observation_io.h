// observations.jsonl (rassl.observation/1, shared/spec/interfaces.md): a
// streaming reader that checks every line as shared/spec/bad-input.md says,
// and the writer the simulator uses.
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <istream>
#include <memory>
#include <optional>
#include <ostream>
#include <string>

#include "core/observation.h"

namespace rassl {

inline constexpr const char* kObservationSchema = "rassl.observation/1";

// Reads one observation per line. Blank lines are skipped; unknown keys are
// ignored. Next() throws rassl::Error "FILE:LINE: KEY.PATH: what is wrong" for
// a line that is not JSON, lacks a required key or has one of the wrong type,
// has a zero or non-finite direction or quaternion (both are normalised
// otherwise), an energy or frequency not finite or <= 0, a non-finite time,
// another schema, a frame not greater than the previous one, or a time before
// the previous one.
class ObservationReader {
 public:
  // Reads the file at `path`; throws rassl::Error if it cannot be opened.
  explicit ObservationReader(const std::filesystem::path& path);
  // Reads `in` (which must outlive the reader); `name` is used in messages.
  ObservationReader(std::istream& in, std::string name);

  // The next observation, or nullopt at the end of the input.
  std::optional<Observation> Next();

  // The line of the observation Next() returned last (1-based; 0 before).
  long line() const { return observation_line_; }
  const std::string& name() const { return name_; }

 private:
  std::unique_ptr<std::ifstream> file_;
  std::istream* in_ = nullptr;
  std::string name_;
  long line_ = 0;
  long observation_line_ = 0;
  std::optional<int64_t> last_frame_;
  std::optional<double> last_time_;
};

// One observation as one JSON line (with the trailing newline). Numbers are
// written so that they read back to the same double. Checks (aborts) that the
// observation is valid: finite values, unit directions, positive energies.
void WriteObservationLine(std::ostream& out, const Observation& observation);

// Parses one line of observations.jsonl (no frame/time ordering checks);
// throws rassl::Error with `name` and `line` as the place.
Observation ParseObservationLine(const std::string& text, const std::string& name, long line);

}  // namespace rassl
