// `rassl doa`: the chain simulate (recording.wav, array.json) -> doa ->
// localize runs end to end, and every bad recording or array file is refused
// with status 1, a message naming the file, and no output written.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "cli_test_support.h"
#include "core/audio.h"
#include "core/formats/microphone_array.h"
#include "core/formats/wav_io.h"

namespace rassl {
namespace {

using testing::MakeTempDir;
using testing::ReadAll;
using testing::RunRassl;

std::string Quote(const std::filesystem::path& path) { return fmt::format("'{}'", path.string()); }

// A recording of white-ish noise with `channels` channels at `rate`.
AudioBuffer NoiseRecording(int channels, double rate, int64_t samples) {
  AudioBuffer audio;
  audio.sample_rate = rate;
  audio.channels.assign(channels, std::vector<float>(static_cast<size_t>(samples)));
  uint32_t state = 12345;
  for (auto& channel : audio.channels) {
    for (float& x : channel) {
      state = state * 1664525u + 1013904223u;
      x = static_cast<float>(state >> 8) / static_cast<float>(1u << 24) - 0.5f;
    }
  }
  return audio;
}

class DoaCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = MakeTempDir("doa");
    array_ = dir_ / "array.json";
    std::ofstream(array_) << R"({"schema": "rassl.array/1", "sample_rate": 16000,
      "microphones": [[-0.1,-0.1,-0.1],[0.1,-0.1,-0.1],[-0.1,0.1,-0.1],[0.1,0.1,-0.1],
                      [-0.1,-0.1,0.1],[0.1,-0.1,0.1],[-0.1,0.1,0.1],[0.1,0.1,0.1]]})";
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  // Runs doa on `recording` and expects a refusal naming `named`.
  void ExpectRefused(const std::filesystem::path& recording, const std::string& named,
                     const std::string& what) {
    const auto out = dir_ / "obs.jsonl";
    const auto result = RunRassl(
        fmt::format("doa {} --array {} --out {}", Quote(recording), Quote(array_), Quote(out)),
        dir_);
    EXPECT_EQ(result.status, 1) << what << ": " << result.err;
    EXPECT_NE(result.err.find("rassl: error: "), std::string::npos) << what << ": " << result.err;
    EXPECT_NE(result.err.find(named), std::string::npos) << what << ": " << result.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << what;
  }

  std::filesystem::path dir_;
  std::filesystem::path array_;
};

TEST_F(DoaCommand, SimulateThenDoaThenLocalize) {
  // simulate writes the recording and the array file when the scenario has [audio].
  const std::string tiny = std::string(RASSL_SOURCE_DIR) + "/scenes/classroom/tiny.toml";
  const auto sim = dir_ / "sim";
  auto result = RunRassl(fmt::format("simulate '{}' --out {}", tiny, Quote(sim)), dir_);
  ASSERT_EQ(result.status, 0) << result.err;
  ASSERT_TRUE(std::filesystem::exists(sim / "recording.wav"));
  ASSERT_TRUE(std::filesystem::exists(sim / "array.json"));
  const AudioBuffer recording = ReadWav(sim / "recording.wav");
  const MicrophoneArray array = ReadMicrophoneArray(sim / "array.json");
  EXPECT_EQ(recording.ChannelCount(), array.size());
  EXPECT_EQ(recording.sample_rate, array.sample_rate);

  // doa, framed like the scenario (4 fps) and posed by truth.jsonl.
  const auto obs = dir_ / "obs.jsonl";
  result = RunRassl(fmt::format("doa {} --array {} --poses {} --frame-rate 4 --out {}",
                                Quote(sim / "recording.wav"), Quote(sim / "array.json"),
                                Quote(sim / "truth.jsonl"), Quote(obs)),
                    dir_);
  ASSERT_EQ(result.status, 0) << result.err;
  std::istringstream lines(ReadAll(obs));
  std::istringstream truth_lines(ReadAll(sim / "truth.jsonl"));
  std::string line, truth_line;
  int frames = 0;
  while (std::getline(lines, line)) {
    const auto j = nlohmann::json::parse(line);
    EXPECT_EQ(j.at("schema"), "rassl.observation/1");
    EXPECT_EQ(j.at("frame").get<int>(), frames);
    // Every frame of tiny sounds, and the pose is the truth's.
    EXPECT_FALSE(j.at("signals").empty()) << line;
    if (std::getline(truth_lines, truth_line)) {
      const auto t = nlohmann::json::parse(truth_line);
      EXPECT_EQ(j.at("array"), t.at("array")) << line;
    }
    ++frames;
  }
  EXPECT_GE(frames, 3);

  // localize reads it unchanged.
  result = RunRassl(fmt::format("localize --map {} --observations {} --out {}",
                                Quote(sim / "map.bt"), Quote(obs), Quote(dir_ / "est.jsonl")),
                    dir_);
  EXPECT_EQ(result.status, 0) << result.err;
}

TEST_F(DoaCommand, FramesComeFromThePosesFileUnlessTheRateIsGiven) {
  // tiny runs at 4 frames per second; doa's own default is 10. With --poses
  // truth.jsonl and no --frame-rate the frames are truth's: as many, at its
  // times, each with delay and direction_std_deg per signal; an explicit
  // --frame-rate still wins.
  const std::string tiny = std::string(RASSL_SOURCE_DIR) + "/scenes/classroom/tiny.toml";
  const auto sim = dir_ / "sim";
  auto result = RunRassl(fmt::format("simulate '{}' --out {}", tiny, Quote(sim)), dir_);
  ASSERT_EQ(result.status, 0) << result.err;
  auto frame_times = [](const std::string& text) {
    std::vector<double> times;
    std::istringstream lines(text);
    std::string line;
    while (std::getline(lines, line)) times.push_back(nlohmann::json::parse(line).at("time"));
    return times;
  };
  const std::vector<double> truth = frame_times(ReadAll(sim / "truth.jsonl"));
  ASSERT_GE(truth.size(), 2u);
  const auto obs = dir_ / "obs.jsonl";
  result =
      RunRassl(fmt::format("doa {} --array {} --poses {} --out {}", Quote(sim / "recording.wav"),
                           Quote(sim / "array.json"), Quote(sim / "truth.jsonl"), Quote(obs)),
               dir_);
  ASSERT_EQ(result.status, 0) << result.err;
  const std::vector<double> times = frame_times(ReadAll(obs));
  ASSERT_EQ(times.size(), truth.size());
  for (size_t k = 0; k < times.size(); ++k) EXPECT_NEAR(times[k], truth[k], 1e-9) << k;
  std::istringstream lines(ReadAll(obs));
  std::string line;
  while (std::getline(lines, line)) {
    // The parsed line must outlive the loop (a range-for over a member of a
    // temporary reads freed memory: found by ASan).
    const nlohmann::json frame = nlohmann::json::parse(line);
    for (const auto& signal : frame.at("signals")) {
      EXPECT_GE(signal.at("delay").get<double>(), 0.0) << line;
      EXPECT_GT(signal.at("direction_std_deg").get<double>(), 0.0) << line;
    }
  }
  result = RunRassl(fmt::format("doa {} --array {} --poses {} --frame-rate 8 --out {}",
                                Quote(sim / "recording.wav"), Quote(sim / "array.json"),
                                Quote(sim / "truth.jsonl"), Quote(obs)),
                    dir_);
  ASSERT_EQ(result.status, 0) << result.err;
  EXPECT_EQ(frame_times(ReadAll(obs)).size(), 2 * truth.size());
}

TEST_F(DoaCommand, SaysWhichFramesLieOutsideThePoses) {
  // A pose file that covers part of the recording: the frames outside it
  // hold its nearest pose (PoseTrack::At), and doa says how many on standard
  // error; with the whole file it says nothing.
  const std::string tiny = std::string(RASSL_SOURCE_DIR) + "/scenes/classroom/tiny.toml";
  const auto sim = dir_ / "sim";
  auto result = RunRassl(fmt::format("simulate '{}' --out {}", tiny, Quote(sim)), dir_);
  ASSERT_EQ(result.status, 0) << result.err;
  std::istringstream truth(ReadAll(sim / "truth.jsonl"));
  std::vector<std::string> lines;
  for (std::string line; std::getline(truth, line);) lines.push_back(line);
  ASSERT_GE(lines.size(), 3u);
  const size_t n = lines.size();
  const auto obs = dir_ / "obs.jsonl";
  const std::string doa =
      fmt::format("doa {} --array {} --frame-rate 4 --out {} --poses ",
                  Quote(sim / "recording.wav"), Quote(sim / "array.json"), Quote(obs));
  const auto poses_written = [&] {
    std::vector<nlohmann::json> arrays;
    std::istringstream written(ReadAll(obs));
    for (std::string line; std::getline(written, line);) {
      arrays.push_back(nlohmann::json::parse(line).at("array"));
    }
    return arrays;
  };

  // Only the first pose: every later frame after it.
  const auto head = dir_ / "head.jsonl";
  std::ofstream(head) << lines.front() << "\n";
  result = RunRassl(doa + Quote(head), dir_);
  ASSERT_EQ(result.status, 0) << result.err;
  EXPECT_NE(result.err.find(fmt::format("has poses from 0 to 0 s; {} of the {} frames lie "
                                        "outside that (0 before, {} after)",
                                        n - 1, n, n - 1)),
            std::string::npos)
      << result.err;
  const nlohmann::json first = nlohmann::json::parse(lines.front()).at("array");
  for (const nlohmann::json& array : poses_written()) EXPECT_EQ(array, first);

  // Only the last pose: every earlier frame before it.
  const auto tail = dir_ / "tail.jsonl";
  std::ofstream(tail) << lines.back() << "\n";
  result = RunRassl(doa + Quote(tail), dir_);
  ASSERT_EQ(result.status, 0) << result.err;
  const double last = nlohmann::json::parse(lines.back()).at("time").get<double>();
  EXPECT_NE(result.err.find(fmt::format("has poses from {0:g} to {0:g} s; {1} of the {2} frames "
                                        "lie outside that ({1} before, 0 after)",
                                        last, n - 1, n)),
            std::string::npos)
      << result.err;

  result = RunRassl(doa + Quote(sim / "truth.jsonl"), dir_);
  ASSERT_EQ(result.status, 0) << result.err;
  EXPECT_EQ(result.err.find("note"), std::string::npos) << result.err;
  EXPECT_EQ(poses_written().size(), n);
}

TEST_F(DoaCommand, StreamsPosesFromStdinAndObservationsToStdout) {
  // `--poses -` and `--out -` (shared/spec/interfaces.md, "Streams"): the
  // same lines as with files, on standard output only, the summary on
  // standard error.
  const std::string tiny = std::string(RASSL_SOURCE_DIR) + "/scenes/classroom/tiny.toml";
  const auto sim = dir_ / "sim";
  auto result = RunRassl(fmt::format("simulate '{}' --out {}", tiny, Quote(sim)), dir_);
  ASSERT_EQ(result.status, 0) << result.err;
  const auto obs = dir_ / "obs.jsonl";
  result =
      RunRassl(fmt::format("doa {} --array {} --poses {} --out {}", Quote(sim / "recording.wav"),
                           Quote(sim / "array.json"), Quote(sim / "truth.jsonl"), Quote(obs)),
               dir_);
  ASSERT_EQ(result.status, 0) << result.err;
  const auto streamed = dir_ / "streamed.jsonl";
  const auto err = dir_ / "streamed.err";
  const std::string command =
      fmt::format("'{}' doa {} --array {} --poses - --out - <{} >{} 2>{}", RASSL_BINARY,
                  Quote(sim / "recording.wav"), Quote(sim / "array.json"),
                  Quote(sim / "truth.jsonl"), Quote(streamed), Quote(err));
  ASSERT_EQ(std::system(command.c_str()), 0) << ReadAll(err);
  EXPECT_EQ(ReadAll(streamed), ReadAll(obs));
  EXPECT_NE(ReadAll(err).find("wrote standard output"), std::string::npos) << ReadAll(err);
}

TEST_F(DoaCommand, SaysWhyMostFramesAreSilentAndTheOptionThatHearsThem) {
  // Noise alone: every frame is silent, and doa says what may cause it and
  // which option hears sound that rises over a background; with the option
  // given it says nothing more (the noise does not rise: still silent).
  const auto wav = dir_ / "noise.wav";
  WriteWav(NoiseRecording(8, 16000, 16000), wav);
  const auto run = [&](const std::string& extra) {
    return RunRassl(fmt::format("doa {} --array {} --out {} {}", Quote(wav), Quote(array_),
                                Quote(dir_ / "obs.jsonl"), extra),
                    dir_);
  };
  const auto plain = run("");
  ASSERT_EQ(plain.status, 0) << plain.err;
  EXPECT_NE(plain.err.find("10 of 10 frames are silent"), std::string::npos) << plain.err;
  EXPECT_NE(plain.err.find("--activity-rise-db"), std::string::npos) << plain.err;
  const auto with_rise = run("--activity-rise-db 2.5");
  ASSERT_EQ(with_rise.status, 0) << with_rise.err;
  EXPECT_EQ(with_rise.err.find("are silent"), std::string::npos) << with_rise.err;
  EXPECT_NE(with_rise.out.find("(10 silent"), std::string::npos) << with_rise.out;
}

TEST_F(DoaCommand, ABandWithNoFrequencyOfItsFftsIsRefusedNamingTheOption) {
  // Found by a hostile sweep: the band's check was an abort (status 134).
  // Above Nyquist, between two bins of the hops' 128-sample FFTs (one every
  // 125 Hz), and between two of the window's 512-sample ones.
  const auto wav = dir_ / "noise.wav";
  WriteWav(NoiseRecording(8, 16000, 16000), wav);
  for (const std::string extra : {"--min-frequency 9000", "--min-frequency 100 --max-frequency 110",
                                  "--mode window --min-frequency 100 --max-frequency 110"}) {
    const auto result = RunRassl(fmt::format("doa {} --array {} --out {} {}", Quote(wav),
                                             Quote(array_), Quote(dir_ / "obs.jsonl"), extra),
                                 dir_);
    EXPECT_EQ(result.status, 1) << extra << ": " << result.err;
    EXPECT_NE(result.err.find("--min-frequency"), std::string::npos) << result.err;
    EXPECT_NE(result.err.find("holds no frequency"), std::string::npos) << result.err;
    EXPECT_FALSE(std::filesystem::exists(dir_ / "obs.jsonl"));
  }
}

TEST_F(DoaCommand, RefusesWrongChannelCount) {
  const auto wav = dir_ / "two.wav";
  WriteWav(NoiseRecording(2, 16000, 4000), wav);
  ExpectRefused(wav, "two.wav", "2 channels for 8 microphones");
}

TEST_F(DoaCommand, RefusesSampleRateTheArrayDoesNotMatch) {
  const auto wav = dir_ / "rate.wav";
  WriteWav(NoiseRecording(8, 48000, 4000), wav);
  ExpectRefused(wav, "rate.wav", "48 kHz for a 16 kHz array");
}

TEST_F(DoaCommand, RefusesEmptyWav) {
  const auto wav = dir_ / "empty.wav";
  std::ofstream(wav).close();
  ExpectRefused(wav, "empty.wav", "an empty file");
}

TEST_F(DoaCommand, RefusesCorruptWav) {
  const auto wav = dir_ / "corrupt.wav";
  std::ofstream(wav) << "RIFF\x10\x00\x00\x00WAVEfmt garbage that is not a header at all";
  ExpectRefused(wav, "corrupt.wav", "a corrupt header");
}

TEST_F(DoaCommand, RefusesTruncatedWav) {
  const auto whole = dir_ / "whole.wav";
  WriteWav(NoiseRecording(8, 16000, 16000), whole);
  const std::string bytes = ReadAll(whole);
  const auto cut = dir_ / "cut.wav";
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  ExpectRefused(cut, "cut.wav", "a file cut in half");
}

TEST_F(DoaCommand, RefusesMissingRecording) {
  ExpectRefused(dir_ / "missing.wav", "missing.wav", "a missing file");
}

TEST_F(DoaCommand, RefusesBadArrayFile) {
  const auto wav = dir_ / "ok.wav";
  WriteWav(NoiseRecording(8, 16000, 4000), wav);
  std::ofstream(array_) << R"({"schema": "rassl.array/1", "sample_rate": 16000,
      "microphones": [[0, 0, 0], [0, 0, "x"]]})";
  ExpectRefused(wav, "array.json", "an ill-typed microphone position");
}

TEST_F(DoaCommand, BadOptionsAreUsageErrors) {
  const auto wav = dir_ / "ok.wav";
  WriteWav(NoiseRecording(8, 16000, 4000), wav);
  for (const std::string option : {"--fft-size 1000", "--max-directions 0", "--window nan",
                                   "--frame-rate -1", "--min-peak-ratio 2"}) {
    const auto result = RunRassl(fmt::format("doa {} --array {} --out {} {}", Quote(wav),
                                             Quote(array_), Quote(dir_ / "obs.jsonl"), option),
                                 dir_);
    EXPECT_EQ(result.status, 2) << option << ": " << result.err;
  }
}

TEST_F(DoaCommand, HangOptionsOutsideTheirRangeAreUsageErrorsAtOnce) {
  // --window 1e9 and --frame-rate 1e9 overflowed an int and never returned
  // (issue 11); every option has a documented range and the message names it.
  const auto wav = dir_ / "ok.wav";
  WriteWav(NoiseRecording(8, 16000, 4000), wav);
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--window 1e9", "(0, 10] s"},
      {"--frame-rate 1e9", "(0, 1000] Hz"},
      {"--speed-of-sound 1e-300", "[100, 5000] m/s"},
      {"--min-frequency 1e30", "[0, 384000] Hz"},
      {"--max-frequency 1e30", "[0, 384000] Hz"},
      {"--activity-db 1e300", "[-200, 200] dB"},
      {"--activity-rise-db 1e300", "[0, 200] dB"},
      {"--activity-rise-db -1", "[0, 200] dB"},
      {"--fft-size 131072", "131072"},
      {"--max-directions 65", "65"}};
  for (const auto& [option, range] : cases) {
    const auto start = std::chrono::steady_clock::now();
    const auto result = RunRassl(fmt::format("doa {} --array {} --out {} {}", Quote(wav),
                                             Quote(array_), Quote(dir_ / "obs.jsonl"), option),
                                 dir_);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EXPECT_EQ(result.status, 2) << option << ": " << result.err;
    EXPECT_NE(result.err.find(range), std::string::npos) << option << ": " << result.err;
    EXPECT_LT(seconds, 5.0) << option;
    EXPECT_FALSE(std::filesystem::exists(dir_ / "obs.jsonl")) << option;
  }
}

TEST_F(DoaCommand, HangGarbageListChunkIsRefusedAtOnce) {
  // The 234 bytes on which libsndfile's sf_open never returns.
  const auto wav = std::filesystem::path(RASSL_SOURCE_DIR) /
                   "tests/fuzz/corpus/wav_reader/hang_list_garbage.wav";
  const auto start = std::chrono::steady_clock::now();
  ExpectRefused(wav, "hang_list_garbage.wav: the LIST chunk at byte 84", "a garbage LIST chunk");
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 5.0);
}

TEST_F(DoaCommand, MessageAFolderGivenAsTheRecordingNamesIt) {
  const auto folder = dir_ / "takes.wav";
  std::filesystem::create_directories(folder);
  ExpectRefused(folder, "takes.wav: is a folder, not a WAV file", "a folder as the recording");
}

}  // namespace
}  // namespace rassl
