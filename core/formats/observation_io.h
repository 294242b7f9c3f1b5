// observations.jsonl (rassl.observation/1, shared/spec/interfaces.md): a
// streaming reader that checks every line as shared/spec/bad-input.md says,
// and the writer the simulator uses.
#pragma once

#include <cstddef>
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

// Documented caps (shared/spec/bad-input.md "sizes"): a front end reports a
// handful of directions per frame (4 for ODAS and the `paper` model, about
// 70 for the `ideal` one at order 4), so a frame of more than 1024 signals is
// refused, as is a line longer than 4 MiB (read no further), a file of more
// than 10^6 frames (28 hours at 10 frames per second: what the evaluation,
// which holds a run's frames, is sized for; a live stream has none, see
// LiftFrameCap), and a time beyond 10^12 s in magnitude (31,700
// years: the localizer's random walk over a larger jump is not finite).
inline constexpr size_t kMaxSignalsPerFrame = 1024;
inline constexpr int64_t kMaxObservationFrames = 1000000;
inline constexpr double kMaxObservationTime = 1e12;  // s

// Reads one observation per line. Blank lines are skipped; unknown keys are
// ignored. Next() throws rassl::Error "FILE:LINE: KEY.PATH: what is wrong" for
// a line that is not JSON, lacks a required key or has one of the wrong type,
// has a zero or non-finite direction or quaternion (both are normalised
// otherwise), an energy or frequency not finite or <= 0, a non-finite time,
// another schema, a frame not greater than the previous one, or a time before
// the previous one; and one beyond the caps above (more signals, a longer
// line, more frames, a larger time), naming the cap.
class ObservationReader {
 public:
  // Reads the file at `path`; throws rassl::Error if it cannot be opened.
  explicit ObservationReader(const std::filesystem::path& path);
  // Reads `in` (which must outlive the reader); `name` is used in messages.
  ObservationReader(std::istream& in, std::string name);

  // A live stream ("-", standard input) has no frame cap: its reader keeps
  // nothing per frame, and a robot's stream runs as long as the robot does.
  // Every other cap stays.
  void LiftFrameCap() { frame_cap_ = false; }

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
  int64_t frames_ = 0;
  bool frame_cap_ = true;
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
