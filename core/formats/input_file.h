// Input files: the check every reader makes before it opens one, and a whole
// file's bytes, for the readers that parse from memory (WAV, OctoMap).
#pragma once

#include <cstdint>
#include <filesystem>
#include <istream>
#include <string>
#include <string_view>

namespace rassl {

// Refuses (rassl::Error naming the path) an input that is missing, a folder,
// or not a regular file. A FIFO blocks its reader until something writes to
// it, forever if nothing does (a hostile sweep found nine readers waiting so),
// and a device may never end; a stream is given as "-" instead, which the
// readers that take one read from standard input (`- < fifo` reads a FIFO).
// `what` names the file's kind in the messages: "a scenario file".
void CheckInputFile(const std::filesystem::path& path, std::string_view what);

// The rest of `in`'s bytes. `expected` (the file's size, where known) is read
// in one call into a string of that size, then whatever more there is in
// blocks. A character at a time through istreambuf_iterator, with the
// string's growth, is slower: a 15 MB recording took 50-120 ms that way on
// the shared 2-core machine, 1-60 ms in one read (most of which is the
// first touch of the string's pages). Throws nothing itself; the caller
// checks in.bad().
std::string ReadStreamBytes(std::istream& in, uintmax_t expected = 0);

}  // namespace rassl
