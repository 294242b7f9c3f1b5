// WAV files (libsndfile behind core/formats/wav_io.cpp, the one file that includes
// sndfile.h): the recordings `rassl simulate` writes and `rassl doa` reads,
// and the source sounds a scenario may name.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "core/audio.h"

namespace rassl {

// Reads every channel of a WAV file (any PCM or float encoding libsndfile
// reads), as floats in [-1, 1] for PCM. Throws rassl::Error naming the file
// when it is missing, a folder or not a regular file, not a WAV file
// libsndfile can read, has a chunk whose id is garbage or whose size runs
// past the file (checked before libsndfile parses the header), is corrupt or
// truncated, has no samples, more than 64 channels, more than
// kMaxAudioSamples samples, an implausible sample rate (outside 1 kHz ..
// 768 kHz), or a non-finite sample.
AudioBuffer ReadWav(const std::filesystem::path& path);

// The same from the bytes of a WAV file in memory (what ReadWav does once it
// has read the file, and what the fuzzer drives); `name` is used in messages.
AudioBuffer ParseWav(std::string_view bytes, const std::string& name);

// Writes 32-bit float WAV atomically (a temporary name, renamed at the end:
// a failure leaves what was there). Checks (aborts) that the buffer is valid:
// at least one channel, equal lengths, finite samples, a positive rate.
void WriteWav(const AudioBuffer& audio, const std::filesystem::path& path);

}  // namespace rassl
