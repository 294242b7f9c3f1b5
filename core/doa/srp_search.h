// One analysis block's steered response (method and choices: the opening
// comment of core/doa/doa.cpp): the block's cross-spectra, their weighted
// (PHAT or whitened) correlations, the bounded coarse-to-fine search of the
// SRP over the sphere with iterative peak removal, and the delay-and-sum
// energy and frequency of a direction. The whole-window finder runs it on
// each frame's window, the time-resolved finder on each hop
// (core/doa/hop_peaks.h). Internal to core/doa.
#pragma once

#include <Eigen/Core>
#include <complex>
#include <cstdint>
#include <memory>
#include <vector>

#include "core/audio.h"
#include "core/doa/doa.h"
#include "core/formats/microphone_array.h"
#include "core/observation.h"

namespace rassl {

struct SrpPeak {
  Eigen::Vector3d direction;  // unit, array frame
  double srp = 0.0;           // steered response power there (<= the number of pairs)
};

// One block's spectra (pair-major cross-spectra, microphone-major
// auto-spectra over the used bins) and its correlations (pair-major lags),
// from which found peaks are removed.
struct SrpBlock {
  std::vector<std::complex<double>> cross;
  std::vector<double> autos;
  std::vector<double> correlations;
};

// The STFT frames' window. The whole window's frames use Hann (its hop N/2
// sums the window to a constant); hops use the sine window, whose square is
// Hann, so the powers of half-overlapping hops sum to the sound's energy
// wherever it falls (a direction's energy is such a sum, core/doa/doa.cpp).
enum class SrpTaper { kHann, kSine };

// What the correlations are taken of: every STFT frame alike (kNone), or
// each frame's bins weighted by the share of their power that is new since
// the frame before, half a frame earlier (kOnsets: running sound's direct
// part, before its reflections and reverberation catch up; the continuous
// mode's, core/doa/continuous_directions.cpp). The energies and frequencies
// (Describe) are the unweighted spectra's either way.
enum class SrpEmphasis { kNone, kOnsets };

class SrpSearch {
 public:
  // Analyses options.window s from a start with STFT frames of
  // options.fft_size (options valid, array of >= 2 microphones: checked).
  SrpSearch(const MicrophoneArray& array, const DoaOptions& options,
            SrpTaper taper = SrpTaper::kHann, SrpEmphasis emphasis = SrpEmphasis::kNone);
  ~SrpSearch();
  SrpSearch(SrpSearch&&) noexcept;

  // The block of samples start .. start + window (zeros past the recording).
  SrpBlock Analyse(const AudioBuffer& recording, int64_t start) const;

  // Up to max_peaks peaks, strongest SRP first, each removed from the
  // block's correlations before the next search (options' peak ratio and
  // separation apply); the last of max_peaks is not removed, as no search
  // follows it.
  std::vector<SrpPeak> Peaks(SrpBlock* block, int max_peaks) const;

  // The SRP toward d on the block's correlations as they are now.
  double Srp(const SrpBlock& block, const Eigen::Vector3d& d) const;

  // The delay-and-sum beam's band energy and strongest third-octave band
  // toward d (from the unweighted spectra); with coherent_power, in the same
  // pass, the pairs' steered cross-power toward d (the beam's power without
  // the microphones' own powers) in the energy's units, <= 0 when nothing
  // coherent comes from d.
  Signal Describe(const SrpBlock& block, const Eigen::Vector3d& d,
                  double* coherent_power = nullptr) const;

  // Each pair's correlation at d's lag, on the block's correlations as they are now.
  std::vector<double> PairValues(const SrpBlock& block, const Eigen::Vector3d& d) const;

  int pair_count() const;
  // Each pair's baseline p_i - p_j (m, array frame), in PairValues' order.
  std::vector<Eigen::Vector3d> PairBaselines() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rassl
