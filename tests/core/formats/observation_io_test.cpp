#include "core/formats/observation_io.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <random>
#include <sstream>
#include <string>

#include "core/error.h"
#include "core/formats/estimate_io.h"

namespace rassl {
namespace {

using ::testing::HasSubstr;

// A valid line; the tests break one thing at a time by substitution.
const std::string kValid =
    R"({"schema": "rassl.observation/1", "frame": 0, "time": 0.0,)"
    R"( "array": {"position": [1.0, 2.0, 0.6], "orientation": [1, 0, 0, 0]},)"
    R"( "signals": [)"
    R"({"direction": [0.71, 0.70, 0.05], "energy": 0.82, "frequency": 3150.0},)"
    R"( {"direction": [0.60, 0.55, 0.58], "energy": 0.31, "frequency": 3150.0},)"
    R"( {"direction": [0.0, 0.0, 1.0], "energy": 0.1, "frequency": 500.0}]})";

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// Reads every line of `text` as obs.jsonl and returns the error message
// ("" if none was thrown).
std::string ReadError(const std::string& text) {
  std::istringstream in(text);
  ObservationReader reader(in, "obs.jsonl");
  try {
    while (reader.Next()) {
    }
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// The second line of a file whose first line is valid, so the line number is tested.
std::string SecondLineError(const std::string& second) {
  return ReadError(kValid + "\n" + second + "\n");
}

std::string Frame1(std::string line) {
  return Replace(std::move(line), R"("frame": 0)", R"("frame": 1)");
}

TEST(ObservationReader, ReadsTheInterfaceExample) {
  std::istringstream in(kValid + "\n");
  ObservationReader reader(in, "obs.jsonl");
  const auto observation = reader.Next();
  ASSERT_TRUE(observation);
  EXPECT_EQ(observation->frame, 0);
  EXPECT_EQ(observation->world_T_array.position, Eigen::Vector3d(1.0, 2.0, 0.6));
  ASSERT_EQ(observation->signals.size(), 3u);
  EXPECT_EQ(observation->signals[1].energy, 0.31);
  EXPECT_EQ(observation->signals[2].frequency, 500.0);
  EXPECT_EQ(reader.line(), 1);
  EXPECT_FALSE(reader.Next());
}

TEST(ObservationReader, NotJsonNamesFileAndLine) {
  EXPECT_THAT(SecondLineError(R"({"schema": "rassl.observation/1", "frame": 1,)"),
              HasSubstr("obs.jsonl:2: not JSON"));
  EXPECT_THAT(SecondLineError("[1, 2, 3]"),
              HasSubstr("obs.jsonl:2: the line must be a JSON object"));
}

TEST(ObservationReader, MissingRequiredKeyNamesTheKeyPath) {
  const std::string line = Frame1(kValid);
  const struct {
    std::string from, to, key;
  } cases[] = {
      {R"("schema": "rassl.observation/1", )", "", "schema"},
      {R"("frame": 1, )", "", "frame"},
      {R"("time": 0.0,)", "", "time"},
      {R"("position": [1.0, 2.0, 0.6], )", "", "array.position"},
      {R"(, "orientation": [1, 0, 0, 0])", "", "array.orientation"},
      {R"("direction": [0.60, 0.55, 0.58], )", "", "signals[1].direction"},
      {R"("energy": 0.1, )", "", "signals[2].energy"},
      {R"(, "frequency": 3150.0})", "}", "signals[0].frequency"},
  };
  for (const auto& c : cases) {
    EXPECT_THAT(SecondLineError(Replace(line, c.from, c.to)),
                HasSubstr("obs.jsonl:2: " + c.key + " is missing"))
        << c.from;
  }
  // The array and signals objects themselves.
  const std::string no_signals =
      R"({"schema": "rassl.observation/1", "frame": 1, "time": 0.0,)"
      R"( "array": {"position": [1, 2, 0.6], "orientation": [1, 0, 0, 0]}})";
  EXPECT_THAT(SecondLineError(no_signals), HasSubstr("obs.jsonl:2: signals is missing"));
  const std::string no_array =
      R"({"schema": "rassl.observation/1", "frame": 1, "time": 0.0, "signals": []})";
  EXPECT_THAT(SecondLineError(no_array), HasSubstr("obs.jsonl:2: array is missing"));
}

TEST(ObservationReader, WrongTypeNamesTheKeyPath) {
  const std::string line = Frame1(kValid);
  const struct {
    std::string from, to, message;
  } cases[] = {
      {R"("frame": 1)", R"("frame": "1")", "frame must be an integer"},
      {R"("frame": 1)", R"("frame": 1.5)", "frame must be an integer"},
      {R"("time": 0.0)", R"("time": "now")", "time must be a number"},
      {R"("schema": "rassl.observation/1")", R"("schema": 1)", "schema must be a string"},
      {R"("position": [1.0, 2.0, 0.6])", R"("position": [1.0, 2.0])",
       "array.position must be an array of 3"},
      {R"("orientation": [1, 0, 0, 0])", R"("orientation": [1, 0, 0, "x"])",
       "array.orientation must be an array of 4"},
      {R"("direction": [0.71, 0.70, 0.05])", R"("direction": "up")",
       "signals[0].direction must be an array of 3"},
      {R"("energy": 0.31)", R"("energy": null)", "signals[1].energy must be a number"},
      {R"("frequency": 500.0)", R"("frequency": [500])", "signals[2].frequency must be a number"},
  };
  for (const auto& c : cases) {
    EXPECT_THAT(SecondLineError(Replace(line, c.from, c.to)),
                HasSubstr("obs.jsonl:2: " + c.message))
        << c.to;
  }
  EXPECT_THAT(SecondLineError(Replace(line, R"("signals": [)", R"("signals": 3, "x": [)")),
              HasSubstr("obs.jsonl:2: signals must be an array"));
  EXPECT_THAT(SecondLineError(Replace(line, R"("array": {)", R"("array": 7, "y": {)")),
              HasSubstr("obs.jsonl:2: array must be an object"));
}

TEST(ObservationReader, DirectionZeroOrNotFiniteIsRefused) {
  const std::string line = Frame1(kValid);
  EXPECT_THAT(SecondLineError(Replace(line, "[0.60, 0.55, 0.58]", "[0, 0, 0]")),
              HasSubstr("obs.jsonl:2: signals[1].direction is zero"));
  // JSON has no NaN; a literal beyond the double range reads as infinity.
  EXPECT_THAT(SecondLineError(Replace(line, "[0.60, 0.55, 0.58]", "[1e999, 0.55, 0.58]")),
              HasSubstr("obs.jsonl:2: signals[1].direction is not finite"));
  EXPECT_THAT(SecondLineError(Replace(line, "[0.60, 0.55, 0.58]", "[NaN, 0.55, 0.58]")),
              HasSubstr("obs.jsonl:2: not JSON"));
  EXPECT_THAT(SecondLineError(Replace(line, "[0.60, 0.55, 0.58]", "[1.5e308, 1.5e308, 0]")),
              HasSubstr("obs.jsonl:2: signals[1].direction is too large to normalise"));
  // Huge or tiny but finite: a direction, normalised without overflow.
  for (const char* d : {"[1e200, 0, 0]", "[1e-200, 0, 0]"}) {
    std::istringstream in(Replace(kValid, "[0.60, 0.55, 0.58]", d) + "\n");
    ObservationReader reader(in, "obs.jsonl");
    const auto read = reader.Next();
    ASSERT_TRUE(read.has_value()) << d;
    EXPECT_NEAR(read->signals[1].direction_array.x(), 1.0, 1e-12) << d;
  }
}

TEST(ObservationReader, EnergyNotFiniteOrNotPositiveIsRefused) {
  const std::string line = Frame1(kValid);
  EXPECT_THAT(SecondLineError(Replace(line, R"("energy": 0.31)", R"("energy": 0)")),
              HasSubstr("obs.jsonl:2: signals[1].energy must be > 0"));
  EXPECT_THAT(SecondLineError(Replace(line, R"("energy": 0.31)", R"("energy": -2.5)")),
              HasSubstr("obs.jsonl:2: signals[1].energy must be > 0"));
  EXPECT_THAT(SecondLineError(Replace(line, R"("energy": 0.31)", R"("energy": -1e999)")),
              HasSubstr("obs.jsonl:2: signals[1].energy is not finite"));
}

TEST(ObservationReader, FrequencyNotFiniteOrNotPositiveIsRefused) {
  const std::string line = Frame1(kValid);
  EXPECT_THAT(SecondLineError(Replace(line, R"("frequency": 500.0)", R"("frequency": 0.0)")),
              HasSubstr("obs.jsonl:2: signals[2].frequency must be > 0"));
  EXPECT_THAT(SecondLineError(Replace(line, R"("frequency": 500.0)", R"("frequency": 1e400)")),
              HasSubstr("obs.jsonl:2: signals[2].frequency is not finite"));
}

TEST(ObservationReader, QuaternionZeroOrNotFiniteIsRefused) {
  const std::string line = Frame1(kValid);
  EXPECT_THAT(SecondLineError(Replace(line, "[1, 0, 0, 0]", "[0, 0, 0, 0]")),
              HasSubstr("obs.jsonl:2: array.orientation is zero"));
  EXPECT_THAT(SecondLineError(Replace(line, "[1, 0, 0, 0]", "[1, 0, 1e999, 0]")),
              HasSubstr("obs.jsonl:2: array.orientation is not finite"));
}

TEST(ObservationReader, PositionOrTimeNotFiniteIsRefused) {
  const std::string line = Frame1(kValid);
  EXPECT_THAT(SecondLineError(Replace(line, "[1.0, 2.0, 0.6]", "[1.0, 2e999, 0.6]")),
              HasSubstr("obs.jsonl:2: array.position is not finite"));
  EXPECT_THAT(SecondLineError(Replace(line, R"("time": 0.0)", R"("time": 1e999)")),
              HasSubstr("obs.jsonl:2: time is not finite"));
}

TEST(ObservationReader, OtherSchemaIsRefused) {
  EXPECT_THAT(
      SecondLineError(Replace(Frame1(kValid), "rassl.observation/1", "rassl.observation/2")),
      HasSubstr("obs.jsonl:2: schema must be \"rassl.observation/1\""));
}

TEST(ObservationReader, FrameNotIncreasingIsRefused) {
  EXPECT_THAT(SecondLineError(kValid), HasSubstr("obs.jsonl:2: frame must increase: 0 follows 0"));
}

TEST(ObservationReader, TimeGoingBackwardsIsRefused) {
  const std::string first = Replace(kValid, R"("time": 0.0)", R"("time": 2.0)");
  const std::string second = Replace(Frame1(kValid), R"("time": 0.0)", R"("time": 1.5)");
  EXPECT_THAT(ReadError(first + "\n" + second + "\n"),
              HasSubstr("obs.jsonl:2: time goes backwards"));
  // Equal times are allowed (non-decreasing).
  EXPECT_EQ(ReadError(kValid + "\n" + Frame1(kValid) + "\n"), "");
}

TEST(ObservationReader, UnknownKeysAndBlankLinesAreIgnored) {
  const std::string extra = Replace(
      Replace(kValid, R"("frame": 0,)", R"("frame": 0, "front_end": {"name": "manyears"},)"),
      R"("energy": 0.82,)", R"("energy": 0.82, "confidence": 0.9,)");
  std::istringstream in("\n" + extra + "\n\r\n");
  ObservationReader reader(in, "obs.jsonl");
  const auto observation = reader.Next();
  ASSERT_TRUE(observation);
  EXPECT_EQ(reader.line(), 2);
  EXPECT_EQ(observation->signals[0].energy, 0.82);
  EXPECT_FALSE(reader.Next());
}

TEST(ObservationReader, SilentFrameHasNoSignals) {
  const std::string silent = R"({"schema": "rassl.observation/1", "frame": 3, "time": 0.3,)"
                             R"( "array": {"position": [1, 2, 0.6], "orientation": [1, 0, 0, 0]},)"
                             R"( "signals": []})";
  std::istringstream in(silent);
  ObservationReader reader(in, "obs.jsonl");
  const auto observation = reader.Next();
  ASSERT_TRUE(observation);
  EXPECT_TRUE(observation->signals.empty());
}

TEST(ObservationReader, NormalisesDirectionsAndQuaternions) {
  const std::string line = Replace(Replace(kValid, "[0.0, 0.0, 1.0]", "[0.0, 0.0, 4.0]"),
                                   "[1, 0, 0, 0]", "[0, 0, 0, 3]");
  std::istringstream in(line);
  ObservationReader reader(in, "obs.jsonl");
  const auto observation = reader.Next();
  ASSERT_TRUE(observation);
  constexpr double kUnitTolerance = 1e-15;  // one rounding of the division
  for (const Signal& s : observation->signals) {
    EXPECT_NEAR(s.direction_array.norm(), 1.0, kUnitTolerance);
  }
  EXPECT_EQ(observation->signals[2].direction_array, Eigen::Vector3d(0, 0, 1));
  EXPECT_NEAR(observation->world_T_array.orientation.norm(), 1.0, kUnitTolerance);
  EXPECT_EQ(observation->world_T_array.orientation.z(), 1.0);
  // Components so large that norm() overflowed: refused as "zero" before (a
  // hostile sweep), the same rotation as [0, 0, 1, 1] now.
  std::istringstream huge(Replace(kValid, "[1, 0, 0, 0]", "[0, 0, 1e308, 1e308]"));
  ObservationReader huge_reader(huge, "obs.jsonl");
  const auto huge_observation = huge_reader.Next();
  ASSERT_TRUE(huge_observation);
  EXPECT_NEAR(huge_observation->world_T_array.orientation.y(), std::sqrt(0.5), kUnitTolerance);
  EXPECT_NEAR(huge_observation->world_T_array.orientation.z(), std::sqrt(0.5), kUnitTolerance);
}

TEST(ObservationReader, MissingFileIsAnError) {
  EXPECT_THROW(ObservationReader("/nonexistent/obs.jsonl"), Error);
}

// A line of kValid's shape with `count` signals.
std::string LineWithSignals(size_t count) {
  std::string signals;
  for (size_t i = 0; i < count; ++i) {
    signals += std::string(i ? "," : "") +
               R"({"direction": [0.6, 0.55, 0.58], "energy": 0.31, "frequency": 3150.0})";
  }
  return R"({"schema": "rassl.observation/1", "frame": 1, "time": 0.1,)"
         R"( "array": {"position": [1.0, 2.0, 0.6], "orientation": [1, 0, 0, 0]},)"
         R"( "signals": [)" +
         signals + "]}";
}

TEST(ObservationReader, CapSignalsPerFrameIsRefusedWithTheCapNamed) {
  // One frame of 1.4 million signals ran the localizer for more than 300 s
  // (issue 11). The cap itself is read.
  EXPECT_EQ(SecondLineError(LineWithSignals(kMaxSignalsPerFrame)), "");
  EXPECT_THAT(SecondLineError(LineWithSignals(kMaxSignalsPerFrame + 1)),
              HasSubstr("obs.jsonl:2: signals has 1025 entries, more than the 1024 a frame may "
                        "have"));
}

TEST(ObservationReader, CapLineLengthStopsReadingALongLine) {
  // A line twice the cap (40,000 signals, then padding): refused at the cap,
  // without parsing the line, and quickly (a bound on time, not a speed
  // measurement: the sanitizer build must pass it too).
  const std::string huge = LineWithSignals(40000) + std::string(8 << 20, ' ');
  const auto start = std::chrono::steady_clock::now();
  EXPECT_THAT(SecondLineError(huge),
              HasSubstr("obs.jsonl:2: the line is longer than 4194304 bytes (4 MiB)"));
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 5.0);
}

TEST(ObservationReader, MessageAHugeFrameNumberIsOutOfRangeNotAFraction) {
  const std::string line = Frame1(kValid);
  EXPECT_THAT(SecondLineError(Replace(line, R"("frame": 1)", R"("frame": 1e30)")),
              HasSubstr("obs.jsonl:2: frame is out of range: 1e+30"));
  EXPECT_THAT(SecondLineError(Replace(line, R"("frame": 1)", R"("frame": -1e30)")),
              HasSubstr("obs.jsonl:2: frame is out of range: -1e+30"));
  EXPECT_THAT(SecondLineError(Replace(line, R"("frame": 1)", R"("frame": 18446744073709551615)")),
              HasSubstr("obs.jsonl:2: frame is out of range"));
  EXPECT_THAT(SecondLineError(Replace(line, R"("frame": 1)", R"("frame": 1.5)")),
              HasSubstr("obs.jsonl:2: frame must be an integer, got a fraction (1.5)"));
}

TEST(ObservationReader, CapTimeBeyond1e12SecondsIsRefused) {
  // Frame times 1e154 s apart made the localizer's random walk NaN (a
  // SIGABRT, issue 11): such times are refused where they are read.
  const std::string line = Frame1(kValid);
  EXPECT_THAT(SecondLineError(Replace(line, R"("time": 0.0)", R"("time": 1e154)")),
              HasSubstr("obs.jsonl:2: time is out of range: 1e+154 s"));
  EXPECT_EQ(SecondLineError(Replace(line, R"("time": 0.0)", R"("time": 1e12)")), "");
}

TEST(ObservationReader, MessageAFolderIsNamed) {
  const auto folder = std::filesystem::temp_directory_path();
  try {
    ObservationReader reader(folder);
    reader.Next();
    FAIL() << "a folder was read";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr(folder.string() + ": is a folder"));
  }
}

TEST(ObservationIo, WriteThenReadRoundTripsEveryBit) {
  std::mt19937_64 rng(9);
  std::normal_distribution<double> normal(0.0, 3.0);
  std::uniform_real_distribution<double> positive(1e-9, 10.0);
  std::ostringstream out;
  std::vector<Observation> written;
  for (int f = 0; f < 20; ++f) {
    Observation o;
    o.frame = 2 * f + 1;
    o.time = 0.1 * f + positive(rng) * 1e-3;
    o.world_T_array.position = Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
    o.world_T_array.orientation =
        Eigen::Quaterniond(normal(rng), normal(rng), normal(rng), normal(rng)).normalized();
    for (int s = 0; s < f % 4; ++s) {
      o.signals.push_back({Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized(),
                           positive(rng), positive(rng) * 1e3});
    }
    WriteObservationLine(out, o);
    written.push_back(o);
  }
  std::istringstream in(out.str());
  ObservationReader reader(in, "round_trip.jsonl");
  for (const Observation& o : written) {
    const auto r = reader.Next();
    ASSERT_TRUE(r) << "frame " << o.frame;
    EXPECT_EQ(r->frame, o.frame);
    EXPECT_EQ(r->time, o.time);
    EXPECT_EQ(r->world_T_array.position, o.world_T_array.position);
    // The reader renormalises: a unit quaternion comes back within one rounding.
    EXPECT_NEAR(
        (r->world_T_array.orientation.coeffs() - o.world_T_array.orientation.coeffs()).norm(), 0.0,
        1e-15);
    ASSERT_EQ(r->signals.size(), o.signals.size());
    for (size_t s = 0; s < o.signals.size(); ++s) {
      EXPECT_NEAR((r->signals[s].direction_array - o.signals[s].direction_array).norm(), 0.0,
                  1e-15);
      EXPECT_EQ(r->signals[s].energy, o.signals[s].energy);
      EXPECT_EQ(r->signals[s].frequency, o.signals[s].frequency);
    }
  }
  EXPECT_FALSE(reader.Next());
}

TEST(ObservationIo, OptionalDelayAndSpreadRoundTripAndStayAbsentWhenUnset) {
  // Signals with both optional keys, one of them, or neither (interfaces.md).
  Observation o;
  o.signals = {{Eigen::Vector3d::UnitX(), 1.0, 3150.0},
               {Eigen::Vector3d::UnitY(), 0.5, 2000.0},
               {Eigen::Vector3d::UnitZ(), 0.25, 1000.0}};
  o.signals[0].delay = 0.0;
  o.signals[0].direction_std_deg = 1.25;
  o.signals[1].delay = 1.0 / 3.0 * 1e-3;
  std::ostringstream out;
  WriteObservationLine(out, o);
  EXPECT_THAT(out.str(), HasSubstr("\"delay\""));
  std::istringstream in(out.str());
  ObservationReader reader(in, "optional.jsonl");
  const auto r = reader.Next();
  ASSERT_TRUE(r);
  ASSERT_EQ(r->signals.size(), 3u);
  EXPECT_EQ(r->signals[0].delay, 0.0);
  EXPECT_EQ(r->signals[0].direction_std_deg, 1.25);
  EXPECT_EQ(r->signals[1].delay, 1.0 / 3.0 * 1e-3);
  EXPECT_FALSE(r->signals[1].direction_std_deg.has_value());
  EXPECT_FALSE(r->signals[2].delay.has_value());
  EXPECT_FALSE(r->signals[2].direction_std_deg.has_value());
}

TEST(ObservationReader, IllTypedOrOutOfRangeOptionalKeysAreRefusedNamingTheLine) {
  const std::string first = R"("energy": 0.82, "frequency": 3150.0})";
  for (const auto& [extra, what] : std::vector<std::pair<std::string, std::string>>{
           {R"(, "delay": "0.001"})", "signals[0].delay"},
           {R"(, "delay": -0.001})", "signals[0].delay"},
           {R"(, "delay": null})", "signals[0].delay"},
           {R"(, "direction_std_deg": 0})", "signals[0].direction_std_deg"},
           {R"(, "direction_std_deg": -2.0})", "signals[0].direction_std_deg"},
           {R"(, "direction_std_deg": [1.0]})", "signals[0].direction_std_deg"}}) {
    const std::string line =
        Frame1(Replace(kValid, first, R"("energy": 0.82, "frequency": 3150.0)" + extra));
    const std::string error = SecondLineError(line);
    EXPECT_THAT(error, HasSubstr("obs.jsonl:2")) << extra;
    EXPECT_THAT(error, HasSubstr(what)) << extra << ": " << error;
  }
  // Valid values are read.
  EXPECT_EQ(
      SecondLineError(Frame1(Replace(
          kValid, first,
          R"("energy": 0.82, "frequency": 3150.0, "delay": 0.002, "direction_std_deg": 3})"))),
      "");
}

TEST(EstimateIo, WriteThenReadRoundTripsWithNulls) {
  Estimate with;
  with.frame = 4;
  with.time = 0.4000000000000001;
  with.status = EstimateStatus::kConverged;
  with.position = Eigen::Vector3d(4.1, 5.0, 1.0 / 3.0);
  Eigen::Matrix3d c;
  c << 0.02, 1e-3, 0, 1e-3, 0.03, 0, 0, 0, 0.01;
  with.covariance = c;
  with.generalized_variance = c.determinant();
  with.iterations = 14;
  with.paths = 4;
  with.latency_ms = 1.9;
  Estimate without;
  without.frame = 5;
  without.time = 0.5;
  without.status = EstimateStatus::kNoSignal;

  std::ostringstream out;
  WriteEstimateLine(out, with);
  WriteEstimateLine(out, without);
  EXPECT_THAT(out.str(), HasSubstr(R"("position":null)"));
  EXPECT_THAT(out.str(), HasSubstr(R"("covariance":null)"));
  EXPECT_THAT(out.str(), HasSubstr(R"("schema":"rassl.estimate/1")"));

  std::istringstream in(out.str());
  EstimateReader reader(in, "est.jsonl");
  const auto a = reader.Next();
  const auto b = reader.Next();
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->time, with.time);
  EXPECT_EQ(a->status, EstimateStatus::kConverged);
  ASSERT_TRUE(a->position && a->covariance);
  EXPECT_EQ(*a->position, *with.position);
  EXPECT_EQ(*a->covariance, c);
  EXPECT_EQ(a->generalized_variance, with.generalized_variance);
  EXPECT_EQ(a->iterations, 14);
  EXPECT_EQ(a->latency_ms, 1.9);
  EXPECT_EQ(b->status, EstimateStatus::kNoSignal);
  EXPECT_FALSE(b->position);
  EXPECT_FALSE(b->covariance);
  EXPECT_FALSE(reader.Next());
}

}  // namespace
}  // namespace rassl
