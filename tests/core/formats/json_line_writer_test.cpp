// The DOM-free JSON writer of truth.jsonl and observations.jsonl: what it
// writes must read back as the same values (and where nlohmann's text is
// unambiguous, be that text), and the two lines must round-trip.
#include "core/formats/json_line_writer.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "core/formats/observation_io.h"
#include "core/formats/truth_io.h"

namespace rassl::internal {
namespace {

std::string NumberText(double value) {
  JsonLineWriter w;
  w.Number(value);
  return std::string(w.text());
}

uint64_t Bits(double value) {
  uint64_t bits = 0;
  std::memcpy(&bits, &value, sizeof bits);
  return bits;
}

TEST(JsonLineWriter, NumbersAreWrittenAsNlohmannWritesThem) {
  for (const double value : {0.0, -0.0, 1.0, -3.0, 0.1, 0.5, 123.456, 1e-5, 1.5e-4, 0.0001, 1e20,
                             -2.5e-300, 343.0, 1e-320, 6.02214076e23}) {
    EXPECT_EQ(NumberText(value), nlohmann::json(value).dump()) << value;
  }
  EXPECT_EQ(NumberText(std::numeric_limits<double>::quiet_NaN()), "null");
  EXPECT_EQ(NumberText(std::numeric_limits<double>::infinity()), "null");
}

// Finite doubles of 200 k draws: every other one of random bits (every
// exponent, subnormals included), the rest of random magnitude up to
// 10^max_power, a tenth of those whole.
std::vector<double> RandomDoubles(uint64_t seed, int max_power) {
  std::mt19937_64 random(seed);
  std::uniform_int_distribution<uint64_t> any_bits;
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-max_power, max_power);
  std::vector<double> values;
  for (int i = 0; i < 200000; ++i) {
    double value = 0.0;
    if (i % 2 == 0) {
      const uint64_t bits = any_bits(random);
      std::memcpy(&value, &bits, sizeof value);
    } else {
      value = unit(random) * std::pow(10.0, exponent(random));
      if (i % 10 == 1) value = std::round(value);  // whole numbers
    }
    if (std::isfinite(value)) values.push_back(value);
  }
  return values;
}

TEST(JsonLineWriter, EveryDoubleReadsBackBitForBitAsAFloat) {
  for (const double value : RandomDoubles(20261216, 310)) {
    const std::string text = NumberText(value);
    const nlohmann::json parsed = nlohmann::json::parse(text);
    ASSERT_TRUE(parsed.is_number_float()) << text;
    ASSERT_EQ(Bits(parsed.get<double>()), Bits(value)) << text;
  }
}

// The texts of the lines shipped before the writer laid out its own digits
// (fmt's "{}", then ".0" after a whole number): outputs stay the same bytes.
std::string FmtText(double value) {
  std::string text = fmt::format("{}", value);
  if (text.find_first_of(".e") == std::string::npos) text += ".0";
  return text;
}

TEST(JsonLineWriter, NumbersAreTheTextsFmtWrites) {
  for (const double value :
       {0.0, -0.0, 1.0, 0.1, 1e-4, 9.999e-5, 1e-5, 1e15, 9999999999999998.0, 1e16, 1.5e16, 1e100,
        -1e-100, 123456789.125, 5e-324, std::numeric_limits<double>::max(),
        std::numeric_limits<double>::min(), 0.30000000000000004}) {
    EXPECT_EQ(NumberText(value), FmtText(value)) << value;
  }
  for (const double value : RandomDoubles(20261222, 20)) {
    ASSERT_EQ(NumberText(value), FmtText(value)) << Bits(value);
  }
}

TEST(JsonLineWriter, NestingPutsCommasOnlyBetweenValues) {
  JsonLineWriter w;
  w.BeginObject();
  w.Key("a");
  w.BeginArray();
  w.EndArray();
  w.Key("b");
  w.BeginObject();
  w.EndObject();
  w.Key("c");
  w.BeginArray();
  w.Integer(-7);
  w.Bool(true);
  w.BeginArray();
  w.Bool(false);
  w.EndArray();
  w.Vector(Eigen::Vector3d(1.0, 0.5, -2.0));
  w.EndArray();
  w.Key("d");
  w.Integer(std::numeric_limits<int64_t>::max());
  w.EndObject();
  EXPECT_EQ(w.text(),
            R"({"a":[],"b":{},"c":[-7,true,[false],[1.0,0.5,-2.0]],"d":9223372036854775807})");
}

TEST(JsonLineWriter, StringsAreEscapedAsNlohmannEscapesThemAndMustBeUtf8) {
  for (const std::string& s :
       {std::string("wall"), std::string("quote \" and \\ backslash"),
        std::string("tab\tnew\nline\x01"), std::string("b\xC3\xA9ton"), std::string()}) {
    JsonLineWriter w;
    w.String(s);
    EXPECT_EQ(w.text(), nlohmann::json(s).dump());
  }
  JsonLineWriter w;
  EXPECT_THROW(w.String("\xFF\xFE"), nlohmann::json::type_error);
}

TEST(JsonLineWriter, ATruthLineReadsBackAsTheFrameWritten) {
  TruthFrame frame;
  frame.frame = 41;
  frame.time = 10.25;
  frame.world_T_array.position = Eigen::Vector3d(1.0, 2.5, 0.6);
  frame.world_T_array.orientation = Eigen::Quaterniond(0.5, 0.5, -0.5, 0.5);
  frame.sources.push_back({0, Eigen::Vector3d(3.0, 1.0 / 3.0, 1.2), true});
  frame.sources.push_back({1, Eigen::Vector3d(-1.0, 0.0, 2.0), false});
  PathTruth direct;
  direct.source = 0;
  direct.order = 0;
  direct.length = 2.2360679774997898;
  direct.points = {frame.world_T_array.position, frame.sources[0].position};
  direct.direction_array = Eigen::Vector3d(0.6, 0.8, 0.0);
  direct.energy = 1.25e-3;
  direct.delay = 0.0;
  PathTruth bounce = direct;
  bounce.order = 1;
  bounce.points.insert(bounce.points.begin() + 1, Eigen::Vector3d(0.0, 1.0, 1e-17));
  bounce.surfaces = {"floor \"oak\""};
  bounce.delay = 3.1e-3;
  frame.paths = {direct, bounce};

  std::stringstream text;
  WriteTruthLine(text, frame);
  WriteTruthLine(text, frame);
  const std::vector<TruthFrame> read = ReadTruth(text, "truth.jsonl");
  ASSERT_EQ(read.size(), 2u);
  const TruthFrame& back = read[1];
  EXPECT_EQ(back.frame, 41);
  EXPECT_EQ(back.time, 10.25);
  EXPECT_EQ(back.world_T_array.position, frame.world_T_array.position);
  EXPECT_EQ(back.world_T_array.orientation.coeffs(), frame.world_T_array.orientation.coeffs());
  ASSERT_EQ(back.sources.size(), 2u);
  EXPECT_EQ(back.sources[0].position, frame.sources[0].position);
  EXPECT_TRUE(back.sources[0].active);
  EXPECT_EQ(back.sources[1].id, 1);
  EXPECT_FALSE(back.sources[1].active);
  ASSERT_EQ(back.paths.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(back.paths[i].order, frame.paths[i].order);
    EXPECT_EQ(back.paths[i].length, frame.paths[i].length);
    EXPECT_EQ(back.paths[i].energy, frame.paths[i].energy);
    EXPECT_EQ(back.paths[i].delay, frame.paths[i].delay);
    EXPECT_EQ(back.paths[i].points, frame.paths[i].points);
    EXPECT_EQ(back.paths[i].surfaces, frame.paths[i].surfaces);
  }
  // The line is one JSON object with the keys of interfaces.md, in order.
  std::string first;
  text.clear();
  text.seekg(0);
  std::getline(text, first);
  const nlohmann::ordered_json line = nlohmann::ordered_json::parse(first);
  std::string keys;
  for (const auto& [key, value] : line.items()) keys += key + " ";
  EXPECT_EQ(keys, "schema frame time array sources paths ");
}

TEST(JsonLineWriter, AnObservationLineReadsBackWithItsOptionalFields) {
  Observation o;
  o.frame = 3;
  o.time = 0.75;
  o.world_T_array.position = Eigen::Vector3d(1.0, 2.0, 0.6);
  Signal s;
  s.direction_array = Eigen::Vector3d(0.0, 0.0, 1.0);
  s.energy = 0.5;
  s.frequency = 3150.0;
  o.signals.push_back(s);
  s.direction_array = Eigen::Vector3d(0.6, -0.8, 0.0);
  s.delay = 1.5e-3;
  s.direction_std_deg = 2.0;
  o.signals.push_back(s);
  std::stringstream text;
  WriteObservationLine(text, o);
  EXPECT_EQ(text.str().find("\"delay\""), text.str().rfind("\"delay\""));  // the second only
  ObservationReader reader(text, "obs.jsonl");
  const std::optional<Observation> back = reader.Next();
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->frame, 3);
  EXPECT_EQ(back->time, 0.75);
  ASSERT_EQ(back->signals.size(), 2u);
  EXPECT_FALSE(back->signals[0].delay.has_value());
  EXPECT_EQ(back->signals[1].direction_array, o.signals[1].direction_array);
  EXPECT_EQ(back->signals[1].delay, 1.5e-3);
  EXPECT_EQ(back->signals[1].direction_std_deg, 2.0);
  EXPECT_FALSE(reader.Next().has_value());
}

}  // namespace
}  // namespace rassl::internal
