// ODAS's JSON hop streams (core/odas/odas_reader.h), in the exact layout of
// ODAS's sinks (src/sink/snk_pots.c, snk_tracks.c: multi-line objects, one
// per hop, 3 decimals, every slot printed in silence too).
#include "core/odas/odas_reader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sstream>
#include <string>

#include "core/error.h"

namespace rassl::odas {
namespace {

using ::testing::HasSubstr;

// One SSL hop as ODAS prints it.
std::string SslHop(int stamp, const std::string& sources) {
  return "{\n    \"timeStamp\": " + std::to_string(stamp) + ",\n    \"src\": [\n" + sources +
         "    ]\n}\n";
}
const std::string kSilence =
    "        { \"x\": 0.000, \"y\": 0.000, \"z\": 1.000, \"E\": 0.000 },\n"
    "        { \"x\": 0.000, \"y\": 0.000, \"z\": 1.000, \"E\": 0.000 }\n";

std::string ErrorOf(const std::string& text, OdasStream kind = OdasStream::kPotentials) {
  std::istringstream in(text);
  OdasReader reader(in, "ssl.json", kind);
  try {
    while (reader.Next()) {
    }
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(OdasReader, ReadsSslHopsAsOdasPrintsThem) {
  std::istringstream in(
      SslHop(1, kSilence) +
      SslHop(2, "        { \"x\": 0.132, \"y\": 0.851, \"z\": 0.508, \"E\": 0.312 },\n" +
                    kSilence.substr(kSilence.find('\n') + 1)));
  OdasReader reader(in, "ssl.json", OdasStream::kPotentials);
  const auto first = reader.Next();
  ASSERT_TRUE(first.has_value());
  EXPECT_EQ(first->time_stamp, 1u);
  EXPECT_EQ(first->line, 1);
  ASSERT_EQ(first->sources.size(), 2u);
  EXPECT_EQ(first->sources[0].value, 0.0);
  const auto second = reader.Next();
  ASSERT_TRUE(second.has_value());
  EXPECT_EQ(second->time_stamp, 2u);
  EXPECT_EQ(second->line, 8);
  ASSERT_EQ(second->sources.size(), 2u);
  EXPECT_DOUBLE_EQ(second->sources[0].value, 0.312);
  EXPECT_DOUBLE_EQ(second->sources[0].direction.y(), 0.851);
  EXPECT_FALSE(reader.Next().has_value());
}

TEST(OdasReader, ReadsSstTracksWithIdTagAndActivity) {
  std::istringstream in(
      "{\n    \"timeStamp\": 7,\n    \"src\": [\n"
      "        { \"id\": 3, \"tag\": \"dynamic\", \"x\": 0.1, \"y\": 0.2, \"z\": 0.97, "
      "\"activity\": 0.974 },\n"
      "        { \"id\": 0, \"tag\": \"\", \"x\": 0.000, \"y\": 0.000, \"z\": 0.000, "
      "\"activity\": 0.000 }\n    ]\n}\n");
  OdasReader reader(in, "sst.json", OdasStream::kTracks);
  const auto hop = reader.Next();
  ASSERT_TRUE(hop.has_value());
  ASSERT_EQ(hop->sources.size(), 2u);
  EXPECT_EQ(hop->sources[0].id, 3);
  EXPECT_DOUBLE_EQ(hop->sources[0].value, 0.974);
  EXPECT_TRUE(hop->sources[1].direction.isZero());  // an empty slot: kept, the framer drops it
}

TEST(OdasReader, AHopIsReadAsSoonAsItsObjectCloses) {
  // A live socket: the reader must not wait for more input after a '}'.
  std::stringstream in;
  in << SslHop(1, kSilence);
  OdasReader reader(in, "stdin", OdasStream::kPotentials);
  ASSERT_TRUE(reader.Next().has_value());
  in.clear();
  in << SslHop(2, kSilence);
  ASSERT_TRUE(reader.Next().has_value());
}

TEST(OdasReader, BadStreamsAreRefusedWithTheLine) {
  EXPECT_THAT(ErrorOf("garbage"), HasSubstr("ssl.json:1: expected an ODAS hop object"));
  EXPECT_THAT(ErrorOf(SslHop(1, kSilence) + "\n[1]"), HasSubstr("ssl.json:9: expected"));
  EXPECT_THAT(ErrorOf(SslHop(1, kSilence) + "{ \"timeStamp\": 2,\n \"src\": ["),
              HasSubstr("ssl.json:8: the hop object starting here never ends"));
  EXPECT_THAT(ErrorOf("{\n \"timeStamp\": 1,\n \"src\": [ { \"x\": 0.0 \"y\": 1 } ]\n}"),
              HasSubstr("ssl.json:3: not JSON"));
  EXPECT_THAT(ErrorOf("{ \"src\": [] }"), HasSubstr("timeStamp is missing"));
  EXPECT_THAT(ErrorOf("{ \"timeStamp\": 0, \"src\": [] }"), HasSubstr("integer >= 1"));
  EXPECT_THAT(ErrorOf("{ \"timeStamp\": 1.5, \"src\": [] }"), HasSubstr("integer >= 1"));
  EXPECT_THAT(ErrorOf("{ \"timeStamp\": 1, \"src\": {} }"), HasSubstr("src must be an array"));
  EXPECT_THAT(ErrorOf("{ \"timeStamp\": 1, \"src\": [ { \"x\": 0, \"y\": 0, \"E\": 1 } ] }"),
              HasSubstr("src[0].z is missing"));
  EXPECT_THAT(ErrorOf("{ \"timeStamp\": 1, \"src\": [ { \"x\": 0, \"y\": \"0\", \"z\": 1, "
                      "\"E\": 1 } ] }"),
              HasSubstr("src[0].y must be a number"));
  EXPECT_THAT(ErrorOf("{ \"timeStamp\": 1, \"src\": [ { \"x\": 0, \"y\": 0, \"z\": 1, "
                      "\"E\": -0.1 } ] }"),
              HasSubstr("src[0].E must be >= 0"));
  EXPECT_THAT(ErrorOf("{ \"timeStamp\": 1, \"src\": [ { \"x\": 0, \"y\": 0, \"z\": 1, "
                      "\"E\": 1e999 } ] }"),
              HasSubstr("not JSON"));
  EXPECT_THAT(ErrorOf(SslHop(5, kSilence) + SslHop(5, kSilence)),
              HasSubstr("ssl.json:8: timeStamp must increase: 5 follows 5"));
  EXPECT_THAT(ErrorOf("{ \"timeStamp\": 1, \"src\": [ { \"id\": 1, \"x\": 0, \"y\": 0, "
                      "\"z\": 1, \"activity\": 1.5 } ] }",
                      OdasStream::kTracks),
              HasSubstr("src[0].activity must be in [0, 1]"));
  EXPECT_THAT(ErrorOf("{ \"timeStamp\": 1, \"src\": [ { \"x\": 0, \"y\": 0, \"z\": 1, "
                      "\"activity\": 0.5 } ] }",
                      OdasStream::kTracks),
              HasSubstr("src[0].id is missing"));
}

TEST(OdasReader, CapsAreNamed) {
  std::string huge = "{ \"timeStamp\": 1, \"src\": [";
  for (size_t i = 0; i <= kMaxOdasSources; ++i) {
    huge += std::string(i > 0 ? "," : "") + "{\"x\":0,\"y\":0,\"z\":1,\"E\":0}";
  }
  EXPECT_THAT(ErrorOf(huge + "] }"), HasSubstr("more than the 1024 a hop may have"));
  EXPECT_THAT(ErrorOf("{ \"tag\": \"" + std::string(kMaxOdasObjectBytes, 'a') + "\" }"),
              HasSubstr("longer than 4194304 bytes"));
}

}  // namespace
}  // namespace rassl::odas
