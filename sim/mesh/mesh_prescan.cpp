// The raw-text checks of mesh files before assimp reads them
// (sim/mesh/mesh_prescan.h). assimp 5.2.5 hides bad data (it merges NaN vertices
// away, clamps or reads past out-of-range indices, hangs on some broken
// headers), so OBJ, OFF, ASCII PLY and ASCII STL text is checked here first,
// naming the line and element of the first fault.
#include "sim/mesh/mesh_prescan.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "core/error.h"

namespace rassl::sim {

std::string LowerCase(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

// Text from a file made safe for a one-line message: at most 80 characters,
// anything but printable ASCII shown as '?'.
std::string Printable(std::string_view text) {
  std::string out(text.substr(0, 80));
  for (char& c : out) {
    if (c < 0x20 || c > 0x7e) c = '?';
  }
  return out;
}

std::string FormatVector(double x, double y, double z) {
  std::ostringstream out;
  out.precision(17);
  out << "(" << x << ", " << y << ", " << z << ")";
  return out.str();
}

namespace {

// A text file split into lines, each into whitespace-separated tokens, with
// '#' comments removed; `line` is 1-based.
struct TokenLine {
  long line = 0;
  std::vector<std::string_view> tokens;
};

std::vector<TokenLine> Tokenize(std::string_view text, bool hash_comments) {
  std::vector<TokenLine> lines;
  long number = 0;
  size_t start = 0;
  while (start <= text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(start, end - start);
    ++number;
    if (hash_comments) line = line.substr(0, std::min(line.size(), line.find('#')));
    TokenLine tokens{number, {}};
    size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
      size_t j = i;
      while (j < line.size() && !std::isspace(static_cast<unsigned char>(line[j]))) ++j;
      if (j > i) tokens.tokens.push_back(line.substr(i, j - i));
      i = j;
    }
    if (!tokens.tokens.empty()) lines.push_back(std::move(tokens));
    start = end + 1;
  }
  return lines;
}

// The number a token spells, as strtod reads it (so "nan", "inf", "1e999"
// come out non-finite, as a permissive reader would take them).
double ParseReal(std::string_view token) {
  const std::string s(token);
  return std::strtod(s.c_str(), nullptr);
}

// Refuses a vertex with a non-finite coordinate among its first three tokens.
void CheckFiniteTokens(const std::string& file, const TokenLine& line, size_t first,
                       const std::string& element) {
  for (size_t k = first; k < first + 3 && k < line.tokens.size(); ++k) {
    const double value = ParseReal(line.tokens[k]);
    if (!std::isfinite(value)) {
      throw Error(file, line.line,
                  element + " has a non-finite coordinate '" + Printable(line.tokens[k]) + "'");
    }
  }
}

// Whether a token is a plain decimal number, [+-]digits[.[digits]][(e|E)[+-]digits]:
// what assimp's OBJ reader parses correctly. It reads "0x1p3" as 0, fails on
// ".5", and takes "abc" for a face index gone wrong (and leaks on it), so
// such coordinates are refused first.
bool IsDecimal(std::string_view token) {
  size_t i = 0;
  auto digits = [&] {
    const size_t begin = i;
    while (i < token.size() && token[i] >= '0' && token[i] <= '9') ++i;
    return i - begin;
  };
  if (i < token.size() && (token[i] == '+' || token[i] == '-')) ++i;
  if (digits() == 0) return false;  // assimp misreads ".5"
  if (i < token.size() && token[i] == '.') {
    ++i;
    digits();
  }
  if (i < token.size() && (token[i] == 'e' || token[i] == 'E')) {
    ++i;
    if (i < token.size() && (token[i] == '+' || token[i] == '-')) ++i;
    if (digits() == 0) return false;
  }
  return i == token.size();
}

// OBJ is read here the way assimp 5.2's OBJ reader reads it, so that the
// two never disagree about which vertex a face names: each disagreement
// found so far (by fuzzing or by trying) was a silently wrong room or a leak
// inside assimp. The rules, each measured on assimp 5.2.5:
//   - a line ends at LF, CR or form feed; words are separated by spaces and
//     tabs only (a vertical tab is a space inside a face only, so
//     "usemtl floor\vf 1 3 4" was a material to one reader and a face to the
//     other, and assimp leaked: found by fuzzing);
//   - a line that starts with white space is skipped by assimp ("  v 1 0 0"
//     lost its vertex and shifted every index after it), so it is refused;
//   - a backslash joins lines, a UTF-8 byte-order mark hides the first
//     statement, "01" in a face is read as two indices: all refused;
//   - the first word is the statement, and assimp dispatches on its first
//     letter alone ("lf1!2 6" was a line element; found by fuzzing), so only
//     the statements rassl reads are accepted, each in its full form.
// The lines as TokenLine, numbered by LF.
std::vector<TokenLine> ObjLines(const std::string& file, std::string_view text) {
  if (text.substr(0, 3) == "\xEF\xBB\xBF") {
    throw Error(file, 1,
                "a UTF-8 byte-order mark: assimp skips the statement after it; save the file "
                "without one");
  }
  std::vector<TokenLine> lines;
  long number = 1;
  size_t start = 0;
  while (start <= text.size()) {
    size_t end = start;
    while (end < text.size() && text[end] != '\n' && text[end] != '\r' && text[end] != '\f') {
      const auto c = static_cast<unsigned char>(text[end]);
      if ((c < 0x20 && c != '\t') || c == 0x7f) {
        throw Error(file, number,
                    fmt::format("control character 0x{:02x}: an OBJ file is text", c));
      }
      if (c == '\\') {
        throw Error(file, number,
                    "a backslash: assimp joins lines at one (OBJ line continuation), which "
                    "rassl does not read; join the lines");
      }
      ++end;
    }
    std::string_view line = text.substr(start, end - start);
    line = line.substr(0, std::min(line.size(), line.find('#')));
    TokenLine tokens{number, {}};
    size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
      size_t j = i;
      while (j < line.size() && line[j] != ' ' && line[j] != '\t') ++j;
      if (j > i) tokens.tokens.push_back(line.substr(i, j - i));
      i = j;
    }
    if (!tokens.tokens.empty()) {
      if (line[0] == ' ' || line[0] == '\t') {
        throw Error(file, number,
                    "'" + Printable(tokens.tokens[0]) +
                        "' is indented: assimp skips a line that starts with white space");
      }
      lines.push_back(std::move(tokens));
    }
    if (end < text.size() && text[end] == '\n') ++number;
    start = end + 1;
  }
  return lines;
}

// A vertex reference "i", "i/t", "i//n" or "i/t/n", each index a whole
// integer without a sign other than '-' and without leading zeros (assimp
// reads "01" as two indices); an empty texture index is 0.
struct ObjReference {
  long vertex = 0;
  long texture = 0;
  long normal = 0;
};

std::optional<ObjReference> ParseObjReference(std::string_view token) {
  ObjReference reference;
  size_t i = 0;
  // The integer at i, or nullopt; LONG_MIN marks one beyond a long.
  const auto integer = [&]() -> std::optional<long> {
    const size_t start = i;
    if (i < token.size() && token[i] == '-') ++i;
    const size_t digits = i;
    while (i < token.size() && token[i] >= '0' && token[i] <= '9') ++i;
    if (i == digits || (token[digits] == '0' && i - digits > 1)) return std::nullopt;
    long value = 0;
    const auto result = std::from_chars(token.data() + start, token.data() + i, value);
    return result.ec == std::errc() ? value : std::numeric_limits<long>::min();
  };
  const std::optional<long> vertex = integer();
  if (!vertex) return std::nullopt;
  reference.vertex = *vertex;
  for (int part = 0; part < 2 && i < token.size(); ++part) {
    if (token[i] != '/') return std::nullopt;
    ++i;
    const bool empty = i < token.size() && token[i] == '/';
    // The texture index may be empty ("i//n"); the normal index may not.
    if (part == 0 && empty) continue;
    const std::optional<long> index = integer();
    if (!index) return std::nullopt;
    (part == 0 ? reference.texture : reference.normal) = *index;
  }
  if (i != token.size()) return std::nullopt;
  return reference;
}

// Counts of what an OBJ file defines: in the whole file (positive indices
// may name what comes later) and so far (relative indices count back).
struct ObjCounts {
  std::array<long, 3> total{};  // vertices, texture coordinates, normals
  std::array<long, 3> so_far{};
};

// Refuses a face, line or point whose references are malformed or out of range.
void CheckObjElement(const std::string& file, const TokenLine& line, const ObjCounts& counts,
                     long faces) {
  const std::string_view keyword = line.tokens[0];
  const std::string element = keyword == "f"   ? "face " + std::to_string(faces)
                              : keyword == "l" ? "line"
                                               : "point";
  // Fewer vertices than the element has corners: assimp 5.2 leaked on a
  // face of one vertex and a line of one (found by fuzzing,
  // tests/fuzz/corpus/mesh_loader/leak_obj_face_of_one_vertex.obj).
  const size_t corners = keyword == "f" ? 3 : keyword == "l" ? 2 : 1;
  if (line.tokens.size() - 1 < corners) {
    throw Error(file, line.line,
                element + " has " + std::to_string(line.tokens.size() - 1) + " vertices (" +
                    (keyword == "f"   ? "a face has at least 3"
                     : keyword == "l" ? "a line at least 2"
                                      : "a point at least 1") +
                    ")");
  }
  static constexpr std::array<const char*, 3> kWhat = {"vertex", "texture coordinate", "normal"};
  static constexpr std::array<const char*, 3> kHave = {"vertices", "texture coordinates",
                                                       "normals"};
  for (size_t k = 1; k < line.tokens.size(); ++k) {
    const std::optional<ObjReference> reference = ParseObjReference(line.tokens[k]);
    if (!reference) {
      throw Error(file, line.line,
                  "'" + Printable(line.tokens[k]) +
                      "' is not a vertex reference (i, i/t, i//n or i/t/n, no leading zeros)");
    }
    const std::array<long, 3> indices = {reference->vertex, reference->texture, reference->normal};
    for (size_t kind = 0; kind < 3; ++kind) {
      const long index = indices[kind];
      if (kind > 0 && index == 0) continue;  // not given
      const long resolved = index < 0 ? counts.so_far[kind] + 1 + index : index;
      if (index == 0 || index == std::numeric_limits<long>::min() || resolved < 1 ||
          resolved > counts.total[kind]) {
        const std::string shown = index == std::numeric_limits<long>::min()
                                      ? Printable(line.tokens[k])
                                      : std::to_string(index);
        throw Error(file, line.line,
                    element + ": " + kWhat[kind] + " index " + shown +
                        " is out of range (the file has " + std::to_string(counts.total[kind]) +
                        " " + kHave[kind] + ")");
      }
    }
  }
}

// Refuses a statement of `count` values outside [lo, hi] or one that is not a decimal.
void CheckObjValues(const std::string& file, const TokenLine& line, size_t lo, size_t hi,
                    const std::string& what) {
  const size_t values = line.tokens.size() - 1;
  if (values < lo || values > hi) {
    const std::string range =
        lo == hi ? std::to_string(lo) : std::to_string(lo) + " to " + std::to_string(hi);
    throw Error(file, line.line,
                what + " has " + std::to_string(values) + " values (assimp reads " + range + ")");
  }
  for (size_t k = 1; k < line.tokens.size(); ++k) {
    if (!IsDecimal(line.tokens[k])) {
      throw Error(
          file, line.line,
          what + " has a value '" + Printable(line.tokens[k]) + "' that is not a decimal number");
    }
  }
}

// OBJ: the statements rassl reads, each in the form assimp reads it (above).
void ScanObj(const std::string& file, std::string_view text) {
  const std::vector<TokenLine> lines = ObjLines(file, text);
  ObjCounts counts;
  for (const TokenLine& line : lines) {
    const std::string_view keyword = line.tokens[0];
    counts.total[0] += keyword == "v";
    counts.total[1] += keyword == "vt";
    counts.total[2] += keyword == "vn";
  }
  long faces = 0;
  for (const TokenLine& line : lines) {
    const std::string_view keyword = line.tokens[0];
    const size_t words = line.tokens.size() - 1;
    if (keyword == "v") {
      const long vertex = ++counts.so_far[0];
      const std::string what = "vertex " + std::to_string(vertex);
      CheckFiniteTokens(file, line, 1, what);
      if (words < 3) throw Error(file, line.line, what + " has fewer than three coordinates");
      // x y z, x y z w, or x y z r g b: assimp misreads other counts (a
      // vertex of five values, then two materials, leaked: found by fuzzing,
      // tests/fuzz/corpus/mesh_loader/leak_obj_vertex_of_five_values.obj).
      if (words != 3 && words != 4 && words != 6) {
        throw Error(file, line.line,
                    what + " has " + std::to_string(words) +
                        " values (an OBJ vertex is x y z, x y z w or x y z r g b)");
      }
      for (size_t k = 1; k < line.tokens.size(); ++k) {
        if (!IsDecimal(line.tokens[k])) {
          throw Error(file, line.line,
                      what + " has a coordinate '" + Printable(line.tokens[k]) +
                          "' that is not a decimal number");
        }
      }
    } else if (keyword == "vt") {
      CheckObjValues(file, line, 2, 3, "texture coordinate " + std::to_string(++counts.so_far[1]));
    } else if (keyword == "vn") {
      CheckObjValues(file, line, 3, 3, "normal " + std::to_string(++counts.so_far[2]));
    } else if (keyword == "vp") {
      CheckObjValues(file, line, 1, 3, "parameter-space vertex");
    } else if (keyword == "f" || keyword == "l" || keyword == "p") {
      faces += keyword == "f";
      CheckObjElement(file, line, counts, faces);
    } else if (keyword == "o" || keyword == "usemtl" || keyword == "mtllib") {
      if (words == 0) throw Error(file, line.line, "'" + std::string(keyword) + "' without a name");
    } else if (keyword == "s") {
      if (words != 1) {
        throw Error(file, line.line, "a smoothing group is 's' and one number or 'off'");
      }
    } else if (keyword != "g") {
      throw Error(file, line.line,
                  "'" + Printable(keyword) +
                      "' is not an OBJ statement rassl reads (v, vt, vn, vp, f, l, p, o, g, s, "
                      "usemtl, mtllib)");
    }
  }
}

// Whether a token is a whole decimal integer (no sign unless allowed).
std::optional<long> WholeInteger(std::string_view token) {
  long value = 0;
  const auto result = std::from_chars(token.data(), token.data() + token.size(), value);
  if (result.ec != std::errc() || result.ptr != token.data() + token.size()) return std::nullopt;
  return value;
}

// Whether a token is a whole number as strtod reads it.
bool IsNumber(std::string_view token) {
  const std::string s(token);
  char* end = nullptr;
  std::strtod(s.c_str(), &end);
  return !s.empty() && end == s.c_str() + s.size();
}

// Refuses a control character in a text mesh other than tab, line feed and
// the CR of a CR LF: assimp 5.2's OFF reader ends a line at a lone CR where
// the prescan read white space, and read out of bounds on the face line it
// cut short (found by fuzzing, tests/fuzz/corpus/mesh_loader/
// crash_off_lone_carriage_return.off).
void CheckPlainText(const std::string& file, std::string_view text, const std::string& format) {
  long line = 1;
  for (size_t i = 0; i < text.size(); ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c == '\n') ++line;
    const bool crlf = c == '\r' && i + 1 < text.size() && text[i + 1] == '\n';
    if ((c < 0x20 && c != '\t' && c != '\n' && !crlf) || c == 0x7f) {
      throw Error(
          file, line,
          fmt::format("control character 0x{:02x}: {} is text (a CR only before a LF)", c, format));
    }
  }
}

// OFF, strictly, because assimp 5.2's OFF reader clamps out-of-range indices
// and reads out of bounds on a face line shorter than its count (found by
// fuzzing): "OFF" (or COFF, NOFF, ...), the counts "nv nf [ne]", nv vertex
// lines of at least three finite numbers, nf face lines "n i0 .. in-1" with
// every index in range (trailing colour values allowed).
void ScanOff(const std::string& file, std::string_view text) {
  CheckPlainText(file, text, "an OFF file");
  const std::vector<TokenLine> lines = Tokenize(text, true);
  const auto fail = [&](long line, const std::string& message) {
    throw Error(file, line, "corrupt OFF: " + message);
  };
  if (lines.empty()) fail(0, "no header");
  const std::string_view keyword = lines[0].tokens[0];
  if (keyword.size() < 3 || keyword.size() > 6 || keyword.substr(keyword.size() - 3) != "OFF") {
    fail(lines[0].line, "the first word is not OFF");
  }
  // The counts follow the keyword, on its line or the next.
  size_t row = 0;
  std::vector<std::string_view> counts(lines[0].tokens.begin() + 1, lines[0].tokens.end());
  if (counts.empty()) {
    if (lines.size() < 2) fail(lines[0].line, "no vertex and face counts");
    counts = lines[1].tokens;
    row = 1;
  }
  const long counts_line = lines[row].line;
  if (counts.size() < 2 || counts.size() > 3) fail(counts_line, "expected 'vertices faces edges'");
  const std::optional<long> num_vertices = WholeInteger(counts[0]);
  const std::optional<long> num_faces = WholeInteger(counts[1]);
  if (!num_vertices || !num_faces || *num_vertices < 0 || *num_faces < 0) {
    fail(counts_line, "the counts are not whole numbers");
  }
  const size_t first_vertex = row + 1;
  const size_t first_face = first_vertex + static_cast<size_t>(*num_vertices);
  if (static_cast<size_t>(*num_vertices) > lines.size() ||
      lines.size() - first_vertex < static_cast<size_t>(*num_vertices) + *num_faces) {
    fail(lines.back().line, "the file ends before its " + std::to_string(*num_vertices) +
                                " vertices and " + std::to_string(*num_faces) + " faces");
  }
  for (long v = 0; v < *num_vertices; ++v) {
    const TokenLine& line = lines[first_vertex + v];
    if (line.tokens.size() < 3 || !IsNumber(line.tokens[0]) || !IsNumber(line.tokens[1]) ||
        !IsNumber(line.tokens[2])) {
      fail(line.line, "vertex " + std::to_string(v) + " is not three numbers");
    }
    CheckFiniteTokens(file, line, 0, "vertex " + std::to_string(v));
  }
  for (long f = 0; f < *num_faces; ++f) {
    const TokenLine& line = lines[first_face + f];
    const std::optional<long> n = WholeInteger(line.tokens[0]);
    if (!n || *n < 1 || static_cast<size_t>(*n) + 1 > line.tokens.size()) {
      fail(line.line, "face " + std::to_string(f) + " does not list its vertex count of indices");
    }
    for (long k = 1; k <= *n; ++k) {
      const std::optional<long> index = WholeInteger(line.tokens[k]);
      if (!index || *index < 0 || *index >= *num_vertices) {
        throw Error(file, line.line,
                    "face " + std::to_string(f) + ": vertex index " + Printable(line.tokens[k]) +
                        " is out of range (the file has " + std::to_string(*num_vertices) +
                        " vertices)");
      }
    }
  }
}

// The byte size of a PLY scalar type, or 0 if the name is not one.
int PlyTypeSize(std::string_view type) {
  if (type == "char" || type == "uchar" || type == "int8" || type == "uint8") return 1;
  if (type == "short" || type == "ushort" || type == "int16" || type == "uint16") return 2;
  if (type == "int" || type == "uint" || type == "int32" || type == "uint32") return 4;
  if (type == "float" || type == "float32") return 4;
  if (type == "double" || type == "float64") return 8;
  return 0;
}

// Whether a PLY element or property name is a word: a letter or '_', then
// letters, digits, '_' or '-'. assimp 5.2 read "element 6666666666vertex 4"
// as a vertex element of 6666666666 and asked for 57 GB (found by fuzzing,
// tests/fuzz/corpus/mesh_loader/oom_ply_element_name_of_digits.ply).
bool IsPlyName(std::string_view name) {
  const auto letter = [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
  };
  if (name.empty() || !letter(name[0])) return false;
  return std::all_of(name.begin(), name.end(),
                     [&](char c) { return letter(c) || (c >= '0' && c <= '9') || c == '-'; });
}

// PLY, strictly, because assimp 5.2's PLY reader loops forever on an unknown
// header line or on binary data shorter than the header promises (measured).
// The header must be well formed; the data must hold every element the header
// declares; ASCII coordinates x/y/z must be finite and face vertex_indices
// (or vertex_index) in range. Binary coordinates are checked after assimp.
class PlyScanner {
 public:
  PlyScanner(const std::string& file, std::string_view bytes) : file_(file), bytes_(bytes) {}

  void Scan() {
    ReadHeader();
    if (format_ == "ascii") {
      ScanAscii();
    } else {
      ScanBinary();
    }
  }

 private:
  struct Property {
    std::string name;
    int size = 0;        // scalar, or a list's item
    int count_size = 0;  // > 0 for a list
  };
  struct Element {
    std::string name;
    unsigned long long count = 0;
    std::vector<Property> properties;
  };

  [[noreturn]] void Fail(long line, const std::string& message) const {
    throw Error(file_, line, "corrupt PLY: " + message);
  }

  void ReadHeader() {
    long line = 0;
    size_t at = 0;
    bool ended = false;
    while (!ended) {
      const size_t end = bytes_.find('\n', at);
      if (end == std::string_view::npos) Fail(line + 1, "no end_header");
      std::string_view text = bytes_.substr(at, end - at);
      if (!text.empty() && text.back() == '\r') text.remove_suffix(1);
      at = end + 1;
      ++line;
      // assimp 5.2 never returned on a header line that starts with a CR
      // (found by fuzzing, tests/fuzz/corpus/mesh_loader/
      // hang_ply_header_carriage_return.ply); CR LF line ends are read.
      for (const char c : text) {
        const auto u = static_cast<unsigned char>(c);
        if ((u < 0x20 && u != '\t') || u == 0x7f) {
          Fail(line, fmt::format("control character 0x{:02x} in the header", u));
        }
      }
      const std::vector<TokenLine> tokens = Tokenize(text, false);
      const std::vector<std::string_view> t =
          tokens.empty() ? std::vector<std::string_view>{} : tokens[0].tokens;
      if (line == 1) {
        if (t.size() != 1 || t[0] != "ply") Fail(line, "the first line is not 'ply'");
      } else if (t.empty() || t[0] == "comment" || t[0] == "obj_info") {
        continue;
      } else if (t[0] == "format" && t.size() == 3 && format_.empty()) {
        if (t[2] != "1.0") Fail(line, "format version '" + Printable(t[2]) + "' (PLY is 1.0)");
        format_ = std::string(t[1]);
        if (format_ != "ascii" && format_ != "binary_little_endian" &&
            format_ != "binary_big_endian") {
          Fail(line, "unknown format '" + Printable(format_) + "'");
        }
      } else if (t[0] == "element" && t.size() == 3) {
        if (!IsPlyName(t[1])) Fail(line, "element name '" + Printable(t[1]) + "'");
        unsigned long long count = 0;
        const auto r = std::from_chars(t[2].data(), t[2].data() + t[2].size(), count);
        if (r.ec != std::errc() || r.ptr != t[2].data() + t[2].size()) {
          Fail(line, "element count '" + Printable(t[2]) + "'");
        }
        elements_.push_back({std::string(t[1]), count, {}});
      } else if (t[0] == "property" && !elements_.empty() && t.size() == 3 &&
                 PlyTypeSize(t[1]) > 0 && IsPlyName(t[2])) {
        elements_.back().properties.push_back({std::string(t[2]), PlyTypeSize(t[1]), 0});
      } else if (t[0] == "property" && !elements_.empty() && t.size() == 5 && t[1] == "list" &&
                 PlyTypeSize(t[2]) > 0 && t[2] != "float" && t[2] != "float32" &&
                 t[2] != "double" && t[2] != "float64" && PlyTypeSize(t[3]) > 0 &&
                 IsPlyName(t[4])) {
        elements_.back().properties.push_back(
            {std::string(t[4]), PlyTypeSize(t[3]), PlyTypeSize(t[2])});
      } else if (t[0] == "end_header" && t.size() == 1) {
        ended = true;
      } else {
        Fail(line, "unexpected header line '" + Printable(text) + "'");
      }
    }
    if (format_.empty()) Fail(line, "no format line");
    data_ = at;
    header_lines_ = line;
  }

  unsigned long long VertexCount() const {
    for (const Element& e : elements_) {
      if (e.name == "vertex") return e.count;
    }
    return 0;
  }

  static bool IsIndexList(const Element& e, const Property& p) {
    return e.name == "face" && (p.name == "vertex_indices" || p.name == "vertex_index");
  }

  void CheckIndex(long line, unsigned long long face, double index) const {
    if (index < 0 || index >= static_cast<double>(VertexCount()) || index != std::floor(index)) {
      std::ostringstream message;
      message << "face " << face << ": vertex index " << index << " is out of range (the file has "
              << VertexCount() << " vertices)";
      throw Error(file_, line, message.str());
    }
  }

  void ScanAscii() {
    const std::vector<TokenLine> lines = Tokenize(bytes_.substr(data_), false);
    size_t row = 0;
    size_t column = 0;
    // The next token as a number, with its line; truncation is an error.
    const auto next = [&](std::string_view what) -> std::pair<double, long> {
      while (row < lines.size() && column >= lines[row].tokens.size()) {
        ++row;
        column = 0;
      }
      if (row >= lines.size()) Fail(0, "the data ends before " + std::string(what));
      const std::string_view token = lines[row].tokens[column++];
      const long line = header_lines_ + lines[row].line;
      const std::string s(token);
      char* end = nullptr;
      const double value = std::strtod(s.c_str(), &end);
      if (end != s.c_str() + s.size()) Fail(line, "'" + Printable(s) + "' is not a number");
      return {value, line};
    };
    for (const Element& e : elements_) {
      for (unsigned long long i = 0; i < e.count && !e.properties.empty(); ++i) {
        for (const Property& p : e.properties) {
          const std::string what = e.name + " " + std::to_string(i);
          if (p.count_size == 0) {
            const auto [value, line] = next(what);
            const bool coordinate = p.name == "x" || p.name == "y" || p.name == "z";
            if (e.name == "vertex" && coordinate && !std::isfinite(value)) {
              throw Error(file_, line,
                          "vertex " + std::to_string(i) + " has a non-finite coordinate " +
                              std::to_string(value));
            }
            continue;
          }
          const auto [n, n_line] = next(what);
          if (n < 0 || n != std::floor(n)) Fail(n_line, "list length " + std::to_string(n));
          for (double k = 0; k < n; ++k) {
            const auto [index, line] = next(what);
            if (IsIndexList(e, p)) CheckIndex(line, i, index);
          }
        }
      }
    }
  }

  // An unsigned integer of `size` bytes at `at`, in the file's byte order.
  unsigned long long ReadUnsigned(size_t at, int size) const {
    unsigned long long value = 0;
    for (int k = 0; k < size; ++k) {
      const int shift = format_ == "binary_little_endian" ? 8 * k : 8 * (size - 1 - k);
      value |= static_cast<unsigned long long>(static_cast<unsigned char>(bytes_[at + k])) << shift;
    }
    return value;
  }

  void ScanBinary() {
    size_t at = data_;
    for (const Element& e : elements_) {
      // Each instance takes at least one byte, so this loop ends within the file.
      for (unsigned long long i = 0; i < e.count && !e.properties.empty(); ++i) {
        for (const Property& p : e.properties) {
          const int head = p.count_size > 0 ? p.count_size : p.size;
          if (bytes_.size() - at < static_cast<size_t>(head)) {
            Fail(0, "the data ends in " + e.name + " " + std::to_string(i));
          }
          if (p.count_size == 0) {
            at += static_cast<size_t>(p.size);
            continue;
          }
          const unsigned long long n = ReadUnsigned(at, p.count_size);
          at += static_cast<size_t>(p.count_size);
          if (n > (bytes_.size() - at) / static_cast<size_t>(p.size)) {
            Fail(0, "the data ends in " + e.name + " " + std::to_string(i));
          }
          at += static_cast<size_t>(n) * static_cast<size_t>(p.size);
        }
      }
    }
  }

  const std::string& file_;
  std::string_view bytes_;
  std::string format_;
  std::vector<Element> elements_;
  size_t data_ = 0;
  long header_lines_ = 0;
};

// ASCII STL, strictly, because assimp 5.2's STL reader leaks memory on a
// malformed vertex line (found by fuzzing): "solid [name]", then facets of
// "facet normal x y z", "outer loop", three "vertex x y z" of finite
// numbers, "endloop", "endfacet", and "endsolid [name]"; several solids may
// follow one another.
void ScanAsciiStl(const std::string& file, std::string_view text) {
  CheckPlainText(file, text, "an ASCII STL file");
  const std::vector<TokenLine> lines = Tokenize(text, false);
  size_t row = 0;
  const auto fail = [&](const std::string& message) {
    const long line =
        row < lines.size() ? lines[row].line : (lines.empty() ? 0 : lines.back().line);
    throw Error(file, line, "corrupt ASCII STL: " + message);
  };
  // The current line's tokens if its first is `keyword` and it has `size` tokens (-1: any).
  const auto expect = [&](std::string_view keyword, int size) {
    if (row >= lines.size()) fail("the file ends where '" + std::string(keyword) + "' belongs");
    const std::vector<std::string_view>& t = lines[row].tokens;
    if (t[0] != keyword || (size >= 0 && t.size() != static_cast<size_t>(size))) {
      fail("expected '" + std::string(keyword) + "', found '" + Printable(t[0]) + "'");
    }
    return t;
  };
  long vertices = 0;
  while (row < lines.size()) {
    expect("solid", -1);
    ++row;
    while (row < lines.size() && lines[row].tokens[0] == "facet") {
      const std::vector<std::string_view> normal = expect("facet", 5);
      if (normal[1] != "normal" || !IsNumber(normal[2]) || !IsNumber(normal[3]) ||
          !IsNumber(normal[4])) {
        fail("expected 'facet normal x y z'");
      }
      ++row;
      const std::vector<std::string_view> loop = expect("outer", 2);
      if (loop[1] != "loop") fail("expected 'outer loop'");
      ++row;
      for (int k = 0; k < 3; ++k, ++row) {
        const std::vector<std::string_view> v = expect("vertex", 4);
        if (!IsNumber(v[1]) || !IsNumber(v[2]) || !IsNumber(v[3])) {
          fail("vertex " + std::to_string(vertices) + " is not three numbers");
        }
        CheckFiniteTokens(file, lines[row], 1, "vertex " + std::to_string(vertices));
        ++vertices;
      }
      expect("endloop", 1);
      ++row;
      expect("endfacet", 1);
      ++row;
    }
    expect("endsolid", -1);
    ++row;
  }
}

}  // namespace

void PrescanMeshText(const std::string& file, const std::string& extension, std::string_view text) {
  const std::string head = LowerCase(text.substr(0, 64));
  if (head.rfind("ply", 0) == 0 || extension == ".ply") {
    PlyScanner(file, text).Scan();
  } else if (extension == ".off" || head.rfind("off", 0) == 0 || head.rfind("coff", 0) == 0 ||
             head.rfind("noff", 0) == 0) {
    ScanOff(file, text);
  } else if (extension == ".obj") {
    ScanObj(file, text);
  } else if (head.find_first_not_of(" \t\r\n") != std::string::npos &&
             head.compare(head.find_first_not_of(" \t\r\n"), 5, "solid") == 0) {
    // assimp reads an STL as binary when its size is 84 + 50 x (its facet count).
    const bool binary =
        text.size() >= 84 &&
        text.size() ==
            84 + 50 * static_cast<size_t>(
                          static_cast<uint32_t>(static_cast<unsigned char>(text[80])) |
                          static_cast<uint32_t>(static_cast<unsigned char>(text[81])) << 8 |
                          static_cast<uint32_t>(static_cast<unsigned char>(text[82])) << 16 |
                          static_cast<uint32_t>(static_cast<unsigned char>(text[83])) << 24);
    if (!binary) ScanAsciiStl(file, text);
  }
}

}  // namespace rassl::sim
