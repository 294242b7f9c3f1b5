// Direction finding from microphone signals: the front end that turns a
// multichannel recording into rassl.observation/1 directions (method and
// choices: core/doa/doa.cpp). It weights the pairs' cross-spectra by the phase
// transform (PHAT), searches the steered response power (SRP-PHAT) over a
// sphere grid from coarse to fine, and picks peaks one after another. In the
// whole-window mode one search covers each frame's window; in the
// time-resolved mode (the default) each short hop of the frame is searched,
// and the hops' peaks are clustered into directions, each with its arrival
// time and angular spread.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "core/audio.h"
#include "core/formats/microphone_array.h"
#include "core/observation.h"

namespace rassl {

// How the cross-spectra are weighted before the SRP (core/doa/doa.cpp explains).
// PHAT all but hides a coherent reflection (a 0.5-amplitude copy scores ~0.05
// of the direct SRP); kWhitened keeps it near its power ratio (0.12 .. 0.22
// measured for that copy), so reflections need kWhitened and a
// min_peak_ratio of about 0.1.
enum class DoaWeighting {
  kPhat,      // each pair's cross-spectrum divided by its magnitude (GCC-PHAT)
  kWhitened,  // all pairs divided by the microphones' mean auto-spectrum
};

// What one search covers (core/doa/doa.cpp explains).
enum class DoaMode {
  kWindow,  // one SRP over each frame's window (`window` s from its start)
  kHops,    // one SRP per hop over the frame's period, peaks clustered per frame
};

// How an accepted peak is taken out before the next search.
enum class DoaPeakRemoval {
  kSubtract,  // each pair minus a unit source's correlation kernel at the peak, scaled
  kZero,      // each pair zeroed around the peak's lag (ODAS)
};

// The documented range of every option (shared/spec/bad-input.md: a value
// whose use would overflow an integer or a buffer is refused, not run): a
// frame rate of 1e9 Hz or a window of 1e9 s overflow the sample counts, a
// speed of sound near zero the lag range.
inline constexpr double kMaxDoaFrameRate = 1000.0;                   // Hz (frames per second)
inline constexpr double kMaxDoaWindow = 10.0;                        // s
inline constexpr int kMinDoaFftSize = 64;                            // samples
inline constexpr int kMaxDoaFftSize = 1 << 16;                       // samples
inline constexpr int kMaxDoaDirections = 64;                         // per frame
inline constexpr double kMaxDoaFrequency = kMaxAudioSampleRate / 2;  // Hz
inline constexpr double kMaxDoaActivityDb = 200.0;                   // |activity_db|, dB
inline constexpr double kMinDoaSpeedOfSound = 100.0;                 // m/s
inline constexpr double kMaxDoaSpeedOfSound = 5000.0;                // m/s
inline constexpr double kMinDoaHop = 0.002;                          // s
inline constexpr double kMaxDoaHop = 0.064;                          // s
// Frames in one run (recording duration x frame rate): 10^7, a day at 100
// frames per second.
inline constexpr int64_t kMaxDoaFrames = 10000000;

struct DoaOptions {
  double frame_rate = 10.0;  // frames per second; frame k starts at k / frame_rate
  DoaMode mode = DoaMode::kHops;
  double window = 0.064;         // s analysed from each frame's start (kWindow)
  double hop = 0.004;            // s between hops, each analysing 2 hops (kHops)
  int fft_size = 512;            // STFT length, samples (a power of two)
  int max_directions = 4;        // P: at most this many directions per frame
  double min_frequency = 300.0;  // Hz, the band the SRP uses ...
  double max_frequency = 0.0;    // ... up to this (0: Nyquist)
  double activity_db = 10.0;     // a frame is silent below the noise floor + this
  // ... unless its sound rises by at least this within it (its loudest
  // fft_size block over the quietest before it), dB; 0 (the default) turns
  // the rule off. For rooms whose reverberation never falls activity_db
  // below the sound, where the floor sits in the reverberation and every
  // frame is otherwise silent (core/doa/doa.cpp, "Activity").
  double activity_rise_db = 0.0;
  double min_peak_ratio = 0.25;    // a later peak must reach this share of the first's SRP
  double min_separation_deg = 10;  // peaks closer than this to an earlier one are refused
  double speed_of_sound = 343.0;   // m/s
  DoaWeighting weighting = DoaWeighting::kPhat;
  DoaPeakRemoval peak_removal = DoaPeakRemoval::kSubtract;

  // Every value finite and in its range above: frame_rate in (0, 1000] Hz,
  // window in (0, 10] s, hop in [0.002, 0.064] s, speed_of_sound in [100, 5000] m/s; fft_size a
  // power of two in 64 .. 2^16; max_directions in 1 .. 64; min_frequency and max_frequency in [0,
  // 384 kHz], max_frequency 0 or above min_frequency; min_peak_ratio in [0, 1]; min_separation_deg
  // in [0, 180); activity_db in
  // [-200, 200] dB (< 0 admits frames below the floor); activity_rise_db in
  // [0, 200] dB; a known weighting and mode.
  bool IsValid() const;
};

// One frame's result: signals in the array frame (energy linear, > 0;
// frequency the representative band centre, Hz; in kHops also delay and
// direction_std_deg); empty for a silent frame. In kHops (continuous
// frames included) the signals come most trusted first (an early arrival
// that every pair hears alike; core/doa/hop_peaks.cpp), not loudest first;
// in kWindow strongest (by energy) first.
struct DoaFrame {
  int64_t frame = 0;
  double time = 0.0;   // s, the frame's start
  double power = 0.0;  // of the analysed span's loudest fft_size block, mean over the channels
  std::vector<Signal> signals;
};

struct DoaSummary {
  int64_t frames = 0;
  int64_t silent_frames = 0;
  int64_t continuous_frames = 0;  // kHops: found in the continuous mode (not silent)
  int64_t directions = 0;
  double noise_floor = 0.0;  // estimated noise power, the activity reference
  double seconds = 0.0;      // wall time of Run
};

class DirectionFinder {
 public:
  // The array and options must be valid (checked; aborts otherwise).
  DirectionFinder(const MicrophoneArray& array, const DoaOptions& options);
  ~DirectionFinder();

  // Every frame of the recording (frames whose window starts before its end).
  // The recording must have array.size() channels at array.sample_rate
  // (checked; callers refuse bad files before, with rassl::Error).
  std::vector<DoaFrame> Run(const AudioBuffer& recording, DoaSummary* summary = nullptr) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rassl
