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
// other containers and encodings before libsndfile decodes them, and any
// chunk whose id is garbage or whose size runs past the file (or, inside a
// LIST, past the LIST): libsndfile 1.2.0 loops forever on some such headers
// (issue 11; tests/fuzz/corpus/wav_reader/hang_list_garbage.wav).
#include "core/formats/wav_io.h"

#include <fmt/format.h>
#include <sndfile.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/check.h"
#include "core/error.h"
#include "core/formats/atomic_file.h"
#include "core/formats/input_file.h"

namespace rassl {
namespace {

// Limits of what a recording may be (shared/spec/bad-input.md: refuse the
// implausible instead of allocating for it).
constexpr int kMaxChannels = kMaxAudioChannels;
constexpr double kMinSampleRate = kMinAudioSampleRate;
constexpr double kMaxSampleRate = kMaxAudioSampleRate;
// The largest file ReadWav takes into memory: kMaxAudioSamples samples of 8
// bytes (64-bit float WAV) and a header of up to 1 MiB.
constexpr uintmax_t kMaxWavFileBytes = uintmax_t{kMaxAudioSamples} * 8 + (uintmax_t{1} << 20);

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
  std::optional<uint64_t> format_tag;  // from the fmt chunk before the data
  std::optional<uint64_t> data_offset;
  std::optional<uint64_t> data_claimed_bytes;  // nullopt: "unknown" (streamed)
};

constexpr uint64_t kFormatPcm = 0x0001;
constexpr uint64_t kFormatFloat = 0x0003;
constexpr uint64_t kFormatExtensible = 0xFFFE;
constexpr uint64_t kUnknownSize = 0xFFFFFFFFu;  // RF64's pointer to ds64, or "streamed"

// A chunk id is four printable ASCII characters ("fmt ", "LIST"); anything
// else is garbage where a chunk should start.
bool IsChunkId(std::string_view id) {
  return std::all_of(id.begin(), id.end(), [](char c) { return c >= 0x20 && c <= 0x7E; });
}

std::string Printable(std::string_view id) {
  std::string out;
  for (char c : id) {
    const auto byte = static_cast<unsigned char>(c);
    out += byte >= 0x20 && byte <= 0x7E ? std::string(1, c) : fmt::format("\\x{:02x}", byte);
  }
  return out;
}

// The sub-chunks of a LIST body (after its 4-byte list type) must tile it:
// each an id and a size that fits inside the LIST. libsndfile parses them
// with sizes it does not bound, and loops forever on some garbage (a
// 234-byte file, tests/fuzz/corpus/wav_reader/hang_list_garbage.wav).
void CheckListBody(std::string_view bytes, uint64_t body, uint64_t size, bool big_endian,
                   const std::string& name) {
  if (size < 4 || !IsChunkId(bytes.substr(body, 4))) {
    throw Error(name, 0, fmt::format("the LIST chunk at byte {} has no list type", body - 8));
  }
  const uint64_t end = body + size;
  uint64_t at = body + 4;
  while (at < end) {
    if (end - at < 8) {
      throw Error(name, 0,
                  fmt::format("the LIST chunk at byte {} ends inside a sub-chunk header "
                              "at byte {}",
                              body - 8, at));
    }
    const std::string_view id = bytes.substr(at, 4);
    if (!IsChunkId(id)) {
      throw Error(name, 0,
                  fmt::format("the LIST chunk at byte {} holds garbage at byte {} ('{}' "
                              "where a sub-chunk id should be)",
                              body - 8, at, Printable(id)));
    }
    const uint64_t sub = ReadUnsigned(bytes, at + 4, 4, big_endian);
    if (sub > end - at - 8) {
      throw Error(name, 0,
                  fmt::format("the LIST chunk at byte {}: its sub-chunk '{}' at byte {} "
                              "claims {} bytes, the LIST holds {} after it",
                              body - 8, Printable(id), at, sub, end - at - 8));
    }
    at += 8 + sub + (sub & 1);
  }
}

// Walks every chunk of the file, checking each size against the bytes that
// are there, before libsndfile parses any of them (shared/spec/bad-input.md:
// "a chunk whose size or content is garbage"). Throws rassl::Error naming the
// chunk and its byte offset.
RiffLayout WalkRiff(std::string_view bytes, const std::string& name) {
  if (bytes.size() < 12 || bytes.substr(8, 4) != "WAVE") {
    throw Error(name, 0, "not a WAV file (no RIFF/RF64 WAVE header)");
  }
  const std::string_view magic = bytes.substr(0, 4);
  const bool big_endian = magic == "RIFX";
  const bool is_rf64 = magic == "RF64" || magic == "BW64";
  if (magic != "RIFF" && !big_endian && !is_rf64) {
    throw Error(name, 0, "not a WAV file (no RIFF/RF64 WAVE header)");
  }

  // Chunks: id (4 bytes), size (4), body padded to an even length. A few
  // trailing bytes too short for a chunk header are tolerated, as is a
  // missing pad byte at the very end.
  RiffLayout layout;
  std::optional<uint64_t> rf64_data_bytes;  // from the ds64 chunk
  const uint64_t length = bytes.size();
  uint64_t at = 12;
  while (at + 8 <= length) {
    const std::string_view id = bytes.substr(at, 4);
    const uint64_t body = at + 8;
    const uint64_t size = ReadUnsigned(bytes, at + 4, 4, big_endian);
    if (!IsChunkId(id)) {
      throw Error(
          name, 0,
          fmt::format("garbage at byte {} ('{}' where a chunk id should be)", at, Printable(id)));
    }

    // The data chunk: its claimed size is checked against the bytes by the
    // caller (a truncated recording has a message of its own).
    if (id == "data") {
      if (layout.data_offset) {
        throw Error(name, 0, fmt::format("a second data chunk at byte {}", at));
      }
      if (!layout.format_tag) {
        throw Error(name, 0, "not a WAV file libsndfile can read (no fmt chunk before the data)");
      }
      layout.data_offset = body;
      if (size != kUnknownSize) {
        layout.data_claimed_bytes = size;
      } else if (is_rf64) {
        if (!rf64_data_bytes) throw Error(name, 0, "an RF64 file without a ds64 chunk");
        layout.data_claimed_bytes = rf64_data_bytes;
      }
      // A streamed data chunk of unknown size runs to the end of the file.
      if (!layout.data_claimed_bytes) return layout;
      const uint64_t claimed = *layout.data_claimed_bytes;
      if (claimed >= length - body) return layout;  // to the end (or truncated)
      at = body + claimed + (claimed & 1);
      continue;
    }

    // Any other chunk must fit in the file.
    if (size > length - body) {
      throw Error(name, 0,
                  fmt::format("the '{}' chunk at byte {} claims {} bytes, the file holds {} after "
                              "its header",
                              Printable(id), at, size, length - body));
    }
    if (is_rf64 && id == "ds64") {
      if (size < 24) throw Error(name, 0, fmt::format("the ds64 chunk has {} bytes, not 24", size));
      rf64_data_bytes = ReadUnsigned(bytes, body + 8, 8, false);
    }
    if (id == "fmt ") {
      if (layout.format_tag) throw Error(name, 0, fmt::format("a second fmt chunk at byte {}", at));
      if (size < 16) throw Error(name, 0, fmt::format("the fmt chunk has {} bytes, not 16", size));
      layout.format_tag = ReadUnsigned(bytes, body, 2, big_endian);
      if (*layout.format_tag == kFormatExtensible) {
        layout.format_tag =
            size >= 26 ? std::optional<uint64_t>(ReadUnsigned(bytes, body + 24, 2, big_endian))
                       : std::nullopt;
      }
      if (!layout.format_tag) {
        throw Error(name, 0, "the fmt chunk is WAVE_FORMAT_EXTENSIBLE without its sub-format");
      }
      // For PCM and float, its other fields must agree (libsndfile read 7
      // bits per sample as two frames of 0.1 s, and took a block align or
      // byte rate of 0: a hostile sweep); other encodings are refused below.
      if (*layout.format_tag == kFormatPcm || *layout.format_tag == kFormatFloat) {
        const uint64_t channels = ReadUnsigned(bytes, body + 2, 2, big_endian);
        const uint64_t rate = ReadUnsigned(bytes, body + 4, 4, big_endian);
        const uint64_t byte_rate = ReadUnsigned(bytes, body + 8, 4, big_endian);
        const uint64_t block_align = ReadUnsigned(bytes, body + 12, 2, big_endian);
        const uint64_t bits = ReadUnsigned(bytes, body + 14, 2, big_endian);
        if (bits != 8 && bits != 16 && bits != 24 && bits != 32 && bits != 64) {
          throw Error(
              name, 0,
              fmt::format("the fmt chunk says {} bits per sample (8, 16, 24, 32 or 64)", bits));
        }
        if (channels == 0 || block_align != channels * bits / 8) {
          throw Error(
              name, 0,
              fmt::format("the fmt chunk's block align {} is not its {} channels x {} bytes",
                          block_align, channels, bits / 8));
        }
        if (byte_rate != rate * block_align) {
          throw Error(name, 0,
                      fmt::format("the fmt chunk's byte rate {} is not its rate {} Hz x {} bytes",
                                  byte_rate, rate, block_align));
        }
      }
    }
    if (id == "LIST") CheckListBody(bytes, body, size, big_endian, name);
    at = body + size + (size & 1);
  }
  if (!layout.format_tag) throw Error(name, 0, "not a WAV file libsndfile can read (no fmt chunk)");
  if (!layout.data_offset)
    throw Error(name, 0, "not a WAV file libsndfile can read (no data chunk)");
  return layout;
}

struct SndfileCloser {
  void operator()(SNDFILE* file) const { sf_close(file); }
};
using SndfileHandle = std::unique_ptr<SNDFILE, SndfileCloser>;

}  // namespace

AudioBuffer ReadWav(const std::filesystem::path& path) {
  const std::string name = path.string();
  // A folder or a device opens as a stream and fails only when read, with a
  // stream error that names no file: refuse anything but a regular file first.
  std::error_code error;
  const std::filesystem::file_status status = std::filesystem::status(path, error);
  if (!std::filesystem::exists(status)) throw Error(name, 0, "cannot open the WAV file (missing)");
  if (std::filesystem::is_directory(status)) throw Error(name, 0, "is a folder, not a WAV file");
  if (!std::filesystem::is_regular_file(status)) {
    throw Error(name, 0, "is not a regular file (a device or a FIFO?), not a WAV file");
  }
  const uintmax_t size = std::filesystem::file_size(path, error);
  if (!error && size > kMaxWavFileBytes) {
    throw Error(name, 0,
                fmt::format("{} bytes: larger than a WAV file may be ({} bytes, {} samples)", size,
                            kMaxWavFileBytes, kMaxAudioSamples));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(name, 0, "cannot open the WAV file");
  std::string bytes;
  try {
    bytes = ReadStreamBytes(in, error ? 0 : size);
  } catch (const std::exception& e) {
    throw Error(name, 0, std::string("read error: ") + e.what());
  }
  if (in.bad()) throw Error(name, 0, "read error");
  return ParseWav(bytes, name);
}

AudioBuffer ParseWav(std::string_view bytes, const std::string& name) {
  if (bytes.empty()) throw Error(name, 0, "the WAV file is empty");

  // The chunks, walked with their sizes checked, and the container and
  // encoding, judged before libsndfile parses anything: its other decoders
  // (MPEG, FLAC, Vorbis, ADPCM...) are not wanted here, and libmpg123 prints
  // to stderr on bad data.
  const RiffLayout layout = WalkRiff(bytes, name);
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
  if (info.frames > kMaxAudioSamples / info.channels) {
    throw Error(name, 0,
                fmt::format("{} frames of {} channels: more than the {} samples a recording may "
                            "have",
                            static_cast<int64_t>(info.frames), info.channels, kMaxAudioSamples));
  }

  // Read in blocks, de-interleaved as they come, refusing NaN and infinity
  // (float WAV can hold them). The header's frame count is not trusted for
  // the allocation (a corrupt header may claim terabytes): what is reserved
  // is bounded by the bytes there are, one at least per sample. (Reading
  // all of it interleaved first, grown block by block, then copying it out
  // was a tenth of `rassl doa`'s time on a 30 s recording.)
  const int channels = info.channels;
  AudioBuffer audio;
  audio.sample_rate = info.samplerate;
  audio.channels.resize(channels);
  const uint64_t held_frames = bytes.size() / static_cast<uint64_t>(channels);
  const size_t reserved =
      static_cast<size_t>(std::min<uint64_t>(static_cast<uint64_t>(info.frames), held_frames));
  for (std::vector<float>& channel : audio.channels) channel.reserve(reserved);
  constexpr sf_count_t kBlockFrames = 4096;
  std::vector<float> block(static_cast<size_t>(channels) * kBlockFrames);
  int64_t frames = 0;
  for (;;) {
    const sf_count_t got = sf_readf_float(handle.get(), block.data(), kBlockFrames);
    if (got <= 0) break;
    for (sf_count_t n = 0; n < got; ++n) {
      for (int c = 0; c < channels; ++c) {
        const float x = block[static_cast<size_t>(n * channels + c)];
        if (!std::isfinite(x)) {
          throw Error(name, 0, fmt::format("sample {} of channel {} is not finite", frames + n, c));
        }
        audio.channels[c].push_back(x);
      }
    }
    frames += got;
  }
  if (sf_error(handle.get()) != SF_ERR_NO_ERROR) {
    throw Error(name, 0, fmt::format("corrupt WAV data ({})", sf_strerror(handle.get())));
  }
  if (frames == 0) throw Error(name, 0, "the WAV file has no samples (truncated?)");
  if (frames < info.frames) {
    throw Error(name, 0,
                fmt::format("truncated: the header promises {} frames, the file holds {}",
                            static_cast<int64_t>(info.frames), frames));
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
    // No PEAK chunk: it holds the wall-clock time of writing, so the same
    // seed would not give the same bytes.
    sf_command(handle.get(), SFC_SET_ADD_PEAK_CHUNK, nullptr, SF_FALSE);
    const sf_count_t written = sf_writef_float(handle.get(), interleaved.data(), frames);
    RASSL_CHECK_MSG(written == frames, "libsndfile wrote " << written << " of " << frames);
  }  // sf_close finalises the header sizes

  WriteFileAtomically(path, [&](std::ostream& out) {
    out.write(file.bytes.data(), static_cast<std::streamsize>(file.bytes.size()));
  });
}

}  // namespace rassl
