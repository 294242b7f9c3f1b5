// `rassl import-odas SSL.json --poses POSES --out OBS.jsonl` (or `-` for
// either): ODAS's potential sources (SSL; its tracked sources, SST, with
// --tracks) into rassl.observation/1 lines, frame by frame as the hops arrive
// (core/odas/hop_framer.h says how hops become frames).
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/formats/atomic_file.h"
#include "core/formats/input_file.h"
#include "core/formats/observation_io.h"
#include "core/formats/pose_track.h"
#include "core/odas/hop_framer.h"
#include "core/odas/odas_reader.h"
#include "tools/command.h"
#include "tools/option_checks.h"
#include "tools/pose_coverage.h"

namespace rassl::tools {
namespace {

struct ImportOdasArgs {
  std::filesystem::path input;
  std::filesystem::path poses;
  std::vector<double> position;     // x y z, for an array that does not move
  std::vector<double> orientation;  // qw qx qy qz, with --position
  std::vector<double> rotation;     // qw qx qy qz: array_R_odas
  std::filesystem::path out;
  bool tracks = false;
  odas::HopFraming framing;
};

Eigen::Quaterniond Quaternion(const std::vector<double>& q, const char* option) {
  Eigen::Quaterniond r(q[0], q[1], q[2], q[3]);
  // stableNorm: norm() overflowed on 1e308 1e308 0 0, and normalized() gave
  // [0, 0, 0, 0] (a hostile sweep).
  const double norm = r.coeffs().stableNorm();
  if (!r.coeffs().allFinite() || !(norm > 0.0) || !std::isfinite(norm)) {
    throw Error(std::string("--") + option, 0, "must be a non-zero quaternion qw qx qy qz");
  }
  r.coeffs() /= norm;
  return r;
}

int RunImportOdas(ImportOdasArgs& a) {
  const bool stream_in = IsStandardStream(a.input);
  const bool stream_out = IsStandardStream(a.out);
  CheckOutputFile(a.out, {stream_in ? std::filesystem::path() : a.input, a.poses});

  // The array's pose at a frame's time: a pose track, or one fixed pose.
  std::optional<PoseTrack> track;
  Pose fixed;
  if (!a.poses.empty()) {
    track = ReadPoseTrack(a.poses);
  } else {
    fixed.position = Eigen::Vector3d(a.position[0], a.position[1], a.position[2]);
    if (!fixed.position.allFinite()) throw Error("--position", 0, "must be finite");
    if (!a.orientation.empty()) fixed.orientation = Quaternion(a.orientation, "orientation");
  }
  if (!a.rotation.empty()) a.framing.array_R_odas = Quaternion(a.rotation, "rotation");
  std::optional<PoseCoverage> coverage;
  if (track) coverage.emplace(*track, a.framing.frame_rate);
  odas::HopFramer framer(a.framing, [&](double t) {
    if (!track) return fixed;
    coverage->Count(t);
    return track->At(t);
  });

  std::ifstream file;
  if (!stream_in) {
    CheckInputFile(a.input, "an ODAS output file");
    file.open(a.input, std::ios::binary);
    if (!file) throw Error(a.input.string(), 0, "cannot open the ODAS output");
  } else {
    std::ios::sync_with_stdio(false);
  }
  const std::string name = stream_in ? "stdin" : a.input.string();
  odas::OdasReader reader(stream_in ? std::cin : file, name,
                          a.tracks ? odas::OdasStream::kTracks : odas::OdasStream::kPotentials);

  long hops = 0;
  long frames = 0;
  long signals = 0;
  WriteLineOutput(a.out, [&](std::ostream& out) {
    auto write = [&](const std::vector<Observation>& done) {
      for (const Observation& o : done) {
        WriteObservationLine(out, o);
        ++frames;
        signals += static_cast<long>(o.signals.size());
      }
      if (stream_out && !done.empty()) out.flush();
    };
    while (const std::optional<odas::OdasHop> hop = reader.Next()) {
      ++hops;
      write(framer.Add(*hop, name));
    }
    write(framer.Finish());
  });

  if (coverage) coverage->Note("import-odas", a.poses.string());
  std::fprintf(stream_out ? stderr : stdout,
               "import-odas: %ld hops, %ld frames, %ld signals, wrote %s\n", hops, frames, signals,
               stream_out ? "standard output" : a.out.string().c_str());
  return 0;
}

}  // namespace

Command AddImportOdasCommand(CLI::App& parent) {
  auto args = std::make_shared<ImportOdasArgs>();
  ImportOdasArgs& a = *args;
  odas::HopFraming& f = a.framing;
  CLI::App* app = parent.add_subcommand(
      "import-odas",
      "Turn ODAS's JSON output (potential sources, SSL; tracked sources with --tracks) into "
      "rassl.observation/1 lines: hops mapped to time, grouped into frames, weak sources "
      "dropped, repeats merged, the array's pose attached.");
  app->add_option("input", a.input,
                  "ODAS's SSL (or SST) JSON output: a file, or - for standard input (a live "
                  "stream)")
      ->required()
      ->check(CLI::ExistingFile | CLI::IsMember({std::string(kStandardStream)}));
  app->add_option("--out", a.out,
                  "observations to write, rassl.observation/1 JSON lines; - writes standard "
                  "output, each frame flushed when its last hop has arrived")
      ->check(kNonEmpty)
      ->required();
  CLI::Option* poses =
      app->add_option("--poses", a.poses,
                      "the array's pose track (JSON lines with time and array, e.g. a "
                      "truth.jsonl), interpolated at each frame's time")
          ->check(CLI::ExistingFile);
  CLI::Option* position = app->add_option("--position", a.position,
                                          "a fixed array position x y z (m), instead of "
                                          "--poses")
                              ->expected(3)
                              ->check(kFiniteNumber);
  app->add_option("--orientation", a.orientation,
                  "the fixed array's orientation qw qx qy qz, with --position (default "
                  "identity)")
      ->expected(4)
      ->check(kFiniteNumber)
      ->needs(position);
  poses->excludes(position);
  app->add_flag("--tracks", a.tracks,
                "the input is SST (tracked sources: activity, no energy) instead of SSL");
  app->add_option("--sample-rate", f.sample_rate, "ODAS's sample rate, Hz")
      ->capture_default_str()
      ->check(kFiniteNumber)
      ->check(kPositive);
  app->add_option("--hop", f.hop_size, "ODAS's hop size (general.size.hopSize), samples")
      ->capture_default_str()
      ->check(CLI::Range(1, 1 << 20));
  app->add_option("--frame-size", f.frame_size,
                  "ODAS's frame size (general.size.frameSize), samples; a hop's time is its "
                  "window's centre")
      ->capture_default_str()
      ->check(CLI::Range(1, 1 << 20));
  app->add_option("--frame-rate", f.frame_rate,
                  "rassl frames per second (the shipped scenarios use 4)")
      ->capture_default_str()
      ->check(kFiniteNumber)
      ->check(kPositive);
  app->add_option("--min-energy", f.min_energy,
                  "sources with a lower E (or activity with --tracks) are dropped (> 0)")
      ->capture_default_str()
      ->check(kFiniteNumber)
      ->check(kPositive);
  app->add_option("--merge-deg", f.merge_deg,
                  "sources of one frame closer than this merge into one signal, degrees")
      ->capture_default_str()
      ->check(kFiniteNumber)
      ->check(CLI::Range(0.0, 180.0));
  app->add_option("--max-signals", f.max_signals, "strongest signals kept per frame")
      ->capture_default_str()
      ->check(CLI::Range(1, 1024));
  app->add_option("--frequency", f.frequency,
                  "the frequency written to every signal (ODAS reports none), Hz")
      ->capture_default_str()
      ->check(kFiniteNumber)
      ->check(kPositive);
  app->add_option("--rotation", a.rotation,
                  "the rotation qw qx qy qz from the frame of ODAS's microphone coordinates to "
                  "the array frame (default identity: the configuration written by rassl "
                  "odas-config uses the array frame)")
      ->expected(4)
      ->check(kFiniteNumber);
  app->callback([args]() {
    if (args->poses.empty() && args->position.empty()) {
      throw CLI::ValidationError("import-odas", "give the array's pose: --poses or --position");
    }
    try {
      odas::CheckHopFraming(args->framing);
    } catch (const Error& e) {
      throw CLI::ValidationError("import-odas", e.what());
    }
  });
  return Command{app, [args]() { return RunImportOdas(*args); }};
}

}  // namespace rassl::tools
