// Audio rendering: the microphone signals of a scenario by the image-source
// method (J. B. Allen and D. A. Berkley, "Image method for efficiently
// simulating small-room acoustics", JASA 65, 1979), with fractional delays
// by a windowed sinc (T. I. Laakso et al., "Splitting the unit delay", IEEE
// SP Magazine, 1996), a diffuse late tail of exponentially decaying noise
// matched to Eyring's reverberation time (the image-source density argument,
// Kuttruff, "Room Acoustics", section 4.1), and sensor noise at a set SNR.
//
// Emission. At every frame time t_k = k / frame_rate at which a source is
// active (its schedule), a clap or tone burst starts at t_k ("continuous
// clapping": one burst per frame, as the front end sees one per frame), or,
// with [audio] random_onsets, at t_k + u, u uniform in [0, min(T/2, T -
// duration)] (T the frame period; its own RNG stream per source and frame):
// a real recording is not aligned to the frames, and the later half of the
// frame is left for the burst's early reflections to arrive in it; a
// file source plays on while active, its sample index being the time since
// the start of the current active span (looping). Frame k emits on the
// sample grid n in [ceil(t_k fs), ceil(t_{k+1} fs)); like the simulator, a
// frame sounds or is silent as a whole (a file plays the whole frame).
//   clap: white Gaussian noise band-limited (FFT mask) to 2 kHz ..
//         min(8 kHz, 0.45 fs), unit RMS, under a 0.5 ms sin^2 attack and an
//         exponential decay of 60 dB over `duration` (the paper's claps are
//         short broadband bursts with most energy above 2 kHz);
//   tone: a Hann-windowed sine at the source's `frequency` over `duration`;
//   file: the WAV's samples;
// each times level x sqrt(power), so path energies scale as the simulator's.
//
// Propagation. Positions are those of t_k for the whole frame. Each path of
// FindPaths(source, microphone, max_order) (through the image tree of the
// microphone or the source where frames share its position: the same paths
// to the bit, found faster) adds, to the frame's impulse
// response, a kernel centred at its exact delay L / c (in samples) with
// amplitude 1 / (sqrt(4 pi) L) (energy 1 / (4 pi L^2), as the simulator's)
// and octave-band gains sqrt(prod (1 - alpha_b)) exp(-m_b L / 2). The kernel
// merges the fractional delay and the band filter: with W_b(f) the triangle
// functions of log2 f centred on the 7 band centres (a partition of unity,
// flat below 125 Hz and above 8 kHz), the path's response is
// sum_b g_b W_b(f), and its kernel is sum_b g_b h_b(t - delay), h_b the
// band-limited inverse transform of W_b under a Kaiser window (beta 8) of
// half-length max(40, 2.5 ms) samples (81 taps at 16 kHz). With all gains
// equal it is exactly the Kaiser-windowed sinc; it is zero-phase about the
// delay, so no group delay needs removing. h_b is tabulated at 1/64 sample
// and linearly interpolated. The 81-tap window smooths the band response
// over about fs / 40 (400 Hz at 16 kHz): the low bands are not resolved.
// Each frame's response is convolved with the emitted segment by FFT
// (RealFft) and overlap-added into the recording.
//
// Late tail. With [audio] reverb_tail, every (source, microphone) pair gets
// one fixed diffuse tail (the room's response does not change between
// frames) added to every frame's response: Gaussian noise whose squared
// density is (c / V) exp(-6 ln(10) t / T60_b) per second (a sphere of radius
// ct holds 4 pi (ct)^2 c dt / V images in dt, each of energy 1 / (4 pi
// (ct)^2)), per octave band through the same h_b, starting at
// t0 = (max_order + 1) x 4V/S / c (the mean free path, Kosten) with a 10 ms
// raised-cosine fade-in and lasting 1.5 T60 (at most 10 s). T60 per band by
// Eyring with the air term (sim/acoustics/room_acoustics.h). The noise is independent
// between microphones: the real diffuse field is coherent between close
// microphones below about c / (2 spacing); independence is the simple choice.
//
// Sensor noise. White Gaussian, independent per microphone, of standard
// deviation sqrt(P / 10^(snr_db / 10)), where P is the mean square of the
// noise-free recording over all channels and over the samples where sound
// arrives: the union, over sources and active frames, of
// [b_k + tau_min, b_k + tau_min + duration) for bursts (b_k the burst's start) and
// [t_k + tau_min, t_{k+1} + tau_min) for files, tau_min the shortest path
// delay from the source to the array centre at t_k (the direct distance if
// no path). No such sample: no noise.
//
// Finally the recording is scaled by one factor, so its peak is 0.5
// (-6 dBFS), recorded in AudioSummary::gain. Frames render in parallel, each
// with its own RNG streams, and are summed in frame order: the same seed
// gives the same bits. A source and microphone that several frames share at
// the same positions have their response (paths and tail) computed once.
//
// Why over 600 lines: the first 65 are this comment, and emission, path
// kernels, the late tail and the noise share one render's state (paths per
// frame, the emitted signals, the RNG streams); apart they would pass it all.
#include "sim/acoustics/audio_renderer.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <complex>
#include <limits>
#include <map>
#include <numbers>
#include <random>
#include <string>
#include <tuple>

#include "core/air.h"
#include "core/check.h"
#include "core/error.h"
#include "core/fft.h"
#include "core/formats/wav_io.h"
#include "sim/acoustics/room_acoustics.h"
#include "sim/scenario/seed_sequence.h"
#include "sim/scenario/trajectory.h"

namespace rassl::sim {
namespace {

// The clap's band and envelope.
constexpr double kClapLowHz = 2000.0;
constexpr double kClapHighHz = 8000.0;
constexpr double kClapHighFraction = 0.45;  // of the sample rate
constexpr double kClapDecayDb = 60.0;       // over the burst's duration
constexpr double kClapAttack = 0.0005;      // s
// The path kernel: half-length, window, table resolution.
constexpr int kMinKernelHalf = 40;          // samples
constexpr double kKernelHalfTime = 0.0025;  // s
constexpr double kKaiserBeta = 8.0;
constexpr int kKernelOversampling = 64;
// The late tail.
constexpr double kTailFade = 0.01;     // s
constexpr double kTailLength = 1.5;    // x T60
constexpr double kMaxTailTime = 10.0;  // s
// Frames rendered at once before their overlap-add (bounds the memory).
constexpr int64_t kFramesPerBlock = 32;
// Shared responses kept at most (samples of all of them, 256 MB): a source
// moving between many held positions would otherwise keep one response per
// position and microphone, up to 10 s of tail each.
constexpr int64_t kSharedResponseBudget = int64_t{1} << 25;

// Image trees kept at most: the positions (a still array's microphones and
// centre, a still source) that the most frames share. A tree of the
// classroom at order 4 holds a few thousand images; 64 such trees are a few
// MB, and a trajectory pausing at many places cannot make them hundreds.
constexpr size_t kMaxTrees = 64;
// The peak of the final recording.
constexpr double kPeak = 0.5;
// RNG streams: a tag in the top byte, then source and frame or microphone.
constexpr uint64_t kEmissionTag = 1;
constexpr uint64_t kTailTag = 2;
constexpr uint64_t kNoiseTag = 3;
constexpr uint64_t kOnsetTag = 4;
// A random onset lies in the first this share of its frame.
constexpr double kMaxOnsetShare = 0.5;

std::mt19937_64 StreamRng(uint64_t seed, uint64_t tag, uint64_t a, uint64_t b) {
  const uint64_t stream = (tag << 56) ^ (a << 40) ^ b;
  return SeededEngine({static_cast<uint32_t>(seed), static_cast<uint32_t>(seed >> 32),
                       static_cast<uint32_t>(stream), static_cast<uint32_t>(stream >> 32)});
}

// The triangle weight of octave band b at frequency f (Hz): the bands
// interpolate linearly on log2 f between centres, flat outside them.
double BandWeight(size_t b, double f) {
  const double last = static_cast<double>(kOctaveBandsHz.size() - 1);
  const double u = f > 0.0 ? std::clamp(std::log2(f / kOctaveBandsHz[0]), 0.0, last) : 0.0;
  return std::max(0.0, 1.0 - std::abs(u - static_cast<double>(b)));
}

// The band kernels h_b(t), t in samples in [-half, half], tabulated.
class PathKernel {
 public:
  explicit PathKernel(double sample_rate)
      : half_(
            std::max(kMinKernelHalf, static_cast<int>(std::ceil(kKernelHalfTime * sample_rate)))) {
    // h_b(j / O) = O x IFFT_N of W_b(k / P), P samples of period, N = O P.
    const int period = NextPowerOfTwo(std::max(2048, 16 * half_));
    const int n = kKernelOversampling * period;
    const RealFft fft(n);
    std::vector<std::complex<double>> spectrum(static_cast<size_t>(fft.bins()));
    std::vector<double> time(static_cast<size_t>(n));
    const int steps = 2 * half_ * kKernelOversampling;
    table_.assign(static_cast<size_t>(steps + 2), {});
    for (size_t b = 0; b < kOctaveBandsHz.size(); ++b) {
      // The band's response up to Nyquist (trapezoid weight at Nyquist).
      std::fill(spectrum.begin(), spectrum.end(), 0.0);
      for (int k = 0; k <= period / 2; ++k) {
        const double weight = k == period / 2 ? 0.5 : 1.0;
        spectrum[static_cast<size_t>(k)] =
            weight * BandWeight(b, sample_rate * static_cast<double>(k) / period);
      }
      fft.Inverse(spectrum, time);
      // Windowed samples at offsets -half .. half in steps of 1 / O.
      for (int i = 0; i <= steps; ++i) {
        const int j = i - half_ * kKernelOversampling;
        const double t = static_cast<double>(j) / kKernelOversampling;
        const double h = kKernelOversampling * time[static_cast<size_t>((j + n) % n)];
        table_[static_cast<size_t>(i)][b] = h * Window(t);
      }
    }
  }

  int half() const { return half_; }

  // Adds the kernel with band gains `gains`, centred at `center` (samples,
  // fractional), into `ir`, which must hold center + half + 1 samples and
  // center >= half.
  void Add(const std::array<double, 7>& gains, double center, std::vector<double>& ir) const {
    const int64_t first = static_cast<int64_t>(std::ceil(center - half_));
    const int64_t last = static_cast<int64_t>(std::floor(center + half_));
    RASSL_CHECK_MSG(first >= 0 && last < static_cast<int64_t>(ir.size()),
                    "kernel [" << first << ", " << last << "] outside " << ir.size());
    for (int64_t n = first; n <= last; ++n) {
      // Linear interpolation in the table, each band weighted.
      const double position = (static_cast<double>(n) - center + half_) * kKernelOversampling;
      const int i = std::min(static_cast<int>(position), 2 * half_ * kKernelOversampling);
      const double frac = position - i;
      const std::array<double, 7>& lo = table_[static_cast<size_t>(i)];
      const std::array<double, 7>& hi = table_[static_cast<size_t>(i) + 1];
      double value = 0.0;
      for (size_t b = 0; b < gains.size(); ++b)
        value += gains[b] * (lo[b] + frac * (hi[b] - lo[b]));
      ir[static_cast<size_t>(n)] += value;
    }
  }

  // h_b at an integer offset in [-half, half].
  double Tap(size_t band, int offset) const {
    return table_[static_cast<size_t>((offset + half_) * kKernelOversampling)][band];
  }

 private:
  double Window(double t) const {
    const double x = t / half_;
    if (std::abs(x) >= 1.0) return 0.0;
    return std::cyl_bessel_i(0.0, kKaiserBeta * std::sqrt(1.0 - x * x)) /
           std::cyl_bessel_i(0.0, kKaiserBeta);
  }

  int half_;
  std::vector<std::array<double, 7>> table_;  // [i][band], t = i / O - half; one spare row
};

// The first sample of the grid at or after time t.
int64_t SampleAt(double t, double sample_rate) {
  return static_cast<int64_t>(std::ceil(t * sample_rate - 1e-9));
}

// A source's emitted segment in one frame and its response per microphone.
struct SourceResponse {
  std::vector<double> segment;
  std::vector<std::vector<double>> irs;
};

// Source s at one position heard by microphone m at one position: frames
// that share both share its response (the paths' kernels and the tail).
using ResponseKey = std::tuple<size_t, size_t, std::array<double, 3>, std::array<double, 3>>;
struct SharedResponse {
  std::vector<double> ir;
  int64_t paths = 0;
};

ResponseKey MakeResponseKey(size_t s, size_t m, const Eigen::Vector3d& p_source,
                            const Eigen::Vector3d& p_mic) {
  return {s, m, {p_source.x(), p_source.y(), p_source.z()}, {p_mic.x(), p_mic.y(), p_mic.z()}};
}

// A position that frames share: its image tree.
using TreeKey = std::array<double, 3>;
TreeKey MakeTreeKey(const Eigen::Vector3d& p) { return {p.x(), p.y(), p.z()}; }

// One frame's contribution: channels starting at sample `start`.
struct FrameAudio {
  int64_t start = 0;
  std::vector<std::vector<double>> channels;
  int64_t paths = 0;
};

class Renderer {
 public:
  Renderer(const Scenario& scenario, const ImageSourceSolver& solver, uint64_t seed)
      : seed_(seed),
        scenario_(scenario),
        spec_(*scenario.audio),
        solver_(solver),
        fs_(spec_.sample_rate),
        c_(SpeedOfSound(scenario.air)),
        kernel_(fs_) {
    frame_count_ = std::max<int64_t>(
        1, static_cast<int64_t>(std::ceil(scenario.duration * scenario.frame_rate - 1e-9)));
    samples_ = std::max<int64_t>(1, SampleAt(scenario.duration, fs_));
    lead_ = kernel_.half() + 1;
    microphones_ = spec_.microphones;
    if (microphones_.empty()) microphones_ = CubeArray(kDefaultCubeEdge, fs_).positions_array;
    AssignMaterials();
    ReadSounds();
    if (spec_.reverb_tail) MakeTails();
  }

  AudioRecording Render() {
    FindSharedResponses();
    BuildTrees();
    const int channels = static_cast<int>(microphones_.size());
    std::vector<std::vector<double>> sound(static_cast<size_t>(channels),
                                           std::vector<double>(static_cast<size_t>(samples_)));
    // Frames in blocks: parallel within a block, summed in frame order.
    int64_t paths = 0;
    for (int64_t begin = 0; begin < frame_count_; begin += kFramesPerBlock) {
      const int64_t end = std::min(frame_count_, begin + kFramesPerBlock);
      std::vector<FrameAudio> block(static_cast<size_t>(end - begin));
      tbb::parallel_for(begin, end,
                        [&](int64_t k) { block[static_cast<size_t>(k - begin)] = RenderFrame(k); });
      for (const FrameAudio& frame : block) {
        paths += frame.paths;
        OverlapAdd(frame, sound);
      }
    }
    return Finish(std::move(sound), paths);
  }

 private:
  double FrameTime(int64_t k) const { return static_cast<double>(k) / scenario_.frame_rate; }

  // When source s's burst of frame k starts: t_k, or a seeded random time
  // inside the frame with random_onsets (see Emission above).
  double BurstStart(size_t s, int64_t k) const {
    const double t_k = FrameTime(k);
    if (!spec_.random_onsets) return t_k;
    const double period = 1.0 / scenario_.frame_rate;
    const double latest = std::max(
        0.0, std::min(kMaxOnsetShare * period, period - scenario_.sources[s].sound.duration));
    std::mt19937_64 rng = StreamRng(seed_, kOnsetTag, s, static_cast<uint64_t>(k));
    return t_k + latest * std::uniform_real_distribution<double>(0.0, 1.0)(rng);
  }
  int64_t FrameStart(int64_t k) const { return std::min(samples_, SampleAt(FrameTime(k), fs_)); }
  Error Fail(const std::string& message) const {
    return Error(scenario_.file.string(), 0, message);
  }

  // Band absorption per mesh surface, by name.
  void AssignMaterials() {
    for (const std::string& surface : solver_.mesh().surface_names) {
      const auto bands = FindAbsorption(scenario_, surface);
      if (!bands) throw Fail("materials: no absorption for surface \"" + surface + "\"");
      absorption_.push_back(*bands);
    }
    for (size_t b = 0; b < kOctaveBandsHz.size(); ++b) {
      air_[b] = scenario_.air.absorption
                    ? AirAttenuation(kOctaveBandsHz[b], scenario_.air.conditions)
                    : 0.0;
    }
  }

  // File sounds are read once; tones must lie below Nyquist.
  void ReadSounds() {
    sounds_.resize(scenario_.sources.size());
    for (size_t s = 0; s < scenario_.sources.size(); ++s) {
      const SourceSpec& source = scenario_.sources[s];
      const std::string key = "sources[" + std::to_string(s) + "].sound";
      if (source.sound.kind == SoundSpec::Kind::kTone && !(source.frequency < 0.5 * fs_)) {
        throw Fail(key + ": a tone at " + std::to_string(source.frequency) +
                   " Hz is not below half the sample rate " + std::to_string(fs_) + " Hz");
      }
      if (source.sound.kind != SoundSpec::Kind::kFile) continue;
      AudioBuffer wav;
      try {
        wav = ReadWav(source.sound.file);
      } catch (const Error& e) {
        throw Fail(key + ".file: " + e.what());
      }
      if (wav.ChannelCount() != 1) {
        throw Fail(key + ".file: " + source.sound.file.string() + " has " +
                   std::to_string(wav.ChannelCount()) + " channels, expected 1 (mono)");
      }
      if (wav.sample_rate != fs_) {
        throw Fail(key + ".file: " + source.sound.file.string() + " is at " +
                   std::to_string(wav.sample_rate) + " Hz, the audio sample rate is " +
                   std::to_string(fs_) + " Hz");
      }
      sounds_[s].assign(wav.channels[0].begin(), wav.channels[0].end());
    }
  }

  // The room's statistics and one fixed tail per (source, microphone).
  void MakeTails() {
    const RoomStatistics room = ComputeRoomStatistics(solver_.mesh(), absorption_, air_, c_);
    t60_ = room.t60;
    tail_start_ = (scenario_.max_order + 1) * room.mean_free_path / c_;
    const double t60_max = *std::max_element(t60_.begin(), t60_.end());
    if (!(t60_max > 0.0)) return;
    const double end = tail_start_ + std::min(kMaxTailTime, kTailLength * t60_max);
    tail_begin_ = SampleAt(tail_start_, fs_);
    const int64_t length = SampleAt(end, fs_) - tail_begin_;
    const double density = c_ / (room.volume * fs_);  // squared amplitude per sample
    tails_.resize(scenario_.sources.size());
    for (size_t s = 0; s < scenario_.sources.size(); ++s) {
      for (size_t m = 0; m < microphones_.size(); ++m) {
        std::mt19937_64 rng = StreamRng(seed_, kTailTag, s, m);
        tails_[s].push_back(MakeTail(rng, length, density));
      }
    }
  }

  // One tail: shared white noise, each band under its own decay, filtered
  // by h_b and summed (all decays equal: the noise under that decay).
  std::vector<double> MakeTail(std::mt19937_64& rng, int64_t length, double density) const {
    std::normal_distribution<double> normal;
    std::vector<double> noise(static_cast<size_t>(length));
    for (double& v : noise) v = normal(rng) * std::sqrt(density);
    std::vector<double> tail(static_cast<size_t>(length), 0.0);
    std::vector<double> band(static_cast<size_t>(length));
    const int half = kernel_.half();
    for (size_t b = 0; b < t60_.size(); ++b) {
      if (!(t60_[b] > 0.0)) continue;
      // The band's envelope, faded in from t0.
      for (int64_t j = 0; j < length; ++j) {
        const double t = static_cast<double>(tail_begin_ + j) / fs_;
        const double decay = std::exp(-3.0 * std::numbers::ln10 * t / t60_[b]);
        const double x = std::clamp((t - tail_start_) / kTailFade, 0.0, 1.0);
        const double fade = 0.5 - 0.5 * std::cos(std::numbers::pi * x);
        band[static_cast<size_t>(j)] = noise[static_cast<size_t>(j)] * decay * fade;
      }
      // Through h_b (zero-phase, integer taps).
      for (int o = -half; o <= half; ++o) {
        const double tap = kernel_.Tap(b, o);
        const int64_t lo = std::max<int64_t>(0, o);
        const int64_t hi = std::min<int64_t>(length, length + o);
        for (int64_t j = lo; j < hi; ++j) {
          tail[static_cast<size_t>(j)] += tap * band[static_cast<size_t>(j - o)];
        }
      }
    }
    return tail;
  }

  // The power at its loudest of source s's sound before SourceScale (see
  // AudioSummary::noise_floor_energy).
  double UnitSoundPower(size_t s) const {
    switch (scenario_.sources[s].sound.kind) {
      case SoundSpec::Kind::kClap: {
        // The envelope peaks within the attack (after it, it only decays).
        const double duration = scenario_.sources[s].sound.duration;
        const double attack = std::min(kClapAttack, 0.25 * duration);
        double peak = 0.0;
        for (int i = 0; i <= 1000; ++i)
          peak = std::max(peak, ClapEnvelope(attack * i / 1000.0, duration));
        return peak * peak;
      }
      case SoundSpec::Kind::kTone:
        return 0.5;
      case SoundSpec::Kind::kFile: {
        double sum = 0.0;
        for (float v : sounds_[s]) sum += static_cast<double>(v) * v;
        return sounds_[s].empty() ? 0.0 : sum / static_cast<double>(sounds_[s].size());
      }
    }
    return 1.0;
  }

  // The amplitude factor of a source's emission.
  static double SourceScale(const SourceSpec& source) {
    return source.sound.level * std::sqrt(source.power);
  }

  // The emitted segment of source s in frame k, on samples [n0, n1).
  std::vector<double> Emit(size_t s, int64_t k, int64_t n0, int64_t n1) const {
    const SourceSpec& source = scenario_.sources[s];
    std::vector<double> segment(static_cast<size_t>(n1 - n0), 0.0);
    const double t_k = FrameTime(k);
    const double burst = BurstStart(s, k);
    const double scale = SourceScale(source);
    switch (source.sound.kind) {
      case SoundSpec::Kind::kClap:
        EmitClap(s, k, burst, n0, scale, segment);
        break;
      case SoundSpec::Kind::kTone:
        for (size_t j = 0; j < segment.size(); ++j) {
          const double t = static_cast<double>(n0 + static_cast<int64_t>(j)) / fs_ - burst;
          if (t < 0.0 || t >= source.sound.duration) continue;
          const double hann =
              0.5 - 0.5 * std::cos(2.0 * std::numbers::pi * t / source.sound.duration);
          segment[j] = scale * hann * std::sin(2.0 * std::numbers::pi * source.frequency * t);
        }
        break;
      case SoundSpec::Kind::kFile: {
        // The index counts from the start of the active span holding t_k.
        const std::vector<float>& wav = sounds_[s];
        double span_begin = 0.0;
        for (const auto& [begin, end] : ActiveIntervals(source.schedule, scenario_.duration)) {
          if (begin <= t_k + 1e-12) span_begin = begin;
        }
        const int64_t first = SampleAt(span_begin, fs_);
        const int64_t size = static_cast<int64_t>(wav.size());
        for (size_t j = 0; j < segment.size(); ++j) {
          const int64_t index = (n0 + static_cast<int64_t>(j) - first) % size;
          segment[j] = scale * wav[static_cast<size_t>(index < 0 ? index + size : index)];
        }
        break;
      }
    }
    return segment;
  }

  // Band-limited noise under the clap envelope.
  void EmitClap(size_t s, int64_t k, double t_k, int64_t n0, double scale,
                std::vector<double>& segment) const {
    const double duration = scenario_.sources[s].sound.duration;
    const int size = NextPowerOfTwo(std::max(64, static_cast<int>(segment.size())));
    std::mt19937_64 rng = StreamRng(seed_, kEmissionTag, s, static_cast<uint64_t>(k));
    std::normal_distribution<double> normal;
    std::vector<double> noise(static_cast<size_t>(size));
    for (double& v : noise) v = normal(rng);
    // The FFT mask keeps 2 kHz .. min(8 kHz, 0.45 fs); then unit RMS.
    const RealFft fft(size);
    std::vector<std::complex<double>> spectrum(static_cast<size_t>(fft.bins()));
    fft.Forward(noise, spectrum);
    const double high = std::min(kClapHighHz, kClapHighFraction * fs_);
    for (int i = 0; i < fft.bins(); ++i) {
      const double f = fs_ * i / size;
      if (f < kClapLowHz || f > high) spectrum[static_cast<size_t>(i)] = 0.0;
    }
    fft.Inverse(spectrum, noise);
    double power = 0.0;
    for (double v : noise) power += v * v;
    const double rms = std::sqrt(power / size);
    if (!(rms > 0.0)) return;
    for (size_t j = 0; j < segment.size(); ++j) {
      const double t = static_cast<double>(n0 + static_cast<int64_t>(j)) / fs_ - t_k;
      if (t < 0.0 || t >= duration) continue;
      segment[j] = scale * noise[j] / rms * ClapEnvelope(t, duration);
    }
  }

  // A clap's envelope t s after its start: sin^2 attack, exponential decay
  // by 60 dB over the duration.
  static double ClapEnvelope(double t, double duration) {
    const double attack = std::min(kClapAttack, 0.25 * duration);
    const double decay_time = duration / (kClapDecayDb / (20.0 * std::log10(std::numbers::e)));
    const double rise =
        t < attack ? std::pow(std::sin(0.5 * std::numbers::pi * t / attack), 2) : 1.0;
    return rise * std::exp(-t / decay_time);
  }

  // The band gains of a path of the given surfaces and length.
  std::array<double, 7> PathGains(const SpecularPath& path) const {
    std::array<double, 7> gains;
    const double spreading = 1.0 / (std::sqrt(4.0 * std::numbers::pi) * path.length);
    for (size_t b = 0; b < gains.size(); ++b) {
      double reflected = 1.0;
      for (int surface : path.surfaces)
        reflected *= 1.0 - absorption_[static_cast<size_t>(surface)][b];
      gains[b] = spreading * std::sqrt(reflected) * std::exp(-0.5 * air_[b] * path.length);
    }
    return gains;
  }

  // One frame: every active source's segment through every microphone's
  // response (paths and tail), summed in the frequency domain.
  FrameAudio RenderFrame(int64_t k) const {
    FrameAudio frame;
    const int64_t n0 = FrameStart(k);
    const int64_t n1 = FrameStart(k + 1);
    frame.start = n0 - lead_;
    if (n1 <= n0) return frame;
    const std::vector<SourceResponse> responses = Responses(k, n0, n1, frame.paths);
    if (!responses.empty()) Convolve(responses, static_cast<size_t>(n1 - n0), frame);
    return frame;
  }

  // The responses that two or more active frames share (a still source
  // heard by a still array: every frame of the stationary benchmarks),
  // computed once, in parallel; the most used first, within
  // kSharedResponseBudget (a response's size taken as its tail's end, or 1 s
  // without a tail: the paths' part of it is a few thousand samples).
  // visit(world_T_array, s, p_source) for every active source of every frame.
  template <typename Visit>
  void ForEachActiveSource(const Visit& visit) const {
    for (int64_t k = 0; k < frame_count_; ++k) {
      const double t_k = FrameTime(k);
      const Pose world_T_array = PoseAt(scenario_.array, t_k);
      for (size_t s = 0; s < scenario_.sources.size(); ++s) {
        if (!IsActive(scenario_.sources[s].schedule, t_k)) continue;
        visit(world_T_array, s, PositionAt(scenario_.sources[s].trajectory, t_k));
      }
    }
  }

  // The keys counted at least twice, the most counted first.
  template <typename Key>
  static std::vector<Key> SharedKeys(const std::map<Key, int>& uses) {
    std::vector<std::pair<int, Key>> by_use;
    for (const auto& [key, count] : uses) {
      if (count >= 2) by_use.emplace_back(count, key);
    }
    std::stable_sort(by_use.begin(), by_use.end(),
                     [](const auto& a, const auto& b) { return a.first > b.first; });
    std::vector<Key> keys;
    for (const auto& [count, key] : by_use) keys.push_back(key);
    return keys;
  }

  void FindSharedResponses() {
    std::map<ResponseKey, int> uses;
    ForEachActiveSource([&](const Pose& world_T_array, size_t s, const Eigen::Vector3d& p_source) {
      for (size_t m = 0; m < microphones_.size(); ++m) {
        ++uses[MakeResponseKey(s, m, p_source, world_T_array.PointToWorld(microphones_[m]))];
      }
    });
    std::vector<std::map<ResponseKey, SharedResponse>::iterator> to_find;
    int64_t budget = kSharedResponseBudget;
    for (const ResponseKey& key : SharedKeys(uses)) {
      const size_t s = std::get<0>(key);
      const int64_t size =
          lead_ + (tails_.empty() ? SampleAt(1.0, fs_)
                                  : tail_begin_ + static_cast<int64_t>(tails_[s][0].size()));
      if (size > budget) break;
      budget -= size;
      to_find.push_back(shared_.emplace(key, SharedResponse{}).first);
    }
    tbb::parallel_for(size_t{0}, to_find.size(), [&](size_t i) {
      const auto& [s, m, a, b] = to_find[i]->first;
      const std::vector<SpecularPath> found =
          solver_.FindPaths(Eigen::Vector3d(a[0], a[1], a[2]), Eigen::Vector3d(b[0], b[1], b[2]),
                            scenario_.max_order);
      to_find[i]->second = {Response(s, m, found), static_cast<int64_t>(found.size())};
    });
  }

  // The image trees of the positions that two or more of the paths' searches
  // left to the frames share (the responses not shared, and ArrivalMask's):
  // a still microphone or array centre heard from a moving source, or a
  // still source heard by moving microphones. The most used first, at most
  // kMaxTrees, built in parallel.
  void BuildTrees() {
    std::map<TreeKey, int> uses;
    ForEachActiveSource([&](const Pose& world_T_array, size_t s, const Eigen::Vector3d& p_source) {
      ++uses[MakeTreeKey(p_source)];  // ArrivalMask's search
      ++uses[MakeTreeKey(world_T_array.position)];
      for (size_t m = 0; m < microphones_.size(); ++m) {
        const Eigen::Vector3d p_mic = world_T_array.PointToWorld(microphones_[m]);
        if (shared_.count(MakeResponseKey(s, m, p_source, p_mic)) > 0) continue;
        ++uses[MakeTreeKey(p_source)];
        ++uses[MakeTreeKey(p_mic)];
      }
    });
    std::vector<TreeKey> keys = SharedKeys(uses);
    if (keys.size() > kMaxTrees) keys.resize(kMaxTrees);
    std::vector<std::map<TreeKey, ImageTree>::iterator> to_build;
    for (const TreeKey& key : keys) to_build.push_back(trees_.emplace(key, ImageTree{}).first);
    tbb::parallel_for(size_t{0}, to_build.size(), [&](size_t i) {
      const TreeKey& p = to_build[i]->first;
      to_build[i]->second =
          solver_.BuildImageTree(Eigen::Vector3d(p[0], p[1], p[2]), scenario_.max_order);
    });
  }

  // The paths from a source to a receiver, through the receiver's tree (a
  // path is the same both ways), else the source's, else a fresh search:
  // the same paths to the last bit either way (ImageSourceSolver).
  std::vector<SpecularPath> PathsBetween(const Eigen::Vector3d& p_source,
                                         const Eigen::Vector3d& p_receiver) const {
    if (const auto tree = trees_.find(MakeTreeKey(p_receiver)); tree != trees_.end()) {
      return solver_.FindPathsToTreeSource(p_source, tree->second);
    }
    if (const auto tree = trees_.find(MakeTreeKey(p_source)); tree != trees_.end()) {
      return solver_.FindPaths(tree->second, p_receiver);
    }
    return solver_.FindPaths(p_source, p_receiver, scenario_.max_order);
  }

  // Every active source's segment and its response at each microphone
  // (index lead_ = lag 0), at the positions of frame time t_k.
  std::vector<SourceResponse> Responses(int64_t k, int64_t n0, int64_t n1, int64_t& paths) const {
    const double t_k = FrameTime(k);
    const Pose world_T_array = PoseAt(scenario_.array, t_k);
    std::vector<SourceResponse> responses;
    for (size_t s = 0; s < scenario_.sources.size(); ++s) {
      const SourceSpec& source = scenario_.sources[s];
      if (!IsActive(source.schedule, t_k)) continue;
      SourceResponse& response = responses.emplace_back();
      response.segment = Emit(s, k, n0, n1);
      const Eigen::Vector3d p_source = PositionAt(source.trajectory, t_k);
      for (size_t m = 0; m < microphones_.size(); ++m) {
        const Eigen::Vector3d p_mic = world_T_array.PointToWorld(microphones_[m]);
        const auto shared = shared_.find(MakeResponseKey(s, m, p_source, p_mic));
        if (shared != shared_.end()) {
          paths += shared->second.paths;
          response.irs.push_back(shared->second.ir);
          continue;
        }
        const std::vector<SpecularPath> found = PathsBetween(p_source, p_mic);
        paths += static_cast<int64_t>(found.size());
        response.irs.push_back(Response(s, m, found));
      }
    }
    return responses;
  }

  // The segments convolved with their responses by FFT, the sources summed
  // per microphone, into frame.channels.
  void Convolve(const std::vector<SourceResponse>& responses, size_t segment_length,
                FrameAudio& frame) const {
    size_t longest = 0;
    for (const SourceResponse& response : responses) {
      for (const std::vector<double>& ir : response.irs) longest = std::max(longest, ir.size());
    }
    const size_t mics = microphones_.size();
    const int size = NextPowerOfTwo(static_cast<int>(segment_length + longest));
    const RealFft fft(size);
    const size_t bins = static_cast<size_t>(fft.bins());
    std::vector<std::vector<std::complex<double>>> sums(mics,
                                                        std::vector<std::complex<double>>(bins));
    std::vector<double> time(static_cast<size_t>(size));
    std::vector<std::complex<double>> segment_spectrum(bins), ir_spectrum(bins);
    auto forward = [&](const std::vector<double>& x, std::vector<std::complex<double>>& out) {
      std::fill(time.begin(), time.end(), 0.0);
      std::copy(x.begin(), x.end(), time.begin());
      fft.Forward(time, out);
    };
    for (const SourceResponse& response : responses) {
      forward(response.segment, segment_spectrum);
      for (size_t m = 0; m < mics; ++m) {
        forward(response.irs[m], ir_spectrum);
        for (size_t i = 0; i < bins; ++i) sums[m][i] += segment_spectrum[i] * ir_spectrum[i];
      }
    }
    const size_t length = segment_length + longest - 1;
    for (size_t m = 0; m < mics; ++m) {
      fft.Inverse(sums[m], time);
      frame.channels.emplace_back(time.begin(), time.begin() + static_cast<int64_t>(length));
    }
  }

  // A microphone's response to source s: every path's kernel, then the tail.
  // The room's alone: the emitted segment carries the source's SourceScale.
  std::vector<double> Response(size_t s, size_t m, const std::vector<SpecularPath>& paths) const {
    double longest = 0.0;
    for (const SpecularPath& path : paths) longest = std::max(longest, path.length);
    size_t size = static_cast<size_t>(lead_ + std::ceil(longest / c_ * fs_) + kernel_.half() + 2);
    if (!tails_.empty())
      size = std::max(size, static_cast<size_t>(lead_ + tail_begin_) + tails_[s][0].size());
    std::vector<double> ir(size, 0.0);
    for (const SpecularPath& path : paths) {
      kernel_.Add(PathGains(path), static_cast<double>(lead_) + path.length / c_ * fs_, ir);
    }
    if (!tails_.empty()) {
      const std::vector<double>& tail = tails_[s][m];
      const size_t offset = static_cast<size_t>(lead_ + tail_begin_);
      for (size_t j = 0; j < tail.size(); ++j) ir[offset + j] += tail[j];
    }
    return ir;
  }

  void OverlapAdd(const FrameAudio& frame, std::vector<std::vector<double>>& sound) const {
    for (size_t m = 0; m < frame.channels.size(); ++m) {
      const std::vector<double>& part = frame.channels[m];
      for (size_t j = 0; j < part.size(); ++j) {
        const int64_t n = frame.start + static_cast<int64_t>(j);
        if (n >= 0 && n < samples_) sound[m][static_cast<size_t>(n)] += part[j];
      }
    }
  }

  // The samples where sound arrives (see the SNR definition above).
  std::vector<char> ArrivalMask() const {
    std::vector<char> mask(static_cast<size_t>(samples_), 0);
    for (int64_t k = 0; k < frame_count_; ++k) {
      const double t_k = FrameTime(k);
      const Eigen::Vector3d p_array = PoseAt(scenario_.array, t_k).position;
      for (size_t s = 0; s < scenario_.sources.size(); ++s) {
        const SourceSpec& source = scenario_.sources[s];
        if (!IsActive(source.schedule, t_k)) continue;
        const Eigen::Vector3d p_source = PositionAt(source.trajectory, t_k);
        double shortest = (p_source - p_array).norm();
        const std::vector<SpecularPath> paths = PathsBetween(p_source, p_array);
        if (!paths.empty()) {
          shortest = std::min_element(paths.begin(), paths.end(), [](const auto& a, const auto& b) {
                       return a.length < b.length;
                     })->length;
        }
        const double tau = shortest / c_;
        const bool file = source.sound.kind == SoundSpec::Kind::kFile;
        const double begin = file ? t_k : BurstStart(s, k);
        const double end = file ? FrameTime(k + 1) + tau : begin + tau + source.sound.duration;
        const int64_t lo = std::min(samples_, SampleAt(begin + tau, fs_));
        const int64_t hi = std::min(samples_, SampleAt(end, fs_));
        std::fill(mask.begin() + lo, mask.begin() + std::max(lo, hi), 1);
      }
    }
    return mask;
  }

  // Sensor noise at the SNR, the peak at -6 dBFS, the summary.
  AudioRecording Finish(std::vector<std::vector<double>> sound, int64_t paths) const {
    AudioRecording recording;
    AudioSummary& summary = recording.summary;
    // The signal power where sound arrives.
    const std::vector<char> mask = ArrivalMask();
    double energy = 0.0;
    int64_t count = 0;
    for (const std::vector<double>& channel : sound) {
      for (size_t n = 0; n < channel.size(); ++n) {
        if (!mask[n]) continue;
        energy += channel[n] * channel[n];
        ++count;
      }
    }
    summary.signal_power = count > 0 ? energy / static_cast<double>(count) : 0.0;
    const double noise_std = std::sqrt(summary.signal_power / std::pow(10.0, spec_.snr_db / 10.0));
    // Sensor noise, one stream per frame, channel by channel.
    if (noise_std > 0.0) {
      for (int64_t k = 0; k < frame_count_; ++k) {
        std::mt19937_64 rng = StreamRng(seed_, kNoiseTag, 0, static_cast<uint64_t>(k));
        std::normal_distribution<double> normal(0.0, noise_std);
        for (std::vector<double>& channel : sound) {
          for (int64_t n = FrameStart(k); n < FrameStart(k + 1); ++n) {
            channel[static_cast<size_t>(n)] += normal(rng);
          }
        }
      }
    }
    // One gain for the whole recording.
    double peak = 0.0;
    for (const std::vector<double>& channel : sound) {
      for (double v : channel) peak = std::max(peak, std::abs(v));
    }
    RASSL_CHECK_MSG(std::isfinite(peak), "recording peak " << peak);
    summary.gain = peak > 0.0 ? kPeak / peak : 1.0;
    recording.audio.sample_rate = fs_;
    for (const std::vector<double>& channel : sound) {
      std::vector<float>& out = recording.audio.channels.emplace_back(channel.size());
      for (size_t n = 0; n < channel.size(); ++n)
        out[n] = static_cast<float>(channel[n] * summary.gain);
    }
    recording.array.sample_rate = fs_;
    recording.array.positions_array = microphones_;
    summary.samples = samples_;
    summary.paths = paths;
    summary.noise_std = noise_std * summary.gain;
    for (size_t s = 0; s < scenario_.sources.size(); ++s) {
      const double scale = SourceScale(scenario_.sources[s]);
      const double loudest = scale * scale * UnitSoundPower(s);
      // No noise: every arrival is above the floor; a silent source (level 0
      // or a WAV of zeros): none is.
      double floor = 0.0;
      if (noise_std > 0.0) {
        floor = loudest > 0.0 ? noise_std * noise_std / loudest
                              : std::numeric_limits<double>::infinity();
      }
      summary.noise_floor_energy.push_back(floor);
    }
    if (!tails_.empty()) {
      summary.reverberation_times = t60_;
      summary.reverberation_time = t60_[3];
      summary.tail_start = tail_start_;
    }
    return recording;
  }

  uint64_t seed_;
  const Scenario& scenario_;
  const AudioSpec& spec_;
  const ImageSourceSolver& solver_;
  double fs_;
  double c_;
  PathKernel kernel_;
  int64_t frame_count_ = 0;
  int64_t samples_ = 0;
  int64_t lead_ = 0;  // samples of the response before lag 0 (the kernel's half)
  std::vector<Eigen::Vector3d> microphones_;
  std::vector<std::array<double, 7>> absorption_;  // per mesh surface
  std::array<double, 7> air_{};                    // energy attenuation per band, 1/m
  std::vector<std::vector<float>> sounds_;         // per source, file sounds
  std::map<ResponseKey, SharedResponse> shared_;   // FindSharedResponses
  std::map<TreeKey, ImageTree> trees_;             // BuildTrees
  std::array<double, 7> t60_{};
  double tail_start_ = 0.0;
  int64_t tail_begin_ = 0;
  std::vector<std::vector<std::vector<double>>> tails_;  // [source][microphone]
};

}  // namespace

AudioRecording RenderAudio(const Scenario& scenario, const ImageSourceSolver& solver,
                           uint64_t seed) {
  RASSL_CHECK_MSG(scenario.audio.has_value(), "scenario " << scenario.file << " has no [audio]");
  const AudioSpec& audio = *scenario.audio;
  RASSL_CHECK_MSG(audio.sample_rate >= 8000.0 && audio.sample_rate <= 192000.0,
                  "sample rate " << audio.sample_rate);
  RASSL_CHECK_MSG(std::isfinite(audio.snr_db), "snr_db " << audio.snr_db);
  RASSL_CHECK_MSG(audio.microphones.empty() || audio.microphones.size() >= 2,
                  audio.microphones.size() << " microphones");
  const auto start = std::chrono::steady_clock::now();
  Renderer renderer(scenario, solver, seed);
  AudioRecording recording = renderer.Render();
  recording.summary.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return recording;
}

}  // namespace rassl::sim
