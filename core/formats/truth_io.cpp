#include "core/formats/truth_io.h"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "core/error.h"
#include "core/formats/input_file.h"
#include "core/formats/json_line_writer.h"

namespace rassl {
namespace {

using nlohmann::json;

// Readers of one field that name the key path in their error.
struct LineContext {
  const std::string& name;
  long line;
  [[noreturn]] void Fail(const std::string& key, const std::string& what) const {
    throw Error(name, line, key + ": " + what);
  }
};

const json& Field(const json& object, const char* key, const std::string& path,
                  const LineContext& context) {
  auto it = object.find(key);
  if (it == object.end()) context.Fail(path + key, "is missing");
  return *it;
}

double ReadNumber(const json& value, const std::string& path, const LineContext& context) {
  if (!value.is_number()) context.Fail(path, "is not a number");
  const double x = value.get<double>();
  if (!std::isfinite(x)) context.Fail(path, "is not finite");
  return x;
}

Eigen::Vector3d ReadVector(const json& value, const std::string& path, const LineContext& context) {
  if (!value.is_array() || value.size() != 3) context.Fail(path, "is not an array of 3 numbers");
  return {ReadNumber(value[0], path + "[0]", context), ReadNumber(value[1], path + "[1]", context),
          ReadNumber(value[2], path + "[2]", context)};
}

Pose ReadPose(const json& value, const std::string& path, const LineContext& context) {
  if (!value.is_object()) context.Fail(path, "is not an object");
  Pose pose;
  pose.position =
      ReadVector(Field(value, "position", path + ".", context), path + ".position", context);
  const json& q = Field(value, "orientation", path + ".", context);
  if (!q.is_array() || q.size() != 4)
    context.Fail(path + ".orientation", "is not [qw, qx, qy, qz]");
  Eigen::Quaterniond orientation(ReadNumber(q[0], path + ".orientation[0]", context),
                                 ReadNumber(q[1], path + ".orientation[1]", context),
                                 ReadNumber(q[2], path + ".orientation[2]", context),
                                 ReadNumber(q[3], path + ".orientation[3]", context));
  // stableNorm: huge or tiny finite components must not overflow or
  // underflow the norm (normalized() divides by norm(), which does).
  const double norm = orientation.coeffs().stableNorm();
  if (!(norm > 0.0)) context.Fail(path + ".orientation", "is zero");
  if (!std::isfinite(norm)) context.Fail(path + ".orientation", "is too large to normalise");
  pose.orientation.coeffs() = orientation.coeffs() / norm;
  return pose;
}

TruthFrame ParseFrame(const json& line, const LineContext& context) {
  if (!line.is_object()) context.Fail("line", "is not a JSON object");
  const json& schema = Field(line, "schema", "", context);
  if (!schema.is_string() || schema.get<std::string>() != kTruthSchema) {
    context.Fail("schema", std::string("is not \"") + kTruthSchema + "\"");
  }
  TruthFrame frame;
  const json& frame_index = Field(line, "frame", "", context);
  if (!frame_index.is_number_integer()) context.Fail("frame", "is not an integer");
  frame.frame = frame_index.get<int64_t>();
  frame.time = ReadNumber(Field(line, "time", "", context), "time", context);
  frame.world_T_array = ReadPose(Field(line, "array", "", context), "array", context);

  // Sources.
  const json& sources = Field(line, "sources", "", context);
  if (!sources.is_array()) context.Fail("sources", "is not an array");
  for (size_t i = 0; i < sources.size(); ++i) {
    const std::string path = "sources[" + std::to_string(i) + "]";
    const json& s = sources[i];
    if (!s.is_object()) context.Fail(path, "is not an object");
    SourceTruth source;
    const json& id = Field(s, "id", path + ".", context);
    if (!id.is_number_integer()) context.Fail(path + ".id", "is not an integer");
    source.id = id.get<int>();
    source.position =
        ReadVector(Field(s, "position", path + ".", context), path + ".position", context);
    const json& active = Field(s, "active", path + ".", context);
    if (!active.is_boolean()) context.Fail(path + ".active", "is not a boolean");
    source.active = active.get<bool>();
    frame.sources.push_back(source);
  }

  // Paths.
  const json& paths = Field(line, "paths", "", context);
  if (!paths.is_array()) context.Fail("paths", "is not an array");
  for (size_t i = 0; i < paths.size(); ++i) {
    const std::string path = "paths[" + std::to_string(i) + "]";
    const json& p = paths[i];
    if (!p.is_object()) context.Fail(path, "is not an object");
    PathTruth truth;
    const json& source = Field(p, "source", path + ".", context);
    const json& order = Field(p, "order", path + ".", context);
    if (!source.is_number_integer()) context.Fail(path + ".source", "is not an integer");
    if (!order.is_number_integer()) context.Fail(path + ".order", "is not an integer");
    truth.source = source.get<int>();
    truth.order = order.get<int>();
    truth.length = ReadNumber(Field(p, "length", path + ".", context), path + ".length", context);
    const json& points = Field(p, "points", path + ".", context);
    if (!points.is_array()) context.Fail(path + ".points", "is not an array");
    for (size_t k = 0; k < points.size(); ++k) {
      truth.points.push_back(
          ReadVector(points[k], path + ".points[" + std::to_string(k) + "]", context));
    }
    const json& surfaces = Field(p, "surfaces", path + ".", context);
    if (!surfaces.is_array()) context.Fail(path + ".surfaces", "is not an array");
    for (const json& surface : surfaces) {
      if (!surface.is_string()) context.Fail(path + ".surfaces", "holds a non-string");
      truth.surfaces.push_back(surface.get<std::string>());
    }
    truth.direction_array =
        ReadVector(Field(p, "direction", path + ".", context), path + ".direction", context);
    truth.energy = ReadNumber(Field(p, "energy", path + ".", context), path + ".energy", context);
    truth.delay = ReadNumber(Field(p, "delay", path + ".", context), path + ".delay", context);
    frame.paths.push_back(std::move(truth));
  }
  return frame;
}

}  // namespace

void WriteTruthLine(std::ostream& out, const TruthFrame& frame) {
  // Written straight as text (core/formats/json_line_writer.h): a path's keys,
  // and a source's, in the alphabetical order the file has always had; the
  // line's in the order of interfaces.md.
  // One writer per thread, its buffer kept from line to line.
  thread_local internal::JsonLineWriter w;
  w.Clear();
  w.Reserve(256 + 512 * frame.paths.size());  // a path of order 4 takes ~450 bytes
  w.BeginObject();
  w.StringField("schema", kTruthSchema);
  w.IntegerField("frame", frame.frame);
  w.NumberField("time", frame.time);
  const Eigen::Quaterniond& q = frame.world_T_array.orientation;
  w.Key("array");
  w.BeginObject();
  w.Key("orientation");
  w.BeginArray();
  for (const double c : {q.w(), q.x(), q.y(), q.z()}) w.Number(c);
  w.EndArray();
  w.VectorField("position", frame.world_T_array.position);
  w.EndObject();
  w.Key("sources");
  w.BeginArray();
  for (const SourceTruth& s : frame.sources) {
    w.BeginObject();
    w.BoolField("active", s.active);
    w.IntegerField("id", s.id);
    w.VectorField("position", s.position);
    w.EndObject();
  }
  w.EndArray();
  w.Key("paths");
  w.BeginArray();
  for (const PathTruth& p : frame.paths) {
    w.BeginObject();
    w.NumberField("delay", p.delay);
    w.VectorField("direction", p.direction_array);
    w.NumberField("energy", p.energy);
    w.NumberField("length", p.length);
    w.IntegerField("order", p.order);
    w.Key("points");
    w.BeginArray();
    for (const Eigen::Vector3d& point : p.points) w.Vector(point);
    w.EndArray();
    w.IntegerField("source", p.source);
    w.Key("surfaces");
    w.BeginArray();
    for (const std::string& surface : p.surfaces) w.String(surface);
    w.EndArray();
    w.EndObject();
  }
  w.EndArray();
  w.EndObject();
  out << w.text() << '\n';
}

std::vector<TruthFrame> ReadTruth(std::istream& in, const std::string& name) {
  std::vector<TruthFrame> frames;
  std::string text;
  long line_number = 0;
  while (std::getline(in, text)) {
    ++line_number;
    if (text.find_first_not_of(" \t\r") == std::string::npos) continue;
    const LineContext context{name, line_number};
    json line = json::parse(text, nullptr, /*allow_exceptions=*/false);
    if (line.is_discarded()) context.Fail("line", "is not JSON");
    frames.push_back(ParseFrame(line, context));
  }
  return frames;
}

std::vector<TruthFrame> ReadTruthFile(const std::filesystem::path& path) {
  CheckInputFile(path, "a truth file");
  std::ifstream in(path);
  if (!in) throw Error(path.string(), 0, "cannot open");
  return ReadTruth(in, path.string());
}

}  // namespace rassl
