// Input files: the check every reader makes before it opens one, and a whole
// file's bytes, for the readers that parse from memory (WAV, OctoMap).
#pragma once

#include <cstdint>
#include <filesystem>
#include <istream>
#include <memory>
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

// A stream's bytes, in a buffer the read fills without zeroing it first
// (std::string's resize writes every byte before the read writes it again:
// on a 30 s, 8-channel float recording, 15 MB, that was 10 ms of the 0.63 s
// `rassl doa` took).
class FileBytes {
 public:
  std::string_view view() const { return {data_.get(), size_}; }
  size_t size() const { return size_; }

 private:
  friend FileBytes ReadStreamBytes(std::istream& in, uintmax_t expected);
  std::unique_ptr<char[]> data_;
  size_t size_ = 0;
};

// The rest of `in`'s bytes. `expected` (the file's size, where known) is read
// in one call into a buffer of that size, then whatever more there is in
// blocks. A character at a time through istreambuf_iterator, with the
// string's growth, is slower: a 15 MB recording took 50-120 ms that way on
// the shared 2-core machine, 1-60 ms in one read (most of which is the
// first touch of the buffer's pages). Throws nothing itself but
// std::bad_alloc; the caller checks in.bad().
FileBytes ReadStreamBytes(std::istream& in, uintmax_t expected = 0);

}  // namespace rassl
