// `rassl odas-config ARRAY.json --out odas.cfg`: an ODAS (odaslive)
// configuration for a rassl array file (core/odas/odas_config.h says what it
// holds), written atomically.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "core/error.h"
#include "core/formats/atomic_file.h"
#include "core/formats/microphone_array.h"
#include "core/odas/odas_config.h"
#include "tools/command.h"
#include "tools/option_checks.h"

namespace rassl::tools {
namespace {

struct OdasConfigArgs {
  std::filesystem::path array;
  std::filesystem::path out;
  odas::OdasConfigOptions options;
};

int RunOdasConfig(const OdasConfigArgs& a) {
  CheckOutputFile(a.out, {a.array});
  const MicrophoneArray array = ReadMicrophoneArray(a.array);
  WriteFileAtomically(a.out, [&](std::ostream& out) { WriteOdasConfig(out, array, a.options); });
  std::printf("odas-config: %d microphones at %.0f Hz, wrote %s\n", array.size(), array.sample_rate,
              a.out.string().c_str());
  return 0;
}

}  // namespace

Command AddOdasConfigCommand(CLI::App& parent) {
  auto args = std::make_shared<OdasConfigArgs>();
  OdasConfigArgs& a = *args;
  odas::OdasConfigOptions& o = a.options;
  CLI::App* app = parent.add_subcommand(
      "odas-config",
      "Write an ODAS (odaslive) configuration for a rassl array file: its microphones, a "
      "full-sphere spatial filter, raw input from a file, SSL and SST as JSON to files or "
      "sockets, for `rassl import-odas`.");
  app->add_option("array", a.array, "the array file, rassl.array/1 (as rassl simulate writes)")
      ->required()
      ->check(CLI::ExistingFile);
  app->add_option("--out", a.out, "the ODAS configuration to write (.cfg)")
      ->check(kNonEmpty)
      ->required();
  app->add_option("--raw", o.raw_path,
                  "the raw input ODAS reads: interleaved signed integers, one channel per "
                  "microphone (e.g. sox recording.wav -t raw -e signed -b 16 recording.raw)")
      ->capture_default_str();
  app->add_option("--bits", o.bits, "bits per raw sample: 8, 16, 24 or 32")
      ->capture_default_str()
      ->check(CLI::IsMember({8, 16, 24, 32}));
  app->add_option("--hop", o.hop_size, "ODAS's hop size, samples")
      ->capture_default_str()
      ->check(CLI::Range(1, 65536));
  app->add_option("--frame-size", o.frame_size, "ODAS's frame size, samples (a power of two)")
      ->capture_default_str()
      ->check(CLI::Range(1, 65536));
  app->add_option("--speed-of-sound", o.speed_of_sound, "m/s")
      ->capture_default_str()
      ->check(kFiniteNumber)
      ->check(kPositive);
  app->add_option("--potential-sources", o.potential_sources,
                  "potential sources per hop (ssl.nPots)")
      ->capture_default_str()
      ->check(CLI::Range(1, 16));
  app->add_option("--ssl-out", o.ssl.path, "file for the potential sources (SSL JSON)")
      ->check(kNonEmpty)
      ->capture_default_str();
  app->add_option("--ssl-port", o.ssl.port,
                  "send SSL to this TCP port on 127.0.0.1 instead (0: the file)")
      ->capture_default_str()
      ->check(CLI::Range(0, 65535));
  app->add_option("--sst-out", o.sst.path, "file for the tracked sources (SST JSON)")
      ->check(kNonEmpty)
      ->capture_default_str();
  app->add_option("--sst-port", o.sst.port,
                  "send SST to this TCP port on 127.0.0.1 instead (0: the file)")
      ->capture_default_str()
      ->check(CLI::Range(0, 65535));
  app->callback([args]() {
    try {
      odas::CheckOdasConfigOptions(args->options);
    } catch (const Error& e) {
      throw CLI::ValidationError("odas-config", e.what());
    }
  });
  return Command{app, [args]() { return RunOdasConfig(*args); }};
}

}  // namespace rassl::tools
