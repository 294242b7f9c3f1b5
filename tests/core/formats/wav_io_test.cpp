// WAV reading and writing (core/formats/wav_io.h): a bit-exact float round trip, PCM
// scaled to [-1, 1], and one test per refusal of bad-input.md's kind (missing,
// empty, not audio, truncated, another container or encoding, NaN, absurd
// rate). Files
// that ReadWav must refuse are written here with libsndfile itself or cut
// from valid ones, so each test builds exactly the fault it names.
#include "core/formats/wav_io.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sndfile.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "core/error.h"
#include "tests/core/formats/temp_files.h"

namespace rassl {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// A scratch directory per test (tests/core/formats/temp_files.h).
class WavIo : public testing::TempFilesTest {
 protected:
  WavIo() : TempFilesTest("rassl_wav_io_test_") {}

  // Writes interleaved samples with libsndfile in the given format.
  fs::path WriteWithSndfile(const std::string& name, int format, int sample_rate, int channels,
                            const std::vector<double>& interleaved) const {
    const fs::path path = Path(name);
    SF_INFO info{};
    info.samplerate = sample_rate;
    info.channels = channels;
    info.format = format;
    SNDFILE* file = sf_open(path.c_str(), SFM_WRITE, &info);
    EXPECT_NE(file, nullptr) << sf_strerror(nullptr);
    if (file == nullptr) return path;
    // Keep NaN and out-of-range values as they are (no clipping, no peak chunk).
    sf_command(file, SFC_SET_CLIPPING, nullptr, SF_FALSE);
    const sf_count_t frames = static_cast<sf_count_t>(interleaved.size()) / channels;
    EXPECT_EQ(sf_writef_double(file, interleaved.data(), frames), frames);
    sf_close(file);
    return path;
  }

  // ReadWav's message, or "" if it accepted the file.
  static std::string ReadError(const fs::path& path) {
    try {
      ReadWav(path);
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  }
};

// Eight channels of seeded noise, with the extremes of float that a WAV can
// hold (denormals, the largest finite value, signed zero).
AudioBuffer EightChannelNoise(int64_t frames) {
  std::mt19937 rng(20260101);
  std::normal_distribution<float> noise(0.0f, 0.3f);
  AudioBuffer audio;
  audio.sample_rate = 16000.0;
  audio.channels.assign(8, std::vector<float>(static_cast<size_t>(frames)));
  for (auto& channel : audio.channels) {
    for (float& x : channel) x = noise(rng);
  }
  audio.channels[0][0] = std::numeric_limits<float>::denorm_min();
  audio.channels[1][0] = std::numeric_limits<float>::max();
  audio.channels[2][0] = -0.0f;
  audio.channels[3][0] = -4.5f;
  return audio;
}

TEST_F(WavIo, EightChannelFloatRoundTripIsBitExact) {
  const AudioBuffer audio = EightChannelNoise(3001);
  WriteWav(audio, Path("eight.wav"));
  const AudioBuffer back = ReadWav(Path("eight.wav"));
  EXPECT_EQ(back.sample_rate, audio.sample_rate);
  ASSERT_EQ(back.ChannelCount(), 8);
  ASSERT_EQ(back.FrameCount(), 3001);
  for (int c = 0; c < 8; ++c) {
    for (size_t n = 0; n < audio.channels[c].size(); ++n) {
      // Bit-exact: compare the bits, so -0.0 and denormals count too.
      ASSERT_EQ(std::signbit(back.channels[c][n]), std::signbit(audio.channels[c][n]));
      ASSERT_EQ(back.channels[c][n], audio.channels[c][n]) << "channel " << c << " sample " << n;
    }
  }
}

TEST_F(WavIo, WriteGivesTheSameBytesAtAnotherTime) {
  // libsndfile's PEAK chunk holds the time of writing: two writes a second
  // apart differed in one header byte, so simulate's recording.wav was not
  // the same bits for the same seed.
  const AudioBuffer audio = EightChannelNoise(100);
  WriteWav(audio, Path("first.wav"));
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  WriteWav(audio, Path("second.wav"));
  EXPECT_EQ(ReadBytes(Path("first.wav")), ReadBytes(Path("second.wav")));
  EXPECT_EQ(ReadBytes(Path("first.wav")).find("PEAK"), std::string::npos);
}

TEST_F(WavIo, MonoAndStereoRoundTrip) {
  for (int channels : {1, 2}) {
    AudioBuffer audio;
    audio.sample_rate = 48000.0;
    audio.channels.assign(channels, std::vector<float>{0.25f, -0.5f, 0.125f});
    WriteWav(audio, Path("small.wav"));
    const AudioBuffer back = ReadWav(Path("small.wav"));
    EXPECT_EQ(back.sample_rate, 48000.0);
    EXPECT_EQ(back.channels, audio.channels) << channels << " channels";
  }
}

TEST_F(WavIo, ParseWavReadsTheBytesReadWavReads) {
  const AudioBuffer audio = EightChannelNoise(100);
  WriteWav(audio, Path("eight.wav"));
  const AudioBuffer parsed = ParseWav(ReadBytes(Path("eight.wav")), "eight.wav");
  EXPECT_EQ(parsed.channels, audio.channels);
}

TEST_F(WavIo, Pcm16ReadsBackScaledToUnitRange) {
  // Integer samples written as they are, the extremes included; libsndfile
  // reads 16-bit PCM as k / 32768, so -32768 is exactly -1.
  const std::vector<int16_t> interleaved = {0, 16384, -16384, -32768, 32767, -32767,
                                            1, -1,    8192,   -8192,  24576, -24576};
  const fs::path path = Path("pcm16.wav");
  SF_INFO info{};
  info.samplerate = 22050;
  info.channels = 2;
  info.format = SF_FORMAT_WAV | SF_FORMAT_PCM_16;
  SNDFILE* file = sf_open(path.c_str(), SFM_WRITE, &info);
  ASSERT_NE(file, nullptr) << sf_strerror(nullptr);
  ASSERT_EQ(sf_writef_short(file, interleaved.data(), 6), 6);
  sf_close(file);

  const AudioBuffer audio = ReadWav(path);
  EXPECT_EQ(audio.sample_rate, 22050.0);
  ASSERT_EQ(audio.ChannelCount(), 2);
  ASSERT_EQ(audio.FrameCount(), 6);
  for (size_t n = 0; n < 6; ++n) {
    for (int c = 0; c < 2; ++c) {
      const float x = audio.channels[c][n];
      EXPECT_GE(x, -1.0f);
      EXPECT_LE(x, 1.0f);
      EXPECT_EQ(x, interleaved[2 * n + c] / 32768.0f) << "frame " << n << " channel " << c;
    }
  }
  EXPECT_EQ(audio.channels[1][1], -1.0f);
}

TEST_F(WavIo, RefusesAMissingFile) {
  EXPECT_THAT(ReadError(Path("nowhere.wav")), HasSubstr("nowhere.wav: cannot open"));
}

TEST_F(WavIo, RefusesAnEmptyFile) {
  EXPECT_THAT(ReadError(WriteBytes("empty.wav", "")),
              HasSubstr("empty.wav: the WAV file is empty"));
}

TEST_F(WavIo, RefusesTextThatIsNotAudio) {
  EXPECT_THAT(ReadError(WriteBytes("notes.wav", "time,left,right\n0,0.1,0.2\n")),
              HasSubstr("notes.wav: not a WAV file"));
}

TEST_F(WavIo, RefusesAFileCutInHalf) {
  // libsndfile alone reads the first half as a shorter recording.
  WriteWav(EightChannelNoise(4000), Path("whole.wav"));
  const std::string bytes = ReadBytes(Path("whole.wav"));
  const fs::path half = WriteBytes("half.wav", bytes.substr(0, bytes.size() / 2));
  EXPECT_THAT(ReadError(half), HasSubstr("half.wav: truncated"));
  // The same for PCM and for a cut inside the last frame.
  std::vector<double> ramp(2 * 1000);
  for (size_t i = 0; i < ramp.size(); ++i) ramp[i] = static_cast<double>(i % 200) / 400.0;
  const std::string pcm =
      ReadBytes(WriteWithSndfile("pcm.wav", SF_FORMAT_WAV | SF_FORMAT_PCM_16, 16000, 2, ramp));
  EXPECT_THAT(ReadError(WriteBytes("cut.wav", pcm.substr(0, pcm.size() - 1))),
              HasSubstr("cut.wav: truncated"));
}

TEST_F(WavIo, RefusesAFmtChunkWhoseFieldsDisagree) {
  // Found by a hostile sweep: libsndfile read 7 bits per sample as two
  // frames of 0.1 s, and took a block align or a byte rate of 0.
  std::vector<double> ramp(2 * 100);
  for (size_t i = 0; i < ramp.size(); ++i) ramp[i] = static_cast<double>(i % 50) / 100.0;
  const std::string pcm =
      ReadBytes(WriteWithSndfile("pcm.wav", SF_FORMAT_WAV | SF_FORMAT_PCM_16, 16000, 2, ramp));
  const size_t fmt = pcm.find("fmt ");
  ASSERT_NE(fmt, std::string::npos);
  const auto with = [&](size_t offset, uint32_t value, int width) {
    std::string bytes = pcm;
    for (int b = 0; b < width; ++b)
      bytes[fmt + 8 + offset + b] = static_cast<char>(value >> (8 * b));
    return bytes;
  };
  EXPECT_THAT(ReadError(WriteBytes("bits7.wav", with(14, 7, 2))),
              HasSubstr("bits7.wav: the fmt chunk says 7 bits per sample"));
  EXPECT_THAT(
      ReadError(WriteBytes("align0.wav", with(12, 0, 2))),
      HasSubstr("align0.wav: the fmt chunk's block align 0 is not its 2 channels x 2 bytes"));
  EXPECT_THAT(
      ReadError(WriteBytes("rate0.wav", with(8, 0, 4))),
      HasSubstr("rate0.wav: the fmt chunk's byte rate 0 is not its rate 16000 Hz x 4 bytes"));
  EXPECT_EQ(ReadWav(WriteBytes("same.wav", with(14, 16, 2))).FrameCount(), 100);
}

TEST_F(WavIo, RefusesAFileCutInsideTheHeader) {
  WriteWav(EightChannelNoise(10), Path("whole.wav"));
  const std::string bytes = ReadBytes(Path("whole.wav"));
  EXPECT_THAT(ReadError(WriteBytes("head.wav", bytes.substr(0, 30))), HasSubstr("head.wav: "));
}

TEST_F(WavIo, RefusesAnotherAudioContainer) {
  const std::vector<double> tone = {0.0, 0.5, 0.0, -0.5, 0.0, 0.5, 0.0, -0.5};
  const fs::path aiff =
      WriteWithSndfile("tone.aiff", SF_FORMAT_AIFF | SF_FORMAT_PCM_16, 16000, 1, tone);
  EXPECT_THAT(ReadError(aiff), HasSubstr("tone.aiff: not a WAV file"));
  const fs::path flac =
      WriteWithSndfile("tone.flac", SF_FORMAT_FLAC | SF_FORMAT_PCM_16, 16000, 1, tone);
  EXPECT_THAT(ReadError(flac), HasSubstr("tone.flac: not a WAV file"));
}

TEST_F(WavIo, RefusesAnEncodingThatIsNeitherPcmNorFloat) {
  // WAV may hold compressed audio; libsndfile would decode it (MPEG through
  // libmpg123, which prints on bad data), so ParseWav refuses it first.
  const std::vector<double> tone(2000, 0.25);
  const fs::path adpcm =
      WriteWithSndfile("adpcm.wav", SF_FORMAT_WAV | SF_FORMAT_IMA_ADPCM, 16000, 1, tone);
  EXPECT_THAT(ReadError(adpcm),
              HasSubstr("adpcm.wav: WAV encoding 0x0011 is neither PCM nor float"));
  const fs::path ulaw =
      WriteWithSndfile("ulaw.wav", SF_FORMAT_WAV | SF_FORMAT_ULAW, 16000, 1, tone);
  EXPECT_THAT(ReadError(ulaw), HasSubstr("ulaw.wav: WAV encoding 0x0007 is neither PCM nor float"));
}

TEST_F(WavIo, RefusesANanSampleInAFloatWav) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const fs::path path = WriteWithSndfile("nan.wav", SF_FORMAT_WAV | SF_FORMAT_FLOAT, 16000, 2,
                                         {0.1, 0.2, 0.3, nan, 0.5, 0.6});
  EXPECT_THAT(ReadError(path), HasSubstr("nan.wav: sample 1 of channel 1 is not finite"));
  const double inf = std::numeric_limits<double>::infinity();
  const fs::path infinite =
      WriteWithSndfile("inf.wav", SF_FORMAT_WAV | SF_FORMAT_FLOAT, 16000, 1, {0.1, -inf});
  EXPECT_THAT(ReadError(infinite), HasSubstr("inf.wav: sample 1 of channel 0 is not finite"));
}

TEST_F(WavIo, RefusesAnAbsurdSampleRate) {
  const std::vector<double> tone = {0.0, 0.5, 0.0, -0.5};
  for (int rate : {100, 999, 768001, 10000000}) {
    const fs::path path =
        WriteWithSndfile("rate.wav", SF_FORMAT_WAV | SF_FORMAT_PCM_16, rate, 1, tone);
    EXPECT_THAT(ReadError(path),
                HasSubstr("rate.wav: sample rate " + std::to_string(rate) + " Hz is implausible"));
  }
  // The limits themselves are plausible.
  for (int rate : {1000, 768000}) {
    const fs::path path =
        WriteWithSndfile("rate.wav", SF_FORMAT_WAV | SF_FORMAT_PCM_16, rate, 1, tone);
    EXPECT_EQ(ReadError(path), "") << rate;
  }
}

TEST_F(WavIo, RefusesAWavWithNoSamples) {
  const fs::path path =
      WriteWithSndfile("silence.wav", SF_FORMAT_WAV | SF_FORMAT_FLOAT, 16000, 1, {});
  EXPECT_THAT(ReadError(path), HasSubstr("silence.wav: the WAV file has no samples"));
}

// A little-endian RIFF WAVE file from its chunks (each given whole: id, size,
// body), with the RIFF size set to what follows it.
std::string Le32(uint32_t v) {
  std::string out(4, '\0');
  for (int i = 0; i < 4; ++i) out[i] = static_cast<char>((v >> (8 * i)) & 0xFF);
  return out;
}
std::string Chunk(const std::string& id, const std::string& body) {
  return id + Le32(static_cast<uint32_t>(body.size())) + body +
         (body.size() % 2 ? std::string(1, '\0') : "");
}
std::string Riff(const std::string& chunks) {
  return "RIFF" + Le32(static_cast<uint32_t>(4 + chunks.size())) + "WAVE" + chunks;
}
// fmt of 16-bit mono PCM at 16 kHz, and 20 samples of data.
const std::string kFmtMono16 = Chunk("fmt ", std::string("\x01\x00\x01\x00", 4) + Le32(16000) +
                                                 Le32(32000) + std::string("\x02\x00\x10\x00", 4));
const std::string kData20 = Chunk("data", std::string(40, '\x01'));

TEST_F(WavIo, HangOnAGarbageListChunkIsRefusedBeforeLibsndfile) {
  // libsndfile 1.2.0 never returns from sf_open on these 234 bytes (found by
  // fuzzing libsndfile alone): an adtl LIST of 0xFF bytes, then 0xDB bytes
  // past the RIFF's end. rassl's chunk walk must refuse them, and at once.
  const std::string list =
      Chunk("LIST", "adtl" + std::string(36, '\xff') + "\xdf" + std::string(23, '\xff'));
  std::string bytes = Riff(kFmtMono16 + kData20 + list);
  bytes += std::string(234 - bytes.size(), '\xdb');
  ASSERT_EQ(bytes.size(), 234u);
  const auto start = std::chrono::steady_clock::now();
  EXPECT_THAT(ReadError(WriteBytes("hang.wav", bytes)),
              HasSubstr("hang.wav: the LIST chunk at byte 84"));
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_LT(seconds, 1.0);
}

TEST_F(WavIo, HangGarbageWhereAChunkShouldStartIsRefused) {
  // The same 0xDB bytes after a valid file: no chunk id, no chunk.
  const std::string bytes = Riff(kFmtMono16 + kData20) + std::string(78, '\xdb');
  EXPECT_THAT(ReadError(WriteBytes("tail.wav", bytes)),
              HasSubstr("tail.wav: garbage at byte 84 ('\\xdb\\xdb\\xdb\\xdb' where a chunk id "
                        "should be)"));
}

TEST_F(WavIo, HangAChunkClaimingMoreThanTheFileIsRefused) {
  const std::string list = "LIST" + Le32(1000) + "INFOISFT" + Le32(4) + "rass";
  EXPECT_THAT(ReadError(WriteBytes("long.wav", Riff(kFmtMono16 + kData20 + list))),
              HasSubstr("long.wav: the 'LIST' chunk at byte 84 claims 1000 bytes, the file holds "
                        "16 after its header"));
  // A LIST whose sub-chunk runs past the LIST.
  const std::string sub = Chunk("LIST", "INFOISFT" + Le32(400) + "rassl!");
  EXPECT_THAT(ReadError(WriteBytes("sub.wav", Riff(kFmtMono16 + sub + kData20))),
              HasSubstr("sub.wav: the LIST chunk at byte 36: its sub-chunk 'ISFT' at byte 48 "
                        "claims 400 bytes"));
}

TEST_F(WavIo, HangCheckAcceptsTheListChunksLibsndfileWrites) {
  // A title and a comment: libsndfile writes them as a LIST INFO chunk.
  const fs::path path = Path("titled.wav");
  SF_INFO info{};
  info.samplerate = 16000;
  info.channels = 2;
  info.format = SF_FORMAT_WAV | SF_FORMAT_PCM_16;
  SNDFILE* file = sf_open(path.c_str(), SFM_WRITE, &info);
  ASSERT_NE(file, nullptr) << sf_strerror(nullptr);
  sf_set_string(file, SF_STR_TITLE, "a title of odd length");
  sf_set_string(file, SF_STR_COMMENT, "and a comment");
  const std::vector<double> ramp = {0.0, 0.1, 0.2, 0.3, 0.4, 0.5};
  ASSERT_EQ(sf_writef_double(file, ramp.data(), 3), 3);
  sf_close(file);
  ASSERT_NE(ReadBytes(path).find("LIST"), std::string::npos);
  EXPECT_EQ(ReadError(path), "");
  EXPECT_EQ(ReadWav(path).FrameCount(), 3);
  // And the hand-built files above are valid without the garbage.
  EXPECT_EQ(ReadError(WriteBytes("plain.wav", Riff(kFmtMono16 + kData20))), "");
  const std::string list = Chunk("LIST", "INFO" + Chunk("ISFT", "rassl"));
  EXPECT_EQ(ReadError(WriteBytes("info.wav", Riff(kFmtMono16 + list + kData20))), "");
}

TEST_F(WavIo, MessageAFolderGivenAsTheWavNamesTheFile) {
  fs::create_directories(Path("recording.wav"));
  EXPECT_THAT(ReadError(Path("recording.wav")),
              HasSubstr("recording.wav: is a folder, not a WAV file"));
}

TEST_F(WavIo, WriteLeavesNoTemporaryFile) {
  WriteWav(EightChannelNoise(50), Path("out.wav"));
  WriteWav(EightChannelNoise(60), Path("out.wav"));  // over an existing file
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir_)) {
    names.push_back(entry.path().filename().string());
  }
  EXPECT_EQ(names, std::vector<std::string>{"out.wav"});
  EXPECT_EQ(ReadWav(Path("out.wav")).FrameCount(), 60);
}

TEST_F(WavIo, WriteIntoAMissingFolderThrowsAndLeavesNothing) {
  AudioBuffer audio = EightChannelNoise(10);
  EXPECT_THROW(WriteWav(audio, Path("no/such/folder/out.wav")), Error);
  EXPECT_FALSE(fs::exists(Path("no")));
}

}  // namespace
}  // namespace rassl
