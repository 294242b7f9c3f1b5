// A whole file's bytes, for the readers that parse from memory (WAV, OctoMap).
#pragma once

#include <cstdint>
#include <istream>
#include <string>

namespace rassl {

// The rest of `in`'s bytes. `expected` (the file's size, where known) is read
// in one call into a string of that size, then whatever more there is in
// blocks. A character at a time through istreambuf_iterator, with the
// string's growth, is slower: a 15 MB recording took 50-120 ms that way on
// the shared 2-core machine, 1-60 ms in one read (most of which is the
// first touch of the string's pages). Throws nothing itself; the caller
// checks in.bad().
std::string ReadStreamBytes(std::istream& in, uintmax_t expected = 0);

}  // namespace rassl
