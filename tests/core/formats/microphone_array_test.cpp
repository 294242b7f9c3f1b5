// Microphone arrays (core/formats/microphone_array.h): the default cube's geometry,
// the rassl.array/1 file's round trip, and one test per refusal listed in
// the header, each checking that the message names the file and the key.
#include "core/formats/microphone_array.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <sstream>
#include <string>

#include "core/error.h"

namespace rassl {
namespace {

using ::testing::HasSubstr;

// A valid file; the tests break one thing at a time by substitution.
const std::string kValid =
    R"({"schema": "rassl.array/1", "sample_rate": 16000,)"
    R"( "microphones": [[0.1, 0.1, 0.1], [-0.1, 0.1, 0.1], [0.1, -0.1, 0.1], [0.0, 0.0, -0.1]]})";

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// ParseMicrophoneArray's message for `text` as array.json ("" if accepted).
std::string ParseError(const std::string& text) {
  try {
    ParseMicrophoneArray(text, "array.json");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// A file with `n` microphones spaced 1 cm along x.
std::string LineArray(int n) {
  std::string text = R"({"schema": "rassl.array/1", "sample_rate": 16000, "microphones": [)";
  for (int i = 0; i < n; ++i) text += (i ? ", [" : "[") + std::to_string(0.01 * i) + ", 0, 0]";
  return text + "]}";
}

TEST(CubeArray, EightCornersInTheDocumentedOrder) {
  const MicrophoneArray cube = CubeArray();
  EXPECT_EQ(cube.sample_rate, 16000.0);
  ASSERT_EQ(cube.size(), 8);
  for (int corner = 0; corner < 8; ++corner) {
    const Eigen::Vector3d expected((corner & 1) ? 0.15 : -0.15, (corner & 2) ? 0.15 : -0.15,
                                   (corner & 4) ? 0.15 : -0.15);
    EXPECT_EQ(cube.positions_array[corner], expected) << "corner " << corner;
  }
  EXPECT_EQ(cube.positions_array[0], Eigen::Vector3d(-0.15, -0.15, -0.15));
  EXPECT_EQ(cube.positions_array[7], Eigen::Vector3d(0.15, 0.15, 0.15));
}

TEST(CubeArray, CentredWithEdgesOfTheGivenLength) {
  const MicrophoneArray cube = CubeArray(0.5, 48000.0);
  EXPECT_EQ(cube.sample_rate, 48000.0);
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  int edges = 0;
  for (int i = 0; i < 8; ++i) {
    centre += cube.positions_array[i] / 8.0;
    for (int j = i + 1; j < 8; ++j) {
      const double d = (cube.positions_array[i] - cube.positions_array[j]).norm();
      if (std::abs(d - 0.5) < 1e-12) ++edges;
    }
  }
  EXPECT_LT(centre.norm(), 1e-15);
  EXPECT_EQ(edges, 12);
}

TEST(CubeArray, ApertureIsTheSpaceDiagonal) {
  EXPECT_NEAR(CubeArray().Aperture(), 0.3 * std::sqrt(3.0), 1e-15);
  EXPECT_NEAR(CubeArray(1.0).Aperture(), std::sqrt(3.0), 1e-15);
}

TEST(MicrophoneArrayFile, ReadsTheValidExample) {
  const MicrophoneArray array = ParseMicrophoneArray(kValid, "array.json");
  EXPECT_EQ(array.sample_rate, 16000.0);
  ASSERT_EQ(array.size(), 4);
  EXPECT_EQ(array.positions_array[1], Eigen::Vector3d(-0.1, 0.1, 0.1));
  EXPECT_EQ(array.positions_array[3], Eigen::Vector3d(0.0, 0.0, -0.1));
}

TEST(MicrophoneArrayFile, IgnoresUnknownKeys) {
  const std::string text = Replace(kValid, R"("sample_rate": 16000,)",
                                   R"("sample_rate": 16000, "maker": {"name": "x"}, "n": [1],)");
  EXPECT_EQ(ParseMicrophoneArray(text, "array.json").size(), 4);
}

TEST(MicrophoneArrayFile, RoundTripIsExact) {
  // Seeded arrays with awkward doubles: the text must read back bit for bit.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> coordinate(-0.3, 0.3);
  for (int trial = 0; trial < 20; ++trial) {
    MicrophoneArray array;
    array.sample_rate = trial % 2 ? 44100.0 : 16000.5;
    for (int i = 0; i < 2 + trial; ++i) {
      array.positions_array.emplace_back(coordinate(rng), coordinate(rng), coordinate(rng));
    }
    std::ostringstream out;
    WriteMicrophoneArray(out, array);
    EXPECT_EQ(out.str().back(), '\n');
    const MicrophoneArray back = ParseMicrophoneArray(out.str(), "written.json");
    EXPECT_EQ(back.sample_rate, array.sample_rate);
    EXPECT_EQ(back.positions_array, array.positions_array) << out.str();
  }
  std::ostringstream cube;
  WriteMicrophoneArray(cube, CubeArray());
  EXPECT_EQ(ParseMicrophoneArray(cube.str(), "cube.json").positions_array,
            CubeArray().positions_array);
}

TEST(MicrophoneArrayFile, RefusesAMissingFile) {
  try {
    ReadMicrophoneArray("/nonexistent/rassl/array.json");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(),
                HasSubstr("/nonexistent/rassl/array.json: no such file (an array file was meant)"));
  }
}

TEST(MicrophoneArrayFile, RefusesTextThatIsNotJson) {
  EXPECT_THAT(ParseError(""), HasSubstr("array.json: not JSON"));
  EXPECT_THAT(ParseError(kValid.substr(0, kValid.size() - 3)), HasSubstr("array.json: not JSON"));
  EXPECT_THAT(ParseError("[1, 2]"), HasSubstr("array.json: the file must be a JSON object"));
}

TEST(MicrophoneArrayFile, RefusesAnotherSchema) {
  EXPECT_THAT(ParseError(Replace(kValid, "rassl.array/1", "rassl.array/2")),
              HasSubstr("array.json: schema must be \"rassl.array/1\", got \"rassl.array/2\""));
  EXPECT_THAT(ParseError(Replace(kValid, R"("rassl.array/1")", "1")),
              HasSubstr("array.json: schema must be a string"));
}

TEST(MicrophoneArrayFile, RefusesAMissingKey) {
  EXPECT_THAT(ParseError(Replace(kValid, R"("schema": "rassl.array/1", )", "")),
              HasSubstr("array.json: schema is missing"));
  EXPECT_THAT(ParseError(Replace(kValid, R"("sample_rate": 16000,)", "")),
              HasSubstr("array.json: sample_rate is missing"));
  EXPECT_THAT(ParseError(R"({"schema": "rassl.array/1", "sample_rate": 16000})"),
              HasSubstr("array.json: microphones is missing"));
}

TEST(MicrophoneArrayFile, RefusesAnIllTypedKey) {
  const struct {
    std::string from, to, message;
  } cases[] = {
      {"16000", R"("16 kHz")", "sample_rate must be a number, got string"},
      {"[-0.1, 0.1, 0.1]", "[-0.1, 0.1]", "microphones[1] must be an array of 3 numbers"},
      {"[-0.1, 0.1, 0.1]", R"({"x": -0.1})", "microphones[1] must be an array of 3 numbers"},
      {"[0.1, -0.1, 0.1]", R"([0.1, "-0.1", 0.1])",
       "microphones[2][1] must be a number, got string"},
      {"[0.0, 0.0, -0.1]", "[0.0, 0.0, null]", "microphones[3][2] must be a number, got null"},
  };
  for (const auto& c : cases) {
    EXPECT_THAT(ParseError(Replace(kValid, c.from, c.to)), HasSubstr("array.json: " + c.message))
        << c.to;
  }
  const std::string not_a_list =
      R"({"schema": "rassl.array/1", "sample_rate": 16000, "microphones": {"0": [0, 0, 0]}})";
  EXPECT_THAT(ParseError(not_a_list), HasSubstr("array.json: microphones must be an array"));
}

TEST(MicrophoneArrayFile, RefusesASampleRateOutsideTheRange) {
  for (const std::string rate : {"999.9", "0", "-16000", "768001", "1e9"}) {
    EXPECT_THAT(ParseError(Replace(kValid, "16000", rate)), HasSubstr("array.json: sample_rate "));
    EXPECT_THAT(ParseError(Replace(kValid, "16000", rate)), HasSubstr("Hz is implausible")) << rate;
  }
  EXPECT_EQ(ParseError(Replace(kValid, "16000", "1000")), "");
  EXPECT_EQ(ParseError(Replace(kValid, "16000", "768000")), "");
  EXPECT_THAT(ParseError(Replace(kValid, "16000", "1e999")),
              HasSubstr("array.json: sample_rate is not finite"));
}

TEST(MicrophoneArrayFile, RefusesTooFewOrTooManyMicrophones) {
  EXPECT_THAT(ParseError(LineArray(0)),
              HasSubstr("array.json: microphones must list 2 .. 64 microphones, got 0"));
  EXPECT_THAT(ParseError(LineArray(1)),
              HasSubstr("array.json: microphones must list 2 .. 64 microphones, got 1"));
  EXPECT_EQ(ParseError(LineArray(2)), "");
  EXPECT_EQ(ParseError(LineArray(64)), "");
  EXPECT_THAT(ParseError(LineArray(65)),
              HasSubstr("array.json: microphones must list 2 .. 64 microphones, got 65"));
}

TEST(MicrophoneArrayFile, RefusesANonFinitePosition) {
  EXPECT_THAT(ParseError(Replace(kValid, "[0.0, 0.0, -0.1]", "[0.0, 1e999, -0.1]")),
              HasSubstr("array.json: microphones[3][1] is not finite"));
  EXPECT_THAT(ParseError(Replace(kValid, "[-0.1, 0.1, 0.1]", "[-1e400, 0.1, 0.1]")),
              HasSubstr("array.json: microphones[1][0] is not finite"));
}

TEST(MicrophoneArrayFile, RefusesTwoMicrophonesCloserThanOneMillimetre) {
  EXPECT_THAT(ParseError(Replace(kValid, "[0.0, 0.0, -0.1]", "[0.1, -0.1, 0.1]")),
              HasSubstr("array.json: microphones[3] is 0 m from microphones[2]"));
  EXPECT_THAT(ParseError(Replace(kValid, "[0.0, 0.0, -0.1]", "[0.1, 0.1, 0.1009]")),
              HasSubstr("array.json: microphones[3] is 0.0009 m from microphones[0]"));
  EXPECT_EQ(ParseError(Replace(kValid, "[0.0, 0.0, -0.1]", "[0.1, 0.1, 0.1011]")), "");
}

TEST(MicrophoneArrayFile, RefusesAnApertureAboveTenMetres) {
  // Millimetres typed where metres are meant.
  EXPECT_THAT(ParseError(Replace(kValid, "[0.0, 0.0, -0.1]", "[0.0, 0.0, -100]")),
              HasSubstr("array.json: microphones span 100.1"));
  EXPECT_EQ(ParseError(Replace(kValid, "[0.0, 0.0, -0.1]", "[0.1, 0.1, -9.8]")), "");
  EXPECT_THAT(ParseError(Replace(kValid, "[0.0, 0.0, -0.1]", "[0.0, 0.0, 1e308]")),
              HasSubstr("array.json: microphones span"));
}

}  // namespace
}  // namespace rassl
