// The time-resolved search's first stage (core/doa/doa.cpp explains): the
// peaks of every loud hop of a span, each with its hop's time, its beam's
// energy and frequency, phantoms dropped (core/doa/phantom_rejection.h: the
// bisector rule, the planar support and mirror ghosts).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/audio.h"
#include "core/doa/doa.h"
#include "core/doa/phantom_rejection.h"
#include "core/doa/srp_search.h"
#include "core/formats/microphone_array.h"

namespace rassl {

struct HopPeak {
  Eigen::Vector3d direction;  // unit, array frame
  double srp = 0.0;           // in its hop
  double energy = 0.0;        // the hop's steered cross-power toward it (SrpSearch::Describe)
  double frequency = 0.0;     // Hz, the beam's strongest third-octave band
  int hop = 0;                // index of its hop in the span
  // What keeps the frame's directions under the cap: the hop's power x the
  // peak's trimmed pair coherence (core/doa/hop_peaks.cpp explains).
  double score = 0.0;
  // What orders the kept ones, most trusted first: the score over (1 + the
  // pairs' coefficient of variation)^2, fading with the time since the
  // span's first peak (core/doa/hop_peaks.cpp explains).
  double trust = 0.0;
};

class HopPeakFinder {
 public:
  // options.hop sets the hop (H samples; each hop analyses 2H samples with
  // one Hann-windowed FFT of the next power of two >= 2H). Options valid.
  HopPeakFinder(const MicrophoneArray& array, const DoaOptions& options);

  // Each hop's power over a span (hop k: the loudest 2H block from start +
  // k H), the least power searched (`threshold`, or kHopRangeDb below the
  // loudest hop), and the first hop to reach it (power.size() if none does).
  struct Loudness {
    std::vector<double> power;
    double floor = 0.0;
    int first = 0;
  };
  Loudness Measure(const AudioBuffer& recording, int64_t start, int64_t span,
                   double threshold) const;

  // The peaks of the span's hops (their loudness from Measure) whose power
  // is at least the floor, and that start within kEarlySpan of the first
  // such hop (or, in continuous sound, of the one with the strongest onset).
  std::vector<HopPeak> Find(const AudioBuffer& recording, int64_t start,
                            const Loudness& loudness) const;

  // Whether the span's first loud hop comes with its sound already on:
  // continuous sound (core/doa/continuous_directions.h).
  bool StartsInSound(const AudioBuffer& recording, int64_t start, const Loudness& loudness) const;

  int hop_samples() const { return hop_samples_; }

 private:
  // Onsets (hop_peaks.cpp): the mean power of the hops just before hop k;
  // whether the first loud hop comes after quiet; and, where it does not,
  // the loud hop from it on with the strongest onset.
  double HistoryPower(const AudioBuffer& recording, int64_t start, const std::vector<double>& power,
                      int k) const;
  bool AfterQuiet(const AudioBuffer& recording, int64_t start, const std::vector<double>& power,
                  int first, double floor) const;
  int StrongestOnset(const AudioBuffer& recording, int64_t start, const std::vector<double>& power,
                     int first, double floor) const;

  int hop_samples_ = 0;
  double min_separation_deg_ = 0.0;
  double fs_ = 0.0;
  SrpSearch search_;
  PlanarSupport planar_;
  std::vector<Eigen::Vector3d> mirror_planes_;  // the array's (ArrayMirrorPlanes)
};

}  // namespace rassl
