// When each direction's sound arrives (core/doa/arrival_times.cpp explains):
// the onset of the steered cross-power toward it, then each delay after the
// earliest refined by the cross-correlation of the two directions' beams.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/audio.h"
#include "core/doa/doa.h"
#include "core/formats/microphone_array.h"

namespace rassl {

// Where to look for one direction's arrival: its direction and the samples
// (from the span's start) in which its sound is loud.
struct OnsetQuery {
  Eigen::Vector3d direction;  // unit, array frame
  int64_t search_begin = 0;
  int64_t search_length = 1;
};

class ArrivalTimes {
 public:
  ArrivalTimes(const MicrophoneArray& array, const DoaOptions& options);

  // For each query, the onset in seconds after `start` of the steered
  // cross-power toward its direction over samples start .. start + span - 1
  // (zeros outside the recording).
  std::vector<double> Onsets(const AudioBuffer& recording, int64_t start, int64_t span,
                             const std::vector<OnsetQuery>& queries) const;

  // For each query, its sound's arrival in seconds after the earliest
  // query's (>= 0, one of them 0): the onsets' differences, each refined to
  // the peak of the pair cross-correlation of its beam with the earliest
  // one's within kDelayRefineWindow of it.
  std::vector<double> Delays(const AudioBuffer& recording, int64_t start, int64_t span,
                             const std::vector<OnsetQuery>& queries) const;

 private:
  struct Spectra;  // the span's whitened channel spectra
  Spectra Whitened(const AudioBuffer& recording, int64_t start, int64_t span) const;
  std::vector<double> Onsets(const Spectra& spectra, const std::vector<OnsetQuery>& queries) const;

  std::vector<Eigen::Vector3d> positions_;  // m, array frame
  double fs_ = 0.0;
  double speed_of_sound_ = 0.0;
  double min_frequency_ = 0.0, max_frequency_ = 0.0;  // Hz; 0: Nyquist
  int margin_ = 0;     // samples kept around the span for the largest delay
  int smoothing_ = 1;  // samples of the moving average
};

}  // namespace rassl
