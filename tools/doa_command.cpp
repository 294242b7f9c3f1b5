// `rassl doa RECORDING.wav --array ARRAY.json --out OBS.jsonl [--poses POSES]`
// plus an option for every direction-finder parameter: finds the directions
// of arrival in each frame of a multichannel recording (core/doa/doa.h) and
// writes them as rassl.observation/1, so `rassl localize` runs on them as on
// any front end's output. Without --poses the array sits at the map origin
// with the identity orientation in every frame. Frame times: --frame-rate
// if given; otherwise, when --poses holds evenly spaced times from 0 (the
// frames of truth.jsonl or observations.jsonl), their rate, so the frames
// line up with the file's (a newcomer's trap: the default of 10 per second
// against the shipped scenarios' 4 scored 3.5 m instead of 0.28 m, issue 10);
// otherwise 10 per second.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/doa/doa.h"
#include "core/doa/doa_observations.h"
#include "core/error.h"
#include "core/formats/atomic_file.h"
#include "core/formats/microphone_array.h"
#include "core/formats/observation_io.h"
#include "core/formats/pose_track.h"
#include "core/formats/wav_io.h"
#include "tools/command.h"
#include "tools/option_checks.h"
#include "tools/pose_coverage.h"

namespace rassl::tools {
namespace {

struct DoaArgs {
  std::string mode = "hops";
  double hop_ms = 4.0;
  std::string weighting = "phat";
  std::string peak_removal = "subtract";
  std::filesystem::path recording;
  std::filesystem::path array;
  std::filesystem::path out;
  std::optional<std::filesystem::path> poses;
  bool frame_rate_given = false;
  DoaOptions options;
};

// The rate of a pose track whose times are k / rate for k = 0, 1, ...
// (within kSpacingTolerance of a step), if it has at least two such times.
std::optional<double> FrameRateOf(const PoseTrack& track) {
  constexpr double kSpacingTolerance = 1e-6;  // of the step; the files hold times to ~1e-15
  const std::vector<TimedPose>& poses = track.poses();
  if (poses.size() < 2 || poses.front().time != 0.0) return std::nullopt;
  const double step = poses[1].time - poses[0].time;
  if (!(step > 0.0)) return std::nullopt;
  for (size_t k = 1; k < poses.size(); ++k) {
    if (std::abs(poses[k].time - k * step) > kSpacingTolerance * step) return std::nullopt;
  }
  const double rate = 1.0 / step;
  if (!(rate <= kMaxDoaFrameRate)) return std::nullopt;
  return rate;
}

int RunDoa(const DoaArgs& a) {
  // Check the output and read and check every input before any work.
  std::vector<std::filesystem::path> inputs = {a.recording, a.array};
  const bool poses_from_stdin = a.poses && IsStandardStream(*a.poses);
  if (a.poses && !poses_from_stdin) inputs.push_back(*a.poses);
  CheckOutputFile(a.out, inputs);
  const MicrophoneArray array = ReadMicrophoneArray(a.array);
  const AudioBuffer recording = ReadWav(a.recording);
  CheckRecordingFitsArray(recording, a.recording.string(), array, a.array.string());
  std::optional<PoseTrack> poses;
  if (a.poses)
    poses = poses_from_stdin ? ParsePoseTrack(std::cin, "stdin") : ReadPoseTrack(*a.poses);
  DoaOptions options = a.options;
  if (poses && !a.frame_rate_given) {
    if (const std::optional<double> rate = FrameRateOf(*poses)) options.frame_rate = *rate;
  }
  const double frame_count = std::ceil(recording.Duration() * options.frame_rate);
  if (frame_count > static_cast<double>(kMaxDoaFrames)) {
    throw Error(a.recording.string(), 0,
                fmt::format("{:.1f} s at --frame-rate {:g} is {:.0f} frames, more than the {} "
                            "frames one run may have",
                            recording.Duration(), options.frame_rate, frame_count, kMaxDoaFrames));
  }

  // Directions per frame, then observations with the array's pose.
  const DirectionFinder finder(array, options);
  DoaSummary summary;
  const std::vector<DoaFrame> frames = finder.Run(recording, &summary);
  const std::vector<Observation> observations =
      ToObservations(frames, [&](double time) { return poses ? poses->At(time) : Pose{}; });
  if (poses) {
    PoseCoverage coverage(*poses, options.frame_rate);
    for (const DoaFrame& f : frames) coverage.Count(f.time);
    coverage.Note("doa", poses_from_stdin ? "standard input" : a.poses->string());
  }

  // To standard output ("-") each line is flushed as it is written, and the
  // summary goes to standard error.
  const bool stream_out = IsStandardStream(a.out);
  WriteLineOutput(a.out, [&](std::ostream& out) {
    for (const Observation& o : observations) {
      WriteObservationLine(out, o);
      if (stream_out) out.flush();
    }
  });
  fmt::print(
      stream_out ? stderr : stdout,
      "doa: {} frames ({} silent, {} of continuous sound), {} directions, {:.1f} s of audio in "
      "{:.3f} s ({:.0f}x real time), wrote {}\n",
      summary.frames, summary.silent_frames, summary.continuous_frames, summary.directions,
      recording.Duration(), summary.seconds,
      summary.seconds > 0 ? recording.Duration() / summary.seconds : 0.0,
      stream_out ? std::string("standard output") : a.out.string());
  // Most frames silent in a recording with sound: the floor may sit in a
  // reverberation that never falls away (core/doa/doa.cpp, "Activity").
  if (summary.frames > 0 && 2 * summary.silent_frames > summary.frames &&
      options.activity_rise_db == 0.0) {
    fmt::print(stderr,
               "doa: {} of {} frames are silent, less than {:g} dB above the recording's "
               "quietest tenth (silence, or a room whose reverberation never falls away); "
               "--activity-rise-db 2.5 also hears frames whose sound rises within them\n",
               summary.silent_frames, summary.frames, options.activity_db);
  }
  return 0;
}

void AddFinderOptions(CLI::App* app, DoaOptions& o) {
  app->add_option("--frame-rate", o.frame_rate,
                  "frames per second; frame k starts at k / rate, in (0, 1000]; default: the "
                  "rate of --poses' times when they are k / rate (truth.jsonl, "
                  "observations.jsonl), else 10")
      ->capture_default_str()
      ->check(FiniteIn(0.0, kMaxDoaFrameRate, true, "--frame-rate", "a rate in (0, 1000] Hz"));
  app->add_option("--window", o.window,
                  "with --mode window: audio analysed from each frame's start, s, in (0, 10]")
      ->capture_default_str()
      ->check(FiniteIn(0.0, kMaxDoaWindow, true, "--window", "a duration in (0, 10] s"));
  app->add_option("--fft-size", o.fft_size, "STFT length, samples (a power of two, 64 .. 65536)")
      ->capture_default_str()
      ->check(CLI::Range(kMinDoaFftSize, kMaxDoaFftSize));
  app->add_option("--max-directions", o.max_directions, "directions per frame at most, 1 .. 64")
      ->capture_default_str()
      ->check(CLI::Range(1, kMaxDoaDirections));
  app->add_option("--min-frequency", o.min_frequency, "lowest frequency used, Hz, in [0, 384000]")
      ->capture_default_str()
      ->check(FiniteIn(0.0, kMaxDoaFrequency, false, "--min-frequency",
                       "a frequency in [0, 384000] Hz"));
  app->add_option("--max-frequency", o.max_frequency,
                  "highest frequency used, Hz, in [0, 384000] (0: the Nyquist frequency)")
      ->capture_default_str()
      ->check(FiniteIn(0.0, kMaxDoaFrequency, false, "--max-frequency",
                       "a frequency in [0, 384000] Hz"));
  app->add_option("--activity-db", o.activity_db,
                  "a frame is silent below the recording's noise floor plus this, dB, in "
                  "[-200, 200]")
      ->capture_default_str()
      ->check(FiniteIn(-kMaxDoaActivityDb, kMaxDoaActivityDb, false, "--activity-db",
                       "a level in [-200, 200] dB"));
  app->add_option("--activity-rise-db", o.activity_rise_db,
                  "a frame under --activity-db's threshold is still heard if its sound rises "
                  "by this (its loudest block over the quietest before it), dB, in [0, 200] (0: "
                  "off); for a room whose reverberation never falls away, try 2.5")
      ->capture_default_str()
      ->check(
          FiniteIn(0.0, kMaxDoaActivityDb, false, "--activity-rise-db", "a rise in [0, 200] dB"));
  app->add_option("--min-peak-ratio", o.min_peak_ratio,
                  "with --mode window: a further direction needs this share of the first one's "
                  "steered power, (0, 1] (hops use 0.1)")
      ->capture_default_str()
      ->check(FiniteIn(0.0, 1.0, true, "--min-peak-ratio", "a share in (0, 1]"));
  app->add_option("--min-separation-deg", o.min_separation_deg,
                  "directions closer than this to an earlier one are not reported, degrees")
      ->capture_default_str()
      ->check(FiniteIn(0.0, 180.0, false, "--min-separation-deg", "an angle in [0, 180]"));
  app->add_option("--speed-of-sound", o.speed_of_sound, "m/s, in [100, 5000]")
      ->capture_default_str()
      ->check(FiniteIn(kMinDoaSpeedOfSound, kMaxDoaSpeedOfSound, false, "--speed-of-sound",
                       "a speed in [100, 5000] m/s"));
}

void AddModeOptions(CLI::App* app, DoaArgs& a) {
  app->add_option("--mode", a.mode,
                  "\"hops\": an SRP per hop over each frame's period, the hops' peaks clustered "
                  "into directions with arrival times (delay) and spreads (direction_std_deg), "
                  "and frames of continuous sound (speech, music) searched as one whitened "
                  "window over their period, with delays from the beams' cross-correlation; "
                  "\"window\": one SRP over each frame's --window")
      ->capture_default_str()
      ->check(CLI::IsMember({"hops", "window"}));
  app->add_option("--hop-ms", a.hop_ms,
                  "with --mode hops: ms between hops (each analyses two), in [2, 64]")
      ->capture_default_str()
      ->check(
          FiniteIn(1e3 * kMinDoaHop, 1e3 * kMaxDoaHop, false, "--hop-ms", "a hop in [2, 64] ms"));
}

void AddWeightingOption(CLI::App* app, std::string& weighting) {
  app->add_option("--weighting", weighting,
                  "cross-spectrum weighting: \"phat\" (each pair by its magnitude, GCC-PHAT) or "
                  "\"whitened\" (all pairs by the microphones' mean spectrum, which keeps "
                  "reflections at their power ratio); with --mode window (hops are whitened)")
      ->capture_default_str()
      ->check(CLI::IsMember({"phat", "whitened"}));
}

void AddPeakRemovalOption(CLI::App* app, std::string& removal) {
  app->add_option("--peak-removal", removal,
                  "how a found direction is taken out before the next search: \"subtract\" (a "
                  "source's correlation kernel, side lobes included) or \"zero\" (each pair "
                  "zeroed around the direction's delay, as ODAS does)")
      ->capture_default_str()
      ->check(CLI::IsMember({"subtract", "zero"}));
}

}  // namespace

Command AddDoaCommand(CLI::App& parent) {
  auto args = std::make_shared<DoaArgs>();
  DoaArgs& a = *args;
  CLI::App* app = parent.add_subcommand(
      "doa",
      "Find the directions of arrival in a multichannel recording (SRP-PHAT, coarse-to-fine "
      "sphere search, iterative peaks) and write them as rassl.observation/1 for localize");
  app->add_option("recording", a.recording, "the recording: a WAV file, one channel per microphone")
      ->required();
  app->add_option("--array", a.array,
                  "the array file (rassl.array/1): microphone positions and sample rate")
      ->required();
  app->add_option("--out", a.out,
                  "observations to write, rassl.observation/1 JSON lines; - writes standard "
                  "output")
      ->check(kNonEmpty)
      ->required();
  app->add_option("--poses", a.poses,
                  "the array's pose over time: JSON lines with `time` and `array` (truth.jsonl "
                  "or observations.jsonl serve; - reads standard input); default: at the origin");
  AddFinderOptions(app, a.options);
  AddModeOptions(app, a);
  AddWeightingOption(app, a.weighting);
  AddPeakRemovalOption(app, a.peak_removal);
  app->callback([args, app]() {
    args->frame_rate_given = app->count("--frame-rate") > 0;
    args->options.mode = args->mode == "window" ? DoaMode::kWindow : DoaMode::kHops;
    args->options.hop = 1e-3 * args->hop_ms;
    args->options.peak_removal =
        args->peak_removal == "zero" ? DoaPeakRemoval::kZero : DoaPeakRemoval::kSubtract;
    args->options.weighting =
        args->weighting == "whitened" ? DoaWeighting::kWhitened : DoaWeighting::kPhat;
    if (!args->options.IsValid()) {
      throw CLI::ValidationError("doa",
                                 "the direction-finder options do not fit together "
                                 "(--fft-size a power of two; --max-frequency above "
                                 "--min-frequency)");
    }
  });
  return Command{app, [args]() { return RunDoa(*args); }};
}

}  // namespace rassl::tools
