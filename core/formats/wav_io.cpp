// WAV reading and writing on libsndfile (see core/formats/wav_io.h). Both directions
// go through libsndfile's virtual I/O over a byte buffer in memory: reading
// first takes the whole file into memory, so a truncated or corrupt file is
// judged on exactly the bytes that were there; writing builds the file in
// memory and hands it to WriteFileAtomically, so a failure leaves no half
// file.
//
// libsndfile forgives a truncated WAV: when the data chunk claims more bytes
// than the file holds, it logs "should be ..." and shrinks the frame count to
// what is there, so a file cut in half reads as a shorter recording without
// an error. ParseWav therefore walks the RIFF chunks itself and refuses a
// data chunk that runs past the end of the bytes. The same walk refuses
// other containers and encodings before libsndfile decodes them.
#include "core/formats/wav_io.h"

#include <fmt/format.h>
#include <sndfile.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/formats/atomic_file.h"
#include "core/check.h"
#include "core/error.h"

namespace rassl {
namespace {

// Limits of what a recording may be (shared/spec/bad-input.md: refuse the
// implausible instead of allocating for it).
constexpr int kMaxChannels = kMaxAudioChannels;
constexpr double kMinSampleRate = kMinAudioSampleRate;
constexpr double kMaxSampleRate = kMaxAudioSampleRate;

// A byte buffer seen by libsndfile as a seekable file.
struct MemoryFile {
  std::vector<char> bytes;
  sf_count_t position = 0;
};

sf_count_t MemoryLength(void* user) {
  return static_cast<sf_count_t>(static_cast<MemoryFile*>(user)->bytes.size());
}

sf_count_t MemorySeek(sf_count_t offset, int whence, void* user) {
  auto* file = static_cast<MemoryFile*>(user);
  sf_count_t base = 0;
  if (whence == SEEK_CUR) base = file->position;
  if (whence == SEEK_END) base = static_cast<sf_count_t>(file->bytes.size());
  const sf_count_t target = base + offset;
  if (target < 0) return -1;
  file->position = target;
  return target;
}

sf_count_t MemoryRead(void* out, sf_count_t count, void* user) {
  auto* file = static_cast<MemoryFile*>(user);
  const sf_count_t size = static_cast<sf_count_t>(file->bytes.size());
  const sf_count_t available = std::max<sf_count_t>(0, size - file->position);
  const sf_count_t n = std::min(count, available);
  if (n > 0) std::memcpy(out, file->bytes.data() + file->position, static_cast<size_t>(n));
  file->position += n;
  return n;
}

sf_count_t MemoryWrite(const void* in, sf_count_t count, void* user) {
  auto* file = static_cast<MemoryFile*>(user);
  const size_t end = static_cast<size_t>(file->position + count);
  if (end > file->bytes.size()) file->bytes.resize(end);
  std::memcpy(file->bytes.data() + file->position, in, static_cast<size_t>(count));
  file->position += count;
  return count;
}

sf_count_t MemoryTell(void* user) { return static_cast<MemoryFile*>(user)->position; }

SF_VIRTUAL_IO MemoryIo() {
  return SF_VIRTUAL_IO{MemoryLength, MemorySeek, MemoryRead, MemoryWrite, MemoryTell};
}

// Bytes in memory seen by libsndfile as a read-only seekable file (the bytes
// are not copied; writing to it fails).
struct ByteView {
  std::string_view bytes;
  sf_count_t position = 0;
};

sf_count_t ViewLength(void* user) {
  return static_cast<sf_count_t>(static_cast<ByteView*>(user)->bytes.size());
}

sf_count_t ViewSeek(sf_count_t offset, int whence, void* user) {
  auto* view = static_cast<ByteView*>(user);
  sf_count_t base = 0;
  if (whence == SEEK_CUR) base = view->position;
  if (whence == SEEK_END) base = static_cast<sf_count_t>(view->bytes.size());
  const sf_count_t target = base + offset;
  if (target < 0) return -1;
  view->position = target;
  return target;
}

sf_count_t ViewRead(void* out, sf_count_t count, void* user) {
  auto* view = static_cast<ByteView*>(user);
  const sf_count_t size = static_cast<sf_count_t>(view->bytes.size());
  const sf_count_t available = std::max<sf_count_t>(0, size - view->position);
  const sf_count_t n = std::min(count, available);
  if (n > 0) std::memcpy(out, view->bytes.data() + view->position, static_cast<size_t>(n));
  view->position += n;
  return n;
}

sf_count_t ViewWrite(const void*, sf_count_t, void*) { return 0; }

sf_count_t ViewTell(void* user) { return static_cast<ByteView*>(user)->position; }

// An unsigned integer of `width` bytes at `at` (the caller checked the range).
uint64_t ReadUnsigned(std::string_view bytes, size_t at, int width, bool big_endian) {
  uint64_t value = 0;
  for (int i = 0; i < width; ++i) {
    const uint64_t byte = static_cast<unsigned char>(bytes[at + static_cast<size_t>(i)]);
    value |= byte << (8 * (big_endian ? width - 1 - i : i));
  }
  return value;
}

// What the RIFF chunks say before libsndfile sees the bytes: whether they
// are RIFF/RIFX/RF64/BW64 WAVE at all, the encoding in the fmt chunk (the
// sub-format of WAVE_FORMAT_EXTENSIBLE), and where the data chunk's bytes
// start and how many it claims.
struct RiffLayout {
  bool is_wave = false;
  std::optional<uint64_t> format_tag;  // from the fmt chunk before the data
  std::optional<uint64_t> data_offset;
  std::optional<uint64_t> data_claimed_bytes;  // nullopt: "unknown" (streamed)
};

constexpr uint64_t kFormatPcm = 0x0001;
constexpr uint64_t kFormatFloat = 0x0003;
constexpr uint64_t kFormatExtensible = 0xFFFE;

RiffLayout ScanRiff(std::string_view bytes) {
  RiffLayout layout;
  if (bytes.size() < 12 || bytes.substr(8, 4) != "WAVE") return layout;
  const std::string_view magic = bytes.substr(0, 4);
  const bool big_endian = magic == "RIFX";
  const bool is_rf64 = magic == "RF64" || magic == "BW64";
  if (magic != "RIFF" && !big_endian && !is_rf64) return layout;
  layout.is_wave = true;

  // Walk the chunks up to the data: id (4 bytes), size (4), body padded to even.
  std::optional<uint64_t> rf64_data_bytes;  // from the ds64 chunk
  uint64_t at = 12;
  while (at + 8 <= bytes.size()) {
    const size_t body = static_cast<size_t>(at) + 8;
    const std::string_view id = bytes.substr(static_cast<size_t>(at), 4);
    const uint64_t size = ReadUnsigned(bytes, body - 4, 4, big_endian);
    const uint64_t held = std::min<uint64_t>(size, bytes.size() - body);
    if (is_rf64 && id == "ds64" && held >= 16) {
      rf64_data_bytes = ReadUnsigned(bytes, body + 8, 8, false);
    }
    if (id == "fmt " && held >= 2) {
      layout.format_tag = ReadUnsigned(bytes, body, 2, big_endian);
      if (*layout.format_tag == kFormatExtensible) {
        layout.format_tag =
            held >= 26 ? std::optional<uint64_t>(ReadUnsigned(bytes, body + 24, 2, big_endian))
                       : std::nullopt;
      }
    }
    if (id == "data") {
      layout.data_offset = body;
      // 0xFFFFFFFF: RF64's pointer to ds64, or a streaming writer's "unknown".
      if (size != 0xFFFFFFFFu) {
        layout.data_claimed_bytes = size;
      } else if (is_rf64) {
        layout.data_claimed_bytes = rf64_data_bytes;
      }
      return layout;
    }
    at += 8 + size + (size & 1);
  }
  return layout;
}

struct SndfileCloser {
  void operator()(SNDFILE* file) const { sf_close(file); }
};
using SndfileHandle = std::unique_ptr<SNDFILE, SndfileCloser>;

}  // namespace

AudioBuffer ReadWav(const std::filesystem::path& path) {
  const std::string name = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(name, 0, "cannot open the WAV file");
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw Error(name, 0, "read error");
  return ParseWav(bytes, name);
}

AudioBuffer ParseWav(std::string_view bytes, const std::string& name) {
  if (bytes.empty()) throw Error(name, 0, "the WAV file is empty");

  // The container and encoding, judged before libsndfile decodes anything:
  // its other decoders (MPEG, FLAC, Vorbis, ADPCM...) are not wanted here,
  // and libmpg123 prints to stderr on bad data.
  const RiffLayout layout = ScanRiff(bytes);
  if (!layout.is_wave) throw Error(name, 0, "not a WAV file (no RIFF/RF64 WAVE header)");
  if (!layout.format_tag) throw Error(name, 0, "not a WAV file libsndfile can read (no fmt chunk)");
  if (*layout.format_tag != kFormatPcm && *layout.format_tag != kFormatFloat) {
    throw Error(name, 0,
                fmt::format("WAV encoding 0x{:04x} is neither PCM nor float", *layout.format_tag));
  }

  // Truncation, which libsndfile forgives (see the top of this file).
  if (layout.data_offset && layout.data_claimed_bytes) {
    const uint64_t held = bytes.size() - std::min<uint64_t>(*layout.data_offset, bytes.size());
    if (*layout.data_claimed_bytes > held) {
      throw Error(name, 0,
                  fmt::format("truncated: the data chunk claims {} bytes, the file holds {}",
                              *layout.data_claimed_bytes, held));
    }
  }

  // Open: libsndfile reads the header itself; only WAV (RIFF, RF64 or WAVEX)
  // holding PCM or float is accepted, whatever else it could read.
  ByteView file{bytes};
  SF_VIRTUAL_IO io{ViewLength, ViewSeek, ViewRead, ViewWrite, ViewTell};
  SF_INFO info{};
  SndfileHandle handle(sf_open_virtual(&io, SFM_READ, &info, &file));
  if (!handle) {
    throw Error(name, 0,
                fmt::format("not a WAV file libsndfile can read ({})", sf_strerror(nullptr)));
  }
  const int container = info.format & SF_FORMAT_TYPEMASK;
  if (container != SF_FORMAT_WAV && container != SF_FORMAT_WAVEX && container != SF_FORMAT_RF64) {
    throw Error(name, 0, "not a WAV file (another audio container)");
  }
  const int encoding = info.format & SF_FORMAT_SUBMASK;
  if (encoding != SF_FORMAT_PCM_S8 && encoding != SF_FORMAT_PCM_U8 &&
      encoding != SF_FORMAT_PCM_16 && encoding != SF_FORMAT_PCM_24 &&
      encoding != SF_FORMAT_PCM_32 && encoding != SF_FORMAT_FLOAT && encoding != SF_FORMAT_DOUBLE) {
    throw Error(name, 0, "the WAV encoding is neither PCM nor float");
  }
  if (info.channels < 1 || info.channels > kMaxChannels) {
    throw Error(name, 0, fmt::format("{} channels (1 .. {} allowed)", info.channels, kMaxChannels));
  }
  if (info.samplerate < kMinSampleRate || info.samplerate > kMaxSampleRate) {
    throw Error(name, 0,
                fmt::format("sample rate {} Hz is implausible ({:g} .. {:g} Hz)", info.samplerate,
                            kMinSampleRate, kMaxSampleRate));
  }
  if (info.frames <= 0) throw Error(name, 0, "the WAV file has no samples");

  // Read interleaved, in blocks: the header's frame count is not trusted for
  // the allocation (a corrupt header may claim terabytes).
  const int channels = info.channels;
  std::vector<float> interleaved;
  std::vector<float> block(static_cast<size_t>(channels) * 4096);
  for (;;) {
    const sf_count_t got = sf_readf_float(handle.get(), block.data(), 4096);
    if (got <= 0) break;
    interleaved.insert(interleaved.end(), block.begin(),
                       block.begin() + static_cast<std::ptrdiff_t>(got * channels));
  }
  if (sf_error(handle.get()) != SF_ERR_NO_ERROR) {
    throw Error(name, 0, fmt::format("corrupt WAV data ({})", sf_strerror(handle.get())));
  }
  const int64_t frames = static_cast<int64_t>(interleaved.size()) / channels;
  if (frames == 0) throw Error(name, 0, "the WAV file has no samples (truncated?)");
  if (frames < info.frames) {
    throw Error(name, 0,
                fmt::format("truncated: the header promises {} frames, the file holds {}",
                            static_cast<int64_t>(info.frames), frames));
  }

  // De-interleave, refusing NaN and infinity (float WAV can hold them).
  AudioBuffer audio;
  audio.sample_rate = info.samplerate;
  audio.channels.assign(channels, std::vector<float>(static_cast<size_t>(frames)));
  for (int64_t n = 0; n < frames; ++n) {
    for (int c = 0; c < channels; ++c) {
      const float x = interleaved[static_cast<size_t>(n * channels + c)];
      if (!std::isfinite(x)) {
        throw Error(name, 0, fmt::format("sample {} of channel {} is not finite", n, c));
      }
      audio.channels[c][static_cast<size_t>(n)] = x;
    }
  }
  return audio;
}

void WriteWav(const AudioBuffer& audio, const std::filesystem::path& path) {
  // Check the buffer: a broken one is a bug of the caller.
  const int channels = audio.ChannelCount();
  const int64_t frames = audio.FrameCount();
  RASSL_CHECK_MSG(channels >= 1 && channels <= kMaxChannels, "channels = " << channels);
  RASSL_CHECK_MSG(std::isfinite(audio.sample_rate) && audio.sample_rate >= kMinSampleRate &&
                      audio.sample_rate <= kMaxSampleRate &&
                      audio.sample_rate == std::round(audio.sample_rate),
                  "sample rate " << audio.sample_rate);
  std::vector<float> interleaved(static_cast<size_t>(frames * channels));
  for (int c = 0; c < channels; ++c) {
    RASSL_CHECK_MSG(
        audio.FrameCount() == static_cast<int64_t>(audio.channels[c].size()),
        "channel " << c << " has " << audio.channels[c].size() << " samples, not " << frames);
    for (int64_t n = 0; n < frames; ++n) {
      const float x = audio.channels[c][static_cast<size_t>(n)];
      RASSL_CHECK_MSG(std::isfinite(x), "sample " << n << " of channel " << c << " is " << x);
      interleaved[static_cast<size_t>(n * channels + c)] = x;
    }
  }

  // Encode 32-bit float WAV into memory (WAVEX for more than two channels,
  // as the format expects a channel mask there).
  MemoryFile file;
  SF_VIRTUAL_IO io = MemoryIo();
  SF_INFO info{};
  info.samplerate = static_cast<int>(audio.sample_rate);
  info.channels = channels;
  info.format = (channels > 2 ? SF_FORMAT_WAVEX : SF_FORMAT_WAV) | SF_FORMAT_FLOAT;
  {
    SndfileHandle handle(sf_open_virtual(&io, SFM_WRITE, &info, &file));
    RASSL_CHECK_MSG(handle != nullptr, "libsndfile cannot encode: " << sf_strerror(nullptr));
    const sf_count_t written = sf_writef_float(handle.get(), interleaved.data(), frames);
    RASSL_CHECK_MSG(written == frames, "libsndfile wrote " << written << " of " << frames);
  }  // sf_close finalises the header sizes

  WriteFileAtomically(path, [&](std::ostream& out) {
    out.write(file.bytes.data(), static_cast<std::streamsize>(file.bytes.size()));
  });
}

}  // namespace rassl
