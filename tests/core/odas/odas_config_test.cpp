// The ODAS configuration for a rassl array (core/odas/odas_config.h), read
// back with libconfig, the library odaslive reads it with, and checked for
// the settings odaslive looks up (demo/odaslive/parameters.c).
#include "core/odas/odas_config.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <libconfig.h>

#include <sstream>
#include <string>

#include "core/error.h"

namespace rassl::odas {
namespace {

class ParsedConfig {
 public:
  explicit ParsedConfig(const std::string& text) {
    config_init(&config_);
    ok_ = config_read_string(&config_, text.c_str()) == CONFIG_TRUE;
    if (!ok_)
      error_ = std::to_string(config_error_line(&config_)) + ": " + config_error_text(&config_);
  }
  ~ParsedConfig() { config_destroy(&config_); }
  bool ok() const { return ok_; }
  const std::string& error() const { return error_; }
  const config_setting_t* Lookup(const char* path) const { return config_lookup(&config_, path); }
  int Int(const char* path) const {
    int value = -1;
    EXPECT_EQ(config_lookup_int(&config_, path, &value), CONFIG_TRUE) << path;
    return value;
  }
  double Float(const char* path) const {
    double value = -1.0;
    EXPECT_EQ(config_lookup_float(&config_, path, &value), CONFIG_TRUE) << path;
    return value;
  }
  std::string String(const char* path) const {
    const char* value = nullptr;
    EXPECT_EQ(config_lookup_string(&config_, path, &value), CONFIG_TRUE) << path;
    return value ? value : "";
  }

 private:
  config_t config_;
  bool ok_ = false;
  std::string error_;
};

std::string Write(const MicrophoneArray& array, const OdasConfigOptions& options) {
  std::ostringstream out;
  WriteOdasConfig(out, array, options);
  return out.str();
}

TEST(OdasConfig, EveryMicrophoneIsWrittenInOrderWithAFullSphereFilter) {
  const MicrophoneArray array = CubeArray(0.3, 16000.0);
  const ParsedConfig config(Write(array, OdasConfigOptions{}));
  ASSERT_TRUE(config.ok()) << config.error();
  EXPECT_EQ(config.Int("raw.nChannels"), 8);
  EXPECT_EQ(config.Int("raw.fS"), 16000);
  EXPECT_EQ(config.Int("raw.nBits"), 16);
  EXPECT_EQ(config.String("raw.interface.type"), "file");
  EXPECT_EQ(config.String("raw.interface.path"), "recording.raw");
  EXPECT_EQ(config.Int("general.size.hopSize"), 128);
  EXPECT_EQ(config.Int("general.size.frameSize"), 256);
  EXPECT_EQ(config.Int("general.samplerate.mu"), 16000);
  const config_setting_t* map = config.Lookup("mapping.map");
  ASSERT_NE(map, nullptr);
  ASSERT_EQ(config_setting_length(map), 8);
  for (int k = 0; k < 8; ++k) EXPECT_EQ(config_setting_get_int_elem(map, k), k + 1);
  const config_setting_t* mics = config.Lookup("general.mics");
  ASSERT_NE(mics, nullptr);
  ASSERT_EQ(config_setting_length(mics), 8);
  for (int k = 0; k < 8; ++k) {
    const config_setting_t* mu = config_setting_get_member(config_setting_get_elem(mics, k), "mu");
    ASSERT_NE(mu, nullptr);
    for (int axis = 0; axis < 3; ++axis) {
      EXPECT_NEAR(config_setting_get_float_elem(mu, axis), array.positions_array[k][axis], 1e-6);
    }
    const config_setting_t* angle =
        config_setting_get_member(config_setting_get_elem(mics, k), "angle");
    EXPECT_DOUBLE_EQ(config_setting_get_float_elem(angle, 0), 180.0);  // omnidirectional
  }
  const config_setting_t* filter =
      config_setting_get_elem(config.Lookup("general.spatialfilters"), 0);
  ASSERT_NE(filter, nullptr);
  const config_setting_t* angle = config_setting_get_member(filter, "angle");
  EXPECT_DOUBLE_EQ(config_setting_get_float_elem(angle, 0), 180.0);  // below the horizon too
  EXPECT_DOUBLE_EQ(config_setting_get_float_elem(angle, 1), 180.0);
  EXPECT_EQ(config.String("ssl.potential.format"), "json");
  EXPECT_EQ(config.String("ssl.potential.interface.path"), "ssl.json");
  EXPECT_EQ(config.String("sst.tracked.format"), "json");
  EXPECT_EQ(config.String("sst.tracked.interface.path"), "sst.json");
  EXPECT_EQ(config.String("sss.separated.interface.type"), "blackhole");
  EXPECT_EQ(config.Int("ssl.nPots"), 4);
  EXPECT_DOUBLE_EQ(config.Float("general.speedofsound.mu"), 343.0);
}

TEST(OdasConfig, SocketsAndOptionsAreWrittenAsGiven) {
  OdasConfigOptions options;
  options.ssl.port = 9001;
  options.sst.port = 9000;
  options.bits = 32;
  options.hop_size = 256;
  options.frame_size = 512;
  options.raw_path = "/data/run 1.raw";
  MicrophoneArray array = CubeArray(0.2, 48000.0);
  const ParsedConfig config(Write(array, options));
  ASSERT_TRUE(config.ok()) << config.error();
  EXPECT_EQ(config.String("ssl.potential.interface.type"), "socket");
  EXPECT_EQ(config.Int("ssl.potential.interface.port"), 9001);
  EXPECT_EQ(config.String("ssl.potential.interface.ip"), "127.0.0.1");
  EXPECT_EQ(config.Int("sst.tracked.interface.port"), 9000);
  EXPECT_EQ(config.Int("raw.nBits"), 32);
  EXPECT_EQ(config.Int("raw.fS"), 48000);
  EXPECT_EQ(config.Int("general.size.frameSize"), 512);
  EXPECT_EQ(config.String("raw.interface.path"), "/data/run 1.raw");
}

TEST(OdasConfig, BadOptionsAreRefused) {
  const MicrophoneArray array = CubeArray();
  auto refused = [&](OdasConfigOptions o) {
    std::ostringstream out;
    EXPECT_THROW(WriteOdasConfig(out, array, o), Error);
  };
  OdasConfigOptions o;
  o.bits = 12;
  refused(o);
  o = {};
  o.frame_size = 300;  // not a power of two
  refused(o);
  o = {};
  o.frame_size = 64;  // smaller than the hop
  refused(o);
  o = {};
  o.raw_path = "a\"b";  // would end the quoted string
  refused(o);
  o = {};
  o.ssl.path = "";
  refused(o);
  o = {};
  o.sst.port = 70000;
  refused(o);
}

}  // namespace
}  // namespace rassl::odas
