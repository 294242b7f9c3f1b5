// Audio rendering against the geometry and physics it models, in box rooms
// built in code: inter-microphone delays equal the geometric ones, amplitude
// falls as 1 / L, a first-order reflection arrives at its image delay scaled
// by sqrt(1 - alpha), the late tail decays at the room's T60, the sensor
// noise meets the SNR, tones and WAV sources come out as emitted, and the
// seed fixes every bit.
#include "sim/acoustics/audio_renderer.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/fft.h"
#include "core/formats/wav_io.h"
#include "sim/acoustics/image_sources.h"
#include "sim/mesh/mesh_builders.h"
#include "sim/scenario/scenario.h"

namespace rassl::sim {
namespace {

using ::testing::HasSubstr;

constexpr double kC = 343.0;     // m/s, set in every scenario
constexpr double kFs = 16000.0;  // Hz
// Delays: the brief's 0.1 sample (the Kaiser sinc is accurate to ~1e-3
// sample inside 2 .. 7.2 kHz; 0.1 leaves room for the noise of the fit).
constexpr double kDelayTolerance = 0.1;  // samples
// Amplitudes: the kernel's passband ripple over the clap band is < 0.1 %.
constexpr double kAmplitudeTolerance = 0.01;  // relative
// T60 from a Schroeder fit of one noise tail: a few percent of estimation
// noise; the brief's 10 %.
constexpr double kT60Tolerance = 0.10;  // relative
constexpr double kSnrTolerance = 0.5;   // dB

// A box room 6 x 5 x 3 m (sides named as kRoomSideNames).
ImageSourceSolver BoxSolver(const Eigen::Vector3d& size = {6.0, 5.0, 3.0}) {
  return ImageSourceSolver(MakeBox(Eigen::Vector3d::Zero(), size, kRoomSideNames, Facing::kInward));
}

// A scenario in text: the box's materials, c = 343 m/s, no air absorption.
std::string Text(const std::string& top, const std::string& source, const std::string& array,
                 const std::string& audio, const std::string& materials = "default = 0.1\n") {
  return "mesh = \"room.obj\"\n" + top + "[materials]\n" + materials +
         "[air]\nspeed_of_sound = 343.0\nabsorption = false\n[[sources]]\n" + source +
         "\n[array]\n" + array + "\n[audio]\n" + audio + "\n";
}

Scenario Parse(const std::string& text, const std::filesystem::path& file = "tests/sim/audio.toml",
               bool check = false) {
  return ParseScenario(text, file, check);
}

// The recording before its peak normalisation, in double.
std::vector<std::vector<double>> Raw(const AudioRecording& recording) {
  std::vector<std::vector<double>> raw;
  for (const std::vector<float>& channel : recording.audio.channels) {
    std::vector<double>& out = raw.emplace_back();
    for (float v : channel) out.push_back(v / recording.summary.gain);
  }
  return raw;
}

// The delay of `b` relative to `a` in samples: the cross-correlation peak
// (parabolic), then a phase-slope fit of the cross-spectrum over [lo, hi] Hz.
double RelativeDelay(const std::vector<double>& a, const std::vector<double>& b, double lo,
                     double hi) {
  const int size = NextPowerOfTwo(static_cast<int>(2 * std::max(a.size(), b.size())));
  const RealFft fft(size);
  std::vector<double> time(static_cast<size_t>(size), 0.0);
  std::vector<std::complex<double>> fa(static_cast<size_t>(fft.bins())), fb(fa.size()),
      x(fa.size());
  std::copy(a.begin(), a.end(), time.begin());
  fft.Forward(time, fa);
  std::fill(time.begin(), time.end(), 0.0);
  std::copy(b.begin(), b.end(), time.begin());
  fft.Forward(time, fb);
  for (size_t i = 0; i < x.size(); ++i) x[i] = fb[i] * std::conj(fa[i]);
  // Coarse: the correlation peak.
  fft.Inverse(x, time);
  const auto peak = std::max_element(time.begin(), time.end());
  const int index = static_cast<int>(peak - time.begin());
  const double ym = time[static_cast<size_t>((index - 1 + size) % size)];
  const double y0 = *peak;
  const double yp = time[static_cast<size_t>((index + 1) % size)];
  double coarse = index + 0.5 * (ym - yp) / (ym - 2 * y0 + yp);
  if (coarse > size / 2) coarse -= size;
  // Fine: weighted least squares of the residual phase against frequency.
  double num = 0.0, den = 0.0;
  for (int i = 0; i < fft.bins(); ++i) {
    const double f = kFs * i / size;
    if (f < lo || f > hi) continue;
    const double w = 2.0 * std::numbers::pi * i / size;  // rad per sample of delay
    const std::complex<double> r = x[static_cast<size_t>(i)] * std::polar(1.0, w * coarse);
    const double weight = std::abs(r);
    num += weight * w * std::arg(r);
    den += weight * w * w;
  }
  return coarse - num / den;
}

// A number for RecordProperty, to 3 significant digits.
std::string Format(double value) {
  std::ostringstream out;
  out << std::setprecision(3) << value;
  return out.str();
}

// A part of a signal, [begin, end) samples.
std::vector<double> Slice(const std::vector<double>& x, int64_t begin, int64_t end) {
  return std::vector<double>(x.begin() + begin, x.begin() + std::min<int64_t>(end, x.size()));
}

double Energy(const std::vector<double>& x) {
  double e = 0.0;
  for (double v : x) e += v * v;
  return e;
}

// Anechoic-like: direct path only, no tail, no noise worth the name.
const std::string kQuiet = "reverb_tail = false\nsnr_db = 200.0\n";
const std::string kOneFrame = "duration = 0.1\nframe_rate = 10.0\nmax_order = 0\n";

TEST(AudioRenderer, InterMicrophoneDelaysMatchGeometry) {
  const ImageSourceSolver solver = BoxSolver();
  const Eigen::Vector3d p_source(1.3, 1.7, 1.1);
  const Scenario scenario = Parse(Text(kOneFrame, "position = [1.3, 1.7, 1.1]",
                                       "position = [3.9, 2.6, 1.6]\n"
                                       "orientation = [0.9, 0.1, 0.3, 0.2]",
                                       kQuiet));
  const AudioRecording recording = RenderAudio(scenario, solver, 5);
  ASSERT_EQ(recording.audio.ChannelCount(), 8);
  const auto raw = Raw(recording);
  const Pose pose = scenario.array[0].pose;
  auto delay = [&](int m) {
    return (p_source - pose.PointToWorld(recording.array.positions_array[m])).norm() / kC * kFs;
  };
  double worst = 0.0;
  for (int m = 1; m < 8; ++m) {
    const double measured = RelativeDelay(raw[0], raw[m], 2200.0, 7000.0);
    const double expected = delay(m) - delay(0);
    EXPECT_NEAR(measured, expected, kDelayTolerance) << "microphone " << m;
    worst = std::max(worst, std::abs(measured - expected));
  }
  RecordProperty("worst_delay_error_samples", Format(worst));
}

TEST(AudioRenderer, AmplitudeFallsAsOneOverDistance) {
  const ImageSourceSolver solver = BoxSolver();
  const std::string mics = kQuiet + "microphones = [[0.0, 0.0, 0.0], [0.0, 0.0, 0.05]]\n";
  auto rms = [&](double x) {
    const Scenario scenario = Parse(Text(kOneFrame, "position = [1.0, 2.5, 1.5]",
                                         "position = [" + std::to_string(x) + ", 2.5, 1.5]", mics));
    return std::sqrt(Energy(Raw(RenderAudio(scenario, solver, 3))[0]));
  };
  // L = 1 m and L = 4 m, the same seed so the same clap.
  const double near = rms(2.0);
  const double far = rms(5.0);
  EXPECT_NEAR(near / far, 4.0, 4.0 * kAmplitudeTolerance);
}

TEST(AudioRenderer, FirstOrderReflectionHasImageDelayAndAmplitude) {
  // Only the floor reflects (alpha 0.75: amplitude x 0.5); a 2 ms clap.
  const ImageSourceSolver solver = BoxSolver({10.0, 10.0, 6.0});
  const Scenario scenario = Parse(Text(
      "duration = 0.1\nframe_rate = 10.0\nmax_order = 1\n",
      "position = [4.0, 5.0, 3.0]\n[sources.sound]\nduration = 0.002", "position = [6.0, 5.0, 3.0]",
      kQuiet + "microphones = [[0.0, 0.0, 0.0], [0.0, 0.0, 0.05]]\n",
      "default = 1.0\nfloor = 0.75\n"));
  const AudioRecording recording = RenderAudio(scenario, solver, 8);
  const std::vector<double> x = Raw(recording)[0];
  // Direct: L0 = 2 m; floor image at z = -3: L1 = sqrt(4 + 36).
  const double l0 = 2.0, l1 = std::sqrt(40.0);
  const int64_t d0 = static_cast<int64_t>(l0 / kC * kFs), d1 = static_cast<int64_t>(l1 / kC * kFs);
  const int64_t span = 100;  // samples: the 2 ms clap and the kernel's half
  const std::vector<double> direct = Slice(x, d0 - 45, d0 + span);
  const std::vector<double> reflected = Slice(x, d1 - 45, d1 + span);
  EXPECT_NEAR(RelativeDelay(direct, reflected, 2200.0, 7000.0) + (d1 - d0), (l1 - l0) / kC * kFs,
              kDelayTolerance);
  // Energy ratio (1 - alpha) (L0 / L1)^2, as an amplitude ratio.
  EXPECT_NEAR(std::sqrt(Energy(reflected) / Energy(direct)), 0.5 * l0 / l1,
              0.5 * l0 / l1 * kAmplitudeTolerance);
  // Nothing else arrives: the other walls absorb all.
  EXPECT_LT(Energy(Slice(x, d1 + span + 10, x.size())), 1e-6 * Energy(direct));
}

TEST(AudioRenderer, ReflectionSpectrumFollowsTheBandAbsorptions) {
  // The floor absorbs 0.75 in the 4 and 8 kHz bands only: the reflection's
  // response relative to the direct path's is 1 at 2 kHz, 0.5 from 4 kHz,
  // linear in log2 f between (times L0 / L1).
  const ImageSourceSolver solver = BoxSolver({10.0, 10.0, 6.0});
  const Scenario scenario = Parse(Text(
      "duration = 0.1\nframe_rate = 10.0\nmax_order = 1\n",
      "position = [4.0, 5.0, 3.0]\n[sources.sound]\nduration = 0.002", "position = [6.0, 5.0, 3.0]",
      kQuiet + "microphones = [[0.0, 0.0, 0.0], [0.0, 0.0, 0.05]]\n",
      "default = 1.0\nfloor = [0.0, 0.0, 0.0, 0.0, 0.0, 0.75, 0.75]\n"));
  const std::vector<double> x = Raw(RenderAudio(scenario, solver, 8))[0];
  const double l0 = 2.0, l1 = std::sqrt(40.0);
  const int64_t d0 = static_cast<int64_t>(l0 / kC * kFs), d1 = static_cast<int64_t>(l1 / kC * kFs);
  const int size = 256;
  const RealFft fft(size);
  auto spectrum = [&](int64_t begin) {
    std::vector<double> time(static_cast<size_t>(size), 0.0);
    const std::vector<double> part = Slice(x, begin, begin + 145);
    std::copy(part.begin(), part.end(), time.begin());
    std::vector<std::complex<double>> out(static_cast<size_t>(fft.bins()));
    fft.Forward(time, out);
    return out;
  };
  const auto direct = spectrum(d0 - 45);
  const auto reflected = spectrum(d1 - 45);
  for (int bin = 36; bin <= 108; bin += 8) {  // 2.25 .. 6.75 kHz
    const double f = kFs * bin / size;
    const double u = std::clamp(std::log2(f / 2000.0), 0.0, 1.0);
    const double expected = ((1.0 - u) * 1.0 + u * 0.5) * l0 / l1;
    const double measured =
        std::abs(reflected[static_cast<size_t>(bin)]) / std::abs(direct[static_cast<size_t>(bin)]);
    // The 81-tap window smooths the band response over ~400 Hz: 3 %.
    EXPECT_NEAR(measured, expected, 0.03 * expected) << f << " Hz";
  }
}

TEST(AudioRenderer, TailDecaysAtTheRoomT60) {
  // One clap at t = 0 in the 6 x 5 x 3 m box, alpha 0.1 everywhere.
  const ImageSourceSolver solver = BoxSolver();
  const Scenario scenario =
      Parse(Text("duration = 3.0\nframe_rate = 1.0\nmax_order = 0\n",
                 "position = [1.5, 2.0, 1.2]\nschedule = { intervals = [[0.0, 0.5]] }",
                 "position = [4.0, 3.0, 1.5]", "snr_db = 200.0\n"));
  const AudioRecording recording = RenderAudio(scenario, solver, 21);
  // Eyring: T60 = 24 ln 10 V / (c (-S ln(1 - alpha))), V = 90, S = 126.
  const double t60 = 24.0 * std::numbers::ln10 * 90.0 / (kC * -126.0 * std::log(0.9));
  EXPECT_NEAR(recording.summary.reverberation_time, t60, 1e-9 * t60);
  // Schroeder backward integration per channel, slope from -5 to -25 dB.
  double worst = 0.0;
  for (const std::vector<double>& x : Raw(recording)) {
    std::vector<double> edc(x.size());
    double sum = 0.0;
    for (size_t n = x.size(); n-- > 0;) edc[n] = (sum += x[n] * x[n]);
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    int count = 0;
    for (size_t n = 0; n < x.size(); ++n) {
      const double db = 10.0 * std::log10(edc[n] / edc[0]);
      if (db > -5.0 || db < -25.0) continue;
      const double t = n / kFs;
      sx += t, sy += db, sxx += t * t, sxy += t * db, ++count;
    }
    const double slope = (count * sxy - sx * sy) / (count * sxx - sx * sx);  // dB/s
    const double measured = -60.0 / slope;
    EXPECT_NEAR(measured, t60, kT60Tolerance * t60);
    worst = std::max(worst, std::abs(measured - t60) / t60);
  }
  RecordProperty("worst_t60_relative_error", Format(worst));
}

TEST(AudioRenderer, SensorNoiseMeetsTheSnr) {
  const ImageSourceSolver solver = BoxSolver();
  const std::string top = "duration = 1.0\nframe_rate = 10.0\nmax_order = 2\n";
  const std::string source = "position = [1.5, 2.0, 1.2]";
  const Eigen::Vector3d p_source(1.5, 2.0, 1.2), p_array(4.0, 3.0, 1.5);
  const std::string array = "position = [4.0, 3.0, 1.5]";
  const auto clean =
      Raw(RenderAudio(Parse(Text(top, source, array, "snr_db = 200.0\n")), solver, 4));
  const AudioRecording noisy =
      RenderAudio(Parse(Text(top, source, array, "snr_db = 10.0\n")), solver, 4);
  const auto dirty = Raw(noisy);
  // Signal: every frame's [t_k + tau, t_k + tau + 10 ms), tau the direct delay.
  const double tau = (p_source - p_array).norm() / kC;
  double signal = 0.0, noise = 0.0;
  int64_t signal_count = 0, noise_count = 0;
  for (size_t m = 0; m < clean.size(); ++m) {
    for (size_t n = 0; n < clean[m].size(); ++n) {
      const double e = dirty[m][n] - clean[m][n];
      noise += e * e;
      ++noise_count;
      const double t = n / kFs;
      const double phase = t - 0.1 * std::floor(t / 0.1 + 1e-9);
      if (phase >= tau - 1e-9 && phase < tau + 0.01) {
        signal += clean[m][n] * clean[m][n];
        ++signal_count;
      }
    }
  }
  const double snr = 10.0 * std::log10((signal / signal_count) / (noise / noise_count));
  EXPECT_NEAR(snr, 10.0, kSnrTolerance);
  EXPECT_NEAR(noisy.summary.noise_std / noisy.summary.gain, std::sqrt(noise / noise_count),
              0.02 * std::sqrt(noise / noise_count));
  RecordProperty("snr_error_db", Format(snr - 10.0));
}

TEST(AudioRenderer, SameSeedSameBitsDifferentSeedDifferentNoise) {
  const ImageSourceSolver solver = BoxSolver();
  const Scenario scenario =
      Parse(Text("duration = 0.5\nframe_rate = 8.0\nmax_order = 2\n", "position = [1.5, 2.0, 1.2]",
                 "position = [4.0, 3.0, 1.5]", ""));
  const AudioRecording a = RenderAudio(scenario, solver, 11);
  const AudioRecording b = RenderAudio(scenario, solver, 11);
  const AudioRecording c = RenderAudio(scenario, solver, 12);
  EXPECT_EQ(a.audio.channels, b.audio.channels);
  EXPECT_NE(a.audio.channels, c.audio.channels);
  // The peak is at -6 dBFS.
  float peak = 0.0f;
  for (const auto& channel : a.audio.channels) {
    for (float v : channel) peak = std::max(peak, std::abs(v));
  }
  EXPECT_FLOAT_EQ(peak, 0.5f);
  EXPECT_EQ(a.summary.samples, 8000);
  EXPECT_GT(a.summary.paths, 0);
}

// The start of each frame's clap at microphone 0, s after the frame's start,
// less the direct delay: where the sound first reaches 1% of the frame's peak.
std::vector<double> ClapOnsets(const AudioRecording& recording, double frame_rate,
                               double direct_delay) {
  const std::vector<double> x = Raw(recording)[0];
  const int64_t period = static_cast<int64_t>(std::lround(kFs / frame_rate));
  std::vector<double> onsets;
  for (int64_t start = 0; start + period <= static_cast<int64_t>(x.size()); start += period) {
    double peak = 0.0;
    for (int64_t t = start; t < start + period; ++t) peak = std::max(peak, std::abs(x[t]));
    int64_t t = start;
    while (t < start + period && std::abs(x[t]) < 0.01 * peak) ++t;
    onsets.push_back(static_cast<double>(t - start) / kFs - direct_delay);
  }
  return onsets;
}

TEST(AudioRenderer, RandomOnsetsFallInTheFramesFirstHalfAndAreSeeded) {
  // 40 frames of 0.1 s, one 10 ms clap each, direct sound only: with
  // random_onsets each clap starts u in [0, 0.05] s into its frame (uniform:
  // standard deviation 0.05 / sqrt 12 = 14 ms); without, at the frame start.
  // Tolerance: microphone 0 is a cube corner, up to 0.26 m (0.76 ms) nearer
  // the source than the centre, plus the 0.5 ms attack and the kernel's
  // ringing before the 1% threshold is reached.
  constexpr double kOnsetTolerance = 0.0015;  // s
  const ImageSourceSolver solver = BoxSolver();
  const std::string top = "duration = 4.0\nframe_rate = 10.0\nmax_order = 0\n";
  const std::string source = "position = [1.5, 2.0, 1.2]";
  const std::string array = "position = [4.0, 3.0, 1.5]";
  const double direct =
      (Eigen::Vector3d(1.5, 2.0, 1.2) - Eigen::Vector3d(4.0, 3.0, 1.5)).norm() / kC;
  const Scenario aligned = Parse(Text(top, source, array, kQuiet));
  const Scenario random = Parse(Text(top, source, array, kQuiet + "random_onsets = true\n"));
  ASSERT_TRUE(random.audio->random_onsets);
  const std::vector<double> at_start = ClapOnsets(RenderAudio(aligned, solver, 7), 10.0, direct);
  const AudioRecording a = RenderAudio(random, solver, 7);
  const std::vector<double> onsets = ClapOnsets(a, 10.0, direct);
  ASSERT_EQ(onsets.size(), 40u);
  double sum = 0.0, sum_squares = 0.0;
  for (size_t k = 0; k < onsets.size(); ++k) {
    EXPECT_NEAR(at_start[k], 0.0, kOnsetTolerance) << "frame " << k;
    EXPECT_GE(onsets[k], -kOnsetTolerance) << "frame " << k;
    EXPECT_LE(onsets[k], 0.05 + kOnsetTolerance) << "frame " << k;
    sum += onsets[k];
    sum_squares += onsets[k] * onsets[k];
  }
  // Spread like a uniform variable (a loose band: 40 draws).
  const double mean = sum / 40.0;
  const double std = std::sqrt(sum_squares / 40.0 - mean * mean);
  EXPECT_GT(std, 0.008);
  EXPECT_LT(std, 0.020);
  RecordProperty("onset_std_s", Format(std));
  // The same seed gives the same bits; another seed other onsets.
  EXPECT_EQ(a.audio.channels, RenderAudio(random, solver, 7).audio.channels);
  EXPECT_NE(onsets, ClapOnsets(RenderAudio(random, solver, 8), 10.0, direct));
}

TEST(AudioRenderer, NoiseFloorIsThePathEnergyWhosePeakPowerEqualsTheNoise) {
  // A tone of 20 ms at level 0.5, direct sound only (no tail): at microphone m its
  // arrival is 0.5 sin(2 pi f t) hann(t) / (sqrt(4 pi) L_m), of mean square
  // 0.25 x 1/2 x 3/8 x E_m over its 20 ms, E_m = 1 / (4 pi L_m^2) being the
  // path's energy as truth.jsonl has it. So the measured energy per unit
  // path energy gives the arrival's peak power (1/2 x 0.25 x E_m), and the
  // floor is the path energy whose peak power is the noise's variance.
  // The level below 1 also pins that it scales the amplitude once (it was
  // applied to the emission and to the room's response: 0.25 x 0.125).
  const ImageSourceSolver solver = BoxSolver();
  const Eigen::Vector3d p_source(1.5, 2.0, 1.2), p_array(4.0, 3.0, 1.5);
  const std::string top = "duration = 1.0\nframe_rate = 10.0\nmax_order = 0\n";
  const std::string source =
      "position = [1.5, 2.0, 1.2]\nfrequency = 3000.0\n[sources.sound]\nkind = \"tone\"\n"
      "duration = 0.02\nlevel = 0.5";
  const std::string array = "position = [4.0, 3.0, 1.5]";
  const AudioRecording clean = RenderAudio(Parse(Text(top, source, array, kQuiet)), solver, 3);
  const AudioRecording noisy = RenderAudio(
      Parse(Text(top, source, array, "reverb_tail = false\nsnr_db = 10.0\n")), solver, 3);
  const auto x = Raw(clean);
  double peak_power_per_energy = 0.0;  // mean over microphones
  for (size_t m = 0; m < x.size(); ++m) {
    const double length = (p_source - (p_array + clean.array.positions_array[m])).norm();
    const double energy = 1.0 / (4.0 * std::numbers::pi * length * length);
    double sum = 0.0;
    int64_t count = 0;
    for (size_t n = 0; n < x[m].size(); ++n) {
      const double t = n / kFs - length / kC;
      const double phase = t - 0.1 * std::floor(t / 0.1 + 1e-9);
      if (t < 0.0 || phase >= 0.02) continue;
      sum += x[m][n] * x[m][n];
      ++count;
    }
    const double mean_square = sum / (10 * 0.02 * kFs);  // over the 10 tones' samples
    ASSERT_GT(count, 0);
    peak_power_per_energy += mean_square / (3.0 / 8.0) / energy / x.size();
  }
  EXPECT_NEAR(peak_power_per_energy, 0.5 * 0.25, 0.01 * 0.5 * 0.25);
  const double noise = noisy.summary.noise_std / noisy.summary.gain;
  ASSERT_EQ(noisy.summary.noise_floor_energy.size(), 1u);
  EXPECT_NEAR(noisy.summary.noise_floor_energy[0], noise * noise / peak_power_per_energy,
              0.01 * noise * noise / peak_power_per_energy);
  // 190 dB less noise: a floor 190 dB lower.
  ASSERT_EQ(clean.summary.noise_floor_energy.size(), 1u);
  EXPECT_NEAR(clean.summary.noise_floor_energy[0] / noisy.summary.noise_floor_energy[0], 1e-19,
              0.03e-19);
  // A clap of 10 ms peaks at 0.72 of its unit amplitude (power 0.51): its
  // floor is the noise's variance over 0.51 level^2.
  const AudioRecording clap = RenderAudio(
      Parse(Text(top, "position = [1.5, 2.0, 1.2]", array, "snr_db = 10.0\n")), solver, 3);
  const double clap_noise = clap.summary.noise_std / clap.summary.gain;
  EXPECT_NEAR(clap.summary.noise_floor_energy[0] * 0.5134, clap_noise * clap_noise,
              1e-3 * clap_noise * clap_noise);
}

TEST(AudioRenderer, ToneSpectrumPeaksAtItsFrequency) {
  const ImageSourceSolver solver = BoxSolver();
  const Scenario scenario =
      Parse(Text("duration = 1.0\nframe_rate = 10.0\nmax_order = 1\n",
                 "position = [1.5, 2.0, 1.2]\nfrequency = 1250.0\n[sources.sound]\nkind = \"tone\"",
                 "position = [4.0, 3.0, 1.5]", "snr_db = 30.0\n"));
  const std::vector<double> x = Raw(RenderAudio(scenario, solver, 2))[0];
  const int size = NextPowerOfTwo(static_cast<int>(x.size()));
  const RealFft fft(size);
  std::vector<double> time(static_cast<size_t>(size), 0.0);
  std::copy(x.begin(), x.end(), time.begin());
  std::vector<std::complex<double>> spectrum(static_cast<size_t>(fft.bins()));
  fft.Forward(time, spectrum);
  const auto peak = std::max_element(spectrum.begin() + 1, spectrum.end(),
                                     [](auto a, auto b) { return std::abs(a) < std::abs(b); });
  const double f = kFs * static_cast<double>(peak - spectrum.begin()) / size;
  // The burst train repeats at 10 Hz: its lines are 10 Hz apart.
  EXPECT_NEAR(f, 1250.0, 10.0);
}

TEST(AudioRenderer, ToneAboveNyquistIsRefused) {
  const ImageSourceSolver solver = BoxSolver();
  const Scenario scenario =
      Parse(Text(kOneFrame,
                 "position = [1.5, 2.0, 1.2]\nfrequency = 9000.0\n[sources.sound]\n"
                 "kind = \"tone\"",
                 "position = [4.0, 3.0, 1.5]", kQuiet));
  try {
    RenderAudio(scenario, solver, 1);
    FAIL() << "rendered a 9 kHz tone at 16 kHz";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("audio.toml"));
    EXPECT_THAT(e.what(), HasSubstr("sources[0].sound"));
  }
}

// A folder of its own for WAV files, removed at the end.
class AudioFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ =
        std::filesystem::temp_directory_path() / ("rassl_audio_test_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
    std::ofstream(dir_ / "room.obj") << "v 0 0 0\n";  // the scenario's mesh must exist
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  // White noise WAV of `channels` channels at `rate`.
  void WriteNoise(const std::string& name, int channels, double rate) {
    AudioBuffer wav;
    wav.sample_rate = rate;
    std::mt19937_64 rng(77);
    std::uniform_real_distribution<float> uniform(-0.5f, 0.5f);
    for (int c = 0; c < channels; ++c) {
      std::vector<float>& channel = wav.channels.emplace_back(3000);
      for (float& v : channel) v = uniform(rng);
    }
    WriteWav(wav, dir_ / name);
  }

  Scenario FileScenario(const std::string& name) {
    return Parse(Text(kOneFrame,
                      "position = [1.3, 1.7, 1.1]\n[sources.sound]\nkind = \"file\"\n"
                      "file = \"" +
                          name + "\"",
                      "position = [3.9, 2.6, 1.6]", kQuiet),
                 dir_ / "s.toml", /*check=*/true);
  }

  std::filesystem::path dir_;
};

TEST_F(AudioFileTest, FileSourceIsRenderedWithGeometricDelays) {
  WriteNoise("noise.wav", 1, kFs);
  const ImageSourceSolver solver = BoxSolver();
  const Scenario scenario = FileScenario("noise.wav");
  const AudioRecording recording = RenderAudio(scenario, solver, 5);
  const auto raw = Raw(recording);
  const Eigen::Vector3d p_source(1.3, 1.7, 1.1), p_array(3.9, 2.6, 1.6);
  auto delay = [&](int m) {
    return (p_source - (p_array + recording.array.positions_array[m])).norm() / kC * kFs;
  };
  double worst = 0.0;
  for (int m = 1; m < 8; ++m) {
    const double error = RelativeDelay(raw[0], raw[m], 500.0, 6000.0) - (delay(m) - delay(0));
    EXPECT_NEAR(error, 0.0, kDelayTolerance) << "microphone " << m;
    worst = std::max(worst, std::abs(error));
  }
  RecordProperty("worst_delay_error_samples", Format(worst));
}

TEST_F(AudioFileTest, StereoOrWrongRateFilesAreRefused) {
  const ImageSourceSolver solver = BoxSolver();
  WriteNoise("stereo.wav", 2, kFs);
  WriteNoise("rate.wav", 1, 44100.0);
  for (const std::string name : {"stereo.wav", "rate.wav"}) {
    try {
      RenderAudio(FileScenario(name), solver, 1);
      FAIL() << "rendered " << name;
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), HasSubstr("s.toml"));
      EXPECT_THAT(e.what(), HasSubstr("sources[0].sound.file"));
      EXPECT_THAT(e.what(), HasSubstr(name));
    }
  }
  // Not a WAV file at all.
  std::ofstream(dir_ / "text.wav") << "not a wav";
  EXPECT_THROW(RenderAudio(FileScenario("text.wav"), solver, 1), Error);
}

}  // namespace
}  // namespace rassl::sim
