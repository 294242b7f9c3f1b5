// `rassl odas-config ARRAY.json --out odas.cfg`: an ODAS (odaslive)
// configuration for a rassl array file (core/odas/odas_config.h says what it
// holds), written atomically.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <tuple>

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
  // The files ODAS will write: neither an input, nor the configuration, nor
  // each other (a hostile sweep found each accepted).
  const odas::OdasConfigOptions& o = a.options;
  const auto resolved = [](const std::filesystem::path& p) {
    std::error_code error;
    std::filesystem::path canonical = std::filesystem::weakly_canonical(p, error);
    return error ? std::filesystem::absolute(p, error).lexically_normal() : canonical;
  };
  const auto clash = [&](const std::filesystem::path& x, const std::filesystem::path& y) {
    return resolved(x) == resolved(y);
  };
  for (const auto& [option, path, port] : {std::tuple{"ssl-out", o.ssl.path, o.ssl.port},
                                           std::tuple{"sst-out", o.sst.path, o.sst.port}}) {
    if (port != 0) continue;
    RequireOption(!clash(path, a.array), option, "names the array file, which ODAS would replace");
    RequireOption(!clash(path, a.out), option, "names the configuration, which ODAS would replace");
  }
  RequireOption(o.ssl.port != 0 || o.sst.port != 0 || !clash(o.ssl.path, o.sst.path), "sst-out",
                "names the same file as --ssl-out; ODAS would write both streams into it");
  const MicrophoneArray array = ReadMicrophoneArray(a.array);
  // ODAS's fS is an integer: a fractional rate was rounded silently.
  if (array.sample_rate != std::round(array.sample_rate)) {
    throw Error(a.array.string(), 0,
                fmt::format("sample rate {:g} Hz is not a whole number, and ODAS's fS is one",
                            array.sample_rate));
  }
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
  app->add_option("--speed-of-sound", o.speed_of_sound, "m/s, in [100, 5000]")
      ->capture_default_str()
      ->check(FiniteIn(100.0, 5000.0, false, "--speed-of-sound", "a speed in [100, 5000] m/s"));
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
