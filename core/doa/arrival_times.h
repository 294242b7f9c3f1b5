// When each direction's sound arrives (core/doa/arrival_times.cpp explains):
// the onset of the steered cross-power toward it, then each delay after the
// earliest refined by the cross-correlation of the two directions' beams.
#pragma once

#include <Eigen/Core>
#include <complex>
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

  // For sound with no onset in the span (continuous: speech, music), where
  // every arrival is a copy of the same running sound: each direction's
  // arrival in seconds after the earliest one's (>= 0, one of them 0), from
  // the peak within +-max_delay s of the cross-correlation of its beam with
  // the first direction's over the whole span.
  std::vector<double> CopyDelays(const AudioBuffer& recording, int64_t start, int64_t span,
                                 const std::vector<Eigen::Vector3d>& directions,
                                 double max_delay) const;

 private:
  struct Spectra;  // the span's whitened channel spectra
  // Over an FFT of at least span + its margins + padding samples.
  Spectra Whitened(const AudioBuffer& recording, int64_t start, int64_t span,
                   int padding = 0) const;
  std::vector<double> Onsets(const Spectra& spectra, const std::vector<OnsetQuery>& queries) const;
  // A reference direction's aligned channels (microphone after microphone)
  // and their sum, its beam.
  struct Reference {
    std::vector<std::complex<double>> aligned, beam;
  };
  Reference Aligned(const Spectra& spectra, const Eigen::Vector3d& direction) const;
  // The cross-correlation over lags (circular, size of the spectra's FFT;
  // lag > 0: `direction` later) of the direction's beam with the
  // reference's, pairs of different microphones only.
  void BeamCorrelation(const Spectra& spectra, const Reference& reference,
                       const Eigen::Vector3d& direction, std::vector<double>* correlation) const;
  // The lag of a correlation's peak over lo .. hi, refined by a parabola.
  static double PeakLag(const std::vector<double>& correlation, int lo, int hi);

  std::vector<Eigen::Vector3d> positions_;  // m, array frame
  double fs_ = 0.0;
  double speed_of_sound_ = 0.0;
  double min_frequency_ = 0.0, max_frequency_ = 0.0;  // Hz; 0: Nyquist
  int margin_ = 0;     // samples kept around the span for the largest delay
  int smoothing_ = 1;  // samples of the moving average
};

}  // namespace rassl
