// rassl's one error type for bad input: files, keys, values, options. It is
// thrown only from load/parse functions and carries the place (file, line,
// column where known) so a user can find the fault. Broken invariants are not
// errors: they abort through the checks in core/check.h.
#pragma once

#include <stdexcept>
#include <string>

namespace rassl {

class Error : public std::runtime_error {
 public:
  // A message with no place (for example a bad command-line option value).
  explicit Error(const std::string& message) : std::runtime_error(message) {}

  // "file:line:column: message"; line/column 0 means unknown and is omitted.
  Error(const std::string& file, long line, const std::string& message, long column = 0)
      : std::runtime_error(FormatPlace(file, line, column) + message),
        file_(file),
        line_(line),
        column_(column) {}

  const std::string& file() const { return file_; }
  long line() const { return line_; }
  long column() const { return column_; }

 private:
  static std::string FormatPlace(const std::string& file, long line, long column) {
    // Appended piece by piece: GCC 12 warns (-Wrestrict, falsely) on the
    // inlined temporaries of `place + ":" + ...`.
    std::string place = file;
    if (line > 0) place.append(":").append(std::to_string(line));
    if (line > 0 && column > 0) place.append(":").append(std::to_string(column));
    if (!place.empty()) place.append(": ");
    return place;
  }

  std::string file_;
  long line_ = 0;
  long column_ = 0;
};

// Refuses a bad option value of a library call as the command line names it:
// "--option: what". For the checks of option structs (core/odas/).
inline void RequireOption(bool ok, const char* option, const std::string& what) {
  if (!ok) throw Error(std::string("--") + option, 0, what);
}

}  // namespace rassl
