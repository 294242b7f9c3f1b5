// Unit tests of the direction finder (core/doa/doa.h): activity, frames,
// frequency, determinism and option checks, on recordings rendered in the
// test (tests/core/doa/doa_signals.h).
#include "core/doa/doa.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "core/doa/activity.h"
#include "tests/core/doa/doa_signals.h"

namespace rassl {
namespace {

using testing::AddNoise;
using testing::AddSource;
using testing::AngleDeg;
using testing::Clap;
using testing::FarFieldSource;
using testing::SilentRecording;
using testing::WhiteNoise;

constexpr double kRate = 16000.0;
constexpr double kNoisePower = 1e-4;
const Eigen::Vector3d kDirection = Eigen::Vector3d(0.6, -0.3, 0.5).normalized();

// Claps of 30 ms (8 ms decay, RMS 0.3) at the given times on a noise floor.
AudioBuffer ClapRecording(const MicrophoneArray& array, double duration,
                          const std::vector<double>& times, uint64_t seed) {
  std::mt19937_64 rng(seed);
  AudioBuffer recording = SilentRecording(array, static_cast<int64_t>(duration * kRate));
  for (double t : times) {
    AddSource(array, {kDirection, Clap(0.03, 0.008, 0.3, kRate, rng), t}, &recording);
  }
  AddNoise(kNoisePower, rng, &recording);
  return recording;
}

TEST(DoaOptions, DefaultsAreValidAndEveryBadValueIsRefused) {
  EXPECT_TRUE(DoaOptions{}.IsValid());
  const double nan = std::nan("");
  const double inf = INFINITY;
  std::vector<DoaOptions> bad(25);
  bad[0].frame_rate = 0;
  bad[1].frame_rate = nan;
  bad[2].window = 0;
  bad[3].window = inf;
  bad[4].fft_size = 32;
  bad[5].fft_size = 500;
  bad[6].fft_size = 0;
  bad[7].max_directions = 0;
  bad[8].min_frequency = -1;
  bad[9].min_frequency = nan;
  bad[10].max_frequency = -1;
  bad[11].max_frequency = 200;  // below min_frequency (300)
  bad[12].max_frequency = inf;
  bad[13].activity_db = nan;
  bad[14].min_peak_ratio = -0.1;
  bad[15].min_peak_ratio = 1.5;
  bad[16].min_separation_deg = -1;
  bad[17].min_separation_deg = 180;
  bad[18].speed_of_sound = 0;
  bad[19].speed_of_sound = nan;
  bad[20].max_frequency = 300;  // equal to min_frequency: an empty band
  bad[21].fft_size = -512;
  bad[22].weighting = static_cast<DoaWeighting>(7);
  bad[23].activity_rise_db = -1;
  bad[24].activity_rise_db = nan;
  for (size_t i = 0; i < bad.size(); ++i) EXPECT_FALSE(bad[i].IsValid()) << "case " << i;
  DoaOptions good;
  good.max_frequency = 4000;
  good.fft_size = 64;
  good.window = 0.001;  // shorter than one STFT frame is allowed
  EXPECT_TRUE(good.IsValid());
}

TEST(DoaOptions, HangValuesBeyondTheDocumentedRangesAreInvalid) {
  // A window of 1e9 s or a frame rate of 1e9 Hz overflowed the sample counts
  // (issue 11); each range's edge is valid, a step beyond it is not.
  std::vector<DoaOptions> bad(11);
  bad[0].frame_rate = 1e9;
  bad[1].frame_rate = std::nextafter(kMaxDoaFrameRate, INFINITY);
  bad[2].window = 1e9;
  bad[3].window = std::nextafter(kMaxDoaWindow, INFINITY);
  bad[4].fft_size = 2 * kMaxDoaFftSize;
  bad[5].max_directions = kMaxDoaDirections + 1;
  bad[6].speed_of_sound = 1e-300;
  bad[7].speed_of_sound = kMaxDoaSpeedOfSound * 2;
  bad[8].activity_db = 1e300;
  bad[9].min_frequency = 1e9;
  bad[10].activity_rise_db = std::nextafter(kMaxDoaActivityDb, INFINITY);
  for (size_t i = 0; i < bad.size(); ++i) EXPECT_FALSE(bad[i].IsValid()) << "case " << i;
  DoaOptions edge;
  edge.frame_rate = kMaxDoaFrameRate;
  edge.window = kMaxDoaWindow;
  edge.fft_size = kMaxDoaFftSize;
  edge.max_directions = kMaxDoaDirections;
  edge.speed_of_sound = kMinDoaSpeedOfSound;
  edge.activity_db = -kMaxDoaActivityDb;
  edge.activity_rise_db = kMaxDoaActivityDb;
  edge.max_frequency = kMaxDoaFrequency;
  EXPECT_TRUE(edge.IsValid());
}

TEST(DirectionFinder, FramesStartEveryPeriodWhileInsideTheRecording) {
  const MicrophoneArray array = CubeArray(0.2, kRate);
  const DirectionFinder finder(array, DoaOptions{});
  std::mt19937_64 rng(1);
  AudioBuffer recording = SilentRecording(array, 16800);  // 1.05 s
  AddNoise(kNoisePower, rng, &recording);
  DoaSummary summary;
  const std::vector<DoaFrame> frames = finder.Run(recording, &summary);
  ASSERT_EQ(frames.size(), 11u);
  for (size_t k = 0; k < frames.size(); ++k) {
    EXPECT_EQ(frames[k].frame, static_cast<int64_t>(k));
    EXPECT_DOUBLE_EQ(frames[k].time, k / 10.0);
    EXPECT_GT(frames[k].power, 0.0);
  }
  EXPECT_EQ(summary.frames, 11);
  EXPECT_GE(summary.seconds, 0.0);
}

// A frame whose period runs past the recording's end hears what the
// recording holds: at 1e-9 Hz (a period of 10^13 samples) the one frame is
// the same as at 1 Hz, whose period is the whole 1 s recording. Before, its
// span overflowed an int and the frame came out silent.
TEST(DirectionFinder, AFramePeriodFarPastTheEndHearsTheRecording) {
  const MicrophoneArray array = CubeArray(0.2, kRate);
  const AudioBuffer recording = ClapRecording(array, 1.0, {0.105}, 11);
  DoaOptions whole, far;
  whole.frame_rate = 1.0;
  far.frame_rate = 1e-9;
  ASSERT_TRUE(far.IsValid());
  const std::vector<DoaFrame> a = DirectionFinder(array, whole).Run(recording);
  const std::vector<DoaFrame> b = DirectionFinder(array, far).Run(recording);
  ASSERT_EQ(a.size(), 1u);
  ASSERT_EQ(b.size(), 1u);
  ASSERT_FALSE(b.front().signals.empty());
  EXPECT_LE(AngleDeg(b.front().signals.front().direction_array, kDirection), 2.0);
  ASSERT_EQ(a.front().signals.size(), b.front().signals.size());
  for (size_t i = 0; i < a.front().signals.size(); ++i) {
    EXPECT_EQ(a.front().signals[i].direction_array, b.front().signals[i].direction_array);
    EXPECT_EQ(a.front().signals[i].energy, b.front().signals[i].energy);
  }
}

TEST(DirectionFinder, ShortAndEmptyRecordingsAndShortWindowsRun) {
  const MicrophoneArray array = CubeArray(0.2, kRate);
  std::mt19937_64 rng(7);
  // Shorter than one STFT frame: one frame, zero-padded.
  AudioBuffer recording = SilentRecording(array, 100);
  AddNoise(kNoisePower, rng, &recording);
  EXPECT_EQ(DirectionFinder(array, DoaOptions{}).Run(recording).size(), 1u);
  EXPECT_TRUE(DirectionFinder(array, DoaOptions{}).Run(SilentRecording(array, 0)).empty());
  // A window shorter than fft_size, and a limited band, still find a clap.
  DoaOptions options;
  options.window = 0.02;
  options.max_frequency = 4000.0;
  AudioBuffer clap = SilentRecording(array, 4800);
  AddSource(array, {kDirection, Clap(0.02, 0.005, 0.3, kRate, rng), 0.002}, &clap);
  AddNoise(kNoisePower, rng, &clap);
  const std::vector<DoaFrame> frames = DirectionFinder(array, options).Run(clap);
  ASSERT_EQ(frames.size(), 3u);
  ASSERT_FALSE(frames.front().signals.empty());
  EXPECT_LE(AngleDeg(frames.front().signals.front().direction_array, kDirection), 2.0);
  EXPECT_LE(frames.front().signals.front().frequency, 4000.0 * std::exp2(1.0 / 6.0));
}

TEST(DirectionFinder, NoiseOnlySegmentIsSilentAndClapFramesAreActive) {
  // Claps 5 ms into frames 0 .. 5 of 2 s; noise alone after 0.6 s.
  const MicrophoneArray array = CubeArray(0.2, kRate);
  const DirectionFinder finder(array, DoaOptions{});
  std::vector<double> times;
  for (int k = 0; k < 6; ++k) times.push_back(0.1 * k + 0.005);
  const AudioBuffer recording = ClapRecording(array, 2.0, times, 2);
  DoaSummary summary;
  const std::vector<DoaFrame> frames = finder.Run(recording, &summary);
  ASSERT_EQ(frames.size(), 20u);
  for (int k = 0; k < 6; ++k) {
    ASSERT_FALSE(frames[k].signals.empty()) << "frame " << k;
    EXPECT_LE(AngleDeg(frames[k].signals.front().direction_array, kDirection), 2.0);
  }
  for (int k = 7; k < 20; ++k) EXPECT_TRUE(frames[k].signals.empty()) << "frame " << k;
  // The floor is the noise's power (sampling error of 512 x 8 samples: a few %).
  EXPECT_NEAR(summary.noise_floor / kNoisePower, 1.0, 0.15);
  int64_t silent = 0, directions = 0;
  for (const DoaFrame& f : frames) {
    silent += f.signals.empty();
    directions += static_cast<int64_t>(f.signals.size());
  }
  EXPECT_EQ(summary.silent_frames, silent);
  EXPECT_EQ(summary.directions, directions);
}

TEST(DirectionFinder, ClapEveryQuarterSecondLeavesTheFloorAtTheNoise) {
  const MicrophoneArray array = CubeArray(0.2, kRate);
  const DirectionFinder finder(array, DoaOptions{});
  std::vector<double> times;
  for (int k = 0; k < 12; ++k) times.push_back(0.25 * k + 0.01);
  DoaSummary summary;
  finder.Run(ClapRecording(array, 3.0, times, 3), &summary);
  EXPECT_NEAR(summary.noise_floor / kNoisePower, 1.0, 0.15);
}

// A room whose reverberation never falls away: claps every 0.1 s over a bed
// of incoherent sound (as the renderer's late tail is) 6 dB under their
// loudest block, so the quietest tenth of the recording is the bed and no
// frame is 10 dB above it. The floor rule hears nothing; a frame whose sound
// rises within it by activity_rise_db is heard, and the bed alone is not.
TEST(DirectionFinder, ClapsOverABedThatNeverFallsAreHeardByTheirRise) {
  const MicrophoneArray array = CubeArray(0.2, kRate);
  std::vector<double> times;
  for (int k = 0; k < 20; ++k) times.push_back(0.1 * k + 0.03);
  AudioBuffer claps = ClapRecording(array, 2.0, times, 5);
  const double clap_power = LoudestBlockPower(claps, 0, 1600, 512);
  std::mt19937_64 rng(6);
  AudioBuffer bed = SilentRecording(array, claps.FrameCount());
  AddNoise(clap_power * std::pow(10.0, -0.6), rng, &bed);
  for (int m = 0; m < array.size(); ++m) {
    for (int64_t t = 0; t < claps.FrameCount(); ++t) claps.channels[m][t] += bed.channels[m][t];
  }
  DoaOptions options;
  DoaSummary summary;
  DirectionFinder(array, options).Run(claps, &summary);
  EXPECT_EQ(summary.frames, 20);
  EXPECT_EQ(summary.silent_frames, 20);  // the limit the rise rule is for
  options.activity_rise_db = 2.5;
  const std::vector<DoaFrame> frames = DirectionFinder(array, options).Run(claps, &summary);
  ASSERT_EQ(frames.size(), 20u);
  for (const DoaFrame& f : frames) {
    ASSERT_FALSE(f.signals.empty()) << "frame " << f.frame;
    EXPECT_LE(AngleDeg(f.signals.front().direction_array, kDirection), 3.0) << "frame " << f.frame;
  }
  DirectionFinder(array, options).Run(bed, &summary);
  EXPECT_EQ(summary.silent_frames, summary.frames);
}

TEST(DirectionFinder, ToneReportsTheThirdOctaveBandContainingIt) {
  // In the whole-window mode: a 4 ms hop's 128-point FFT has 125 Hz bins,
  // too coarse to place a tone below 2 kHz in its third-octave band (1800 Hz
  // came out in the 1600 Hz band).
  const MicrophoneArray array = CubeArray(0.2, kRate);
  DoaOptions options;
  options.mode = DoaMode::kWindow;
  const DirectionFinder finder(array, options);
  std::mt19937_64 rng(4);
  for (double f : {400.0, 1000.0, 1800.0, 2500.0, 5000.0}) {
    std::vector<double> tone(3200);
    for (size_t t = 0; t < tone.size(); ++t) tone[t] = 0.1 * std::sin(2 * M_PI * f * t / kRate);
    AudioBuffer recording = SilentRecording(array, 9600);  // 0.2 s of sound, 0.4 s of noise
    AddSource(array, {kDirection, tone}, &recording);
    AddNoise(0.01 * 0.005, rng, &recording);  // 20 dB below the tone's power
    const std::vector<DoaFrame> frames = finder.Run(recording);
    ASSERT_FALSE(frames.front().signals.empty()) << f << " Hz";
    // A third-octave band spans 2^(+-1/6) around its centre.
    const double reported = frames.front().signals.front().frequency;
    EXPECT_LE(std::abs(std::log2(reported / f)), 1.0 / 6.0 + 1e-9)
        << f << " Hz reported as " << reported << " Hz";
  }
}

TEST(DirectionFinder, TwoRunsGiveTheSameBits) {
  const MicrophoneArray array = CubeArray(0.2, kRate);
  const DirectionFinder finder(array, DoaOptions{});
  std::vector<double> times;
  for (int k = 0; k < 10; ++k) times.push_back(0.1 * k + 0.02);
  const AudioBuffer recording = ClapRecording(array, 1.0, times, 5);
  const std::vector<DoaFrame> a = finder.Run(recording);
  const std::vector<DoaFrame> b = DirectionFinder(array, DoaOptions{}).Run(recording);
  ASSERT_EQ(a.size(), b.size());
  for (size_t k = 0; k < a.size(); ++k) {
    ASSERT_EQ(a[k].signals.size(), b[k].signals.size());
    EXPECT_EQ(std::memcmp(&a[k].power, &b[k].power, sizeof(double)), 0);
    for (size_t s = 0; s < a[k].signals.size(); ++s) {
      const Signal& x = a[k].signals[s];
      const Signal& y = b[k].signals[s];
      EXPECT_EQ(std::memcmp(x.direction_array.data(), y.direction_array.data(), 3 * sizeof(double)),
                0);
      EXPECT_EQ(std::memcmp(&x.energy, &y.energy, sizeof(double)), 0);
      EXPECT_EQ(x.frequency, y.frequency);
    }
  }
}

TEST(DirectionFinder, EnergyIsTheBandPowerOfTheBeamformedSignal) {
  // White noise from one direction: the beam toward it recovers its power in
  // the band (300 Hz .. Nyquist of 8 kHz: 96% of a white signal's power).
  // In the whole-window mode; the hops report a sum of steered cross-powers
  // over the hops a direction was found in (core/doa/doa.cpp).
  constexpr double kTolerance = 0.1;  // the 3 STFT frames' sampling error
  const MicrophoneArray array = CubeArray(0.2, kRate);
  DoaOptions options;
  options.mode = DoaMode::kWindow;
  const DirectionFinder finder(array, options);
  std::mt19937_64 rng(6);
  AudioBuffer recording = SilentRecording(array, 9600);  // 0.2 s of sound, 0.4 s of noise
  AddSource(array, {kDirection, WhiteNoise(3200, 0.1, rng)}, &recording);
  const std::vector<DoaFrame> frames = finder.Run(recording);
  ASSERT_FALSE(frames.front().signals.empty());
  const double expected = 0.01 * (8000.0 - 300.0) / 8000.0;
  EXPECT_NEAR(frames.front().signals.front().energy / expected, 1.0, kTolerance);
}

}  // namespace
}  // namespace rassl
