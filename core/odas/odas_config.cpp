// An ODAS configuration for a rassl array (see core/odas/odas_config.h).
#include "core/odas/odas_config.h"

#include <fmt/format.h>

#include "core/error.h"

namespace rassl::odas {
namespace {

bool PlainString(const std::string& s) { return s.find_first_of("\"\\\n\r") == std::string::npos; }

void CheckSink(const OdasSink& sink, const char* path_option, const char* port_option) {
  RequireOption(sink.port >= 0 && sink.port <= 65535, port_option, "must be in [0, 65535]");
  RequireOption(sink.port > 0 || !sink.path.empty(), path_option, "must not be empty");
  RequireOption(PlainString(sink.path) && PlainString(sink.ip), path_option,
                "must not contain a double quote, a backslash or a line break");
}

// One sink as ODAS's `interface` block.
std::string Interface(const OdasSink& sink) {
  if (sink.port > 0) {
    return fmt::format("type = \"socket\"; ip = \"{}\"; port = {};", sink.ip, sink.port);
  }
  return fmt::format("type = \"file\"; path = \"{}\";", sink.path);
}

}  // namespace

void CheckOdasConfigOptions(const OdasConfigOptions& o) {
  RequireOption(o.bits == 8 || o.bits == 16 || o.bits == 24 || o.bits == 32, "bits",
                "must be 8, 16, 24 or 32");
  RequireOption(o.hop_size > 0 && o.hop_size <= 65536, "hop", "must be in [1, 65536] samples");
  RequireOption(o.frame_size >= o.hop_size && o.frame_size <= 65536 &&
                    (o.frame_size & (o.frame_size - 1)) == 0,
                "frame-size", "must be a power of two, at least the hop and at most 65536");
  RequireOption(o.speed_of_sound > 0.0 && o.speed_of_sound < 1e4, "speed-of-sound",
                "must be in (0, 10000) m/s");
  RequireOption(o.potential_sources >= 1 && o.potential_sources <= 16, "potential-sources",
                "must be in [1, 16]");
  RequireOption(!o.raw_path.empty() && PlainString(o.raw_path), "raw",
                "must be a non-empty path without a double quote, a backslash or a line break");
  CheckSink(o.ssl, "ssl-out", "ssl-port");
  CheckSink(o.sst, "sst-out", "sst-port");
}

void WriteOdasConfig(std::ostream& out, const MicrophoneArray& array, const OdasConfigOptions& o) {
  CheckOdasConfigOptions(o);
  const int channels = array.size();
  const auto rate = static_cast<long>(array.sample_rate + 0.5);

  out << "# ODAS configuration written by rassl odas-config for a " << channels
      << "-microphone array.\n"
         "# Microphone k is channel k of the raw input, at its position in the array\n"
         "# frame (m), omnidirectional; directions come out in that frame.\n\n"
         "version = \"2.1\";\n\n";

  out << "raw:\n{\n"
      << fmt::format("    fS = {};\n    hopSize = {};\n    nBits = {};\n    nChannels = {};\n",
                     rate, o.hop_size, o.bits, channels)
      << fmt::format("    interface: {{ type = \"file\"; path = \"{}\"; }};\n", o.raw_path)
      << "};\n\n";

  out << "mapping:\n{\n    map: (";
  for (int k = 0; k < channels; ++k) out << (k > 0 ? ", " : "") << k + 1;
  out << ");\n};\n\n";

  out << "general:\n{\n    epsilon = 1E-20;\n"
      << fmt::format("    size: {{ hopSize = {}; frameSize = {}; }};\n", o.hop_size, o.frame_size)
      << fmt::format("    samplerate: {{ mu = {}; sigma2 = 0.01; }};\n", rate)
      << fmt::format("    speedofsound: {{ mu = {:.1f}; sigma2 = 25.0; }};\n", o.speed_of_sound)
      << "    mics = (\n";
  for (int k = 0; k < channels; ++k) {
    const Eigen::Vector3d& p = array.positions_array[k];
    out << fmt::format(
        "        {{ mu = ( {:+.6f}, {:+.6f}, {:+.6f} ); "
        "sigma2 = ( 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0 ); "
        "direction = ( +0.0, +0.0, +1.0 ); angle = ( 180.0, 180.0 ); }}{}\n",
        p.x(), p.y(), p.z(), k + 1 < channels ? "," : "");
  }
  out << "    );\n"
         "    # The whole sphere: floor reflections come from below the horizon.\n"
         "    spatialfilters = ( { direction = ( +0.0, +0.0, +1.0 ); angle = ( 180.0, 180.0 ); } "
         ");\n"
         "    nThetas = 181;\n    gainMin = 0.25;\n};\n\n";

  out << "sne:\n{\n    b = 3;\n    alphaS = 0.1;\n    L = 150;\n    delta = 3.0;\n"
         "    alphaD = 0.1;\n};\n\n";

  out << "ssl:\n{\n"
      << fmt::format("    nPots = {};\n", o.potential_sources)
      << "    nMatches = 10;\n    probMin = 0.5;\n    nRefinedLevels = 1;\n    interpRate = 4;\n"
         "    scans = ( { level = 2; delta = -1; }, { level = 4; delta = -1; } );\n"
      << fmt::format("    potential: {{ format = \"json\"; interface: {{ {} }}; }};\n",
                     Interface(o.ssl))
      << "};\n\n";

  out << "sst:\n{\n    mode = \"kalman\";\n    add = \"dynamic\";\n"
         "    active = ( { weight = 1.0; mu = 0.3; sigma2 = 0.0025 } );\n"
         "    inactive = ( { weight = 1.0; mu = 0.15; sigma2 = 0.0025 } );\n"
         "    sigmaR2_prob = 0.0025;\n    sigmaR2_active = 0.0225;\n    sigmaR2_target = 0.0025;\n"
         "    Pfalse = 0.1;\n    Pnew = 0.1;\n    Ptrack = 0.8;\n"
         "    theta_new = 0.9;\n    N_prob = 5;\n    theta_prob = 0.8;\n"
         "    N_inactive = ( 150, 200, 250, 250 );\n    theta_inactive = 0.9;\n"
         "    kalman: { sigmaQ = 0.001; };\n"
         "    particle: { nParticles = 1000; st_alpha = 2.0; st_beta = 0.04; st_ratio = 0.5;\n"
         "                ve_alpha = 0.05; ve_beta = 0.2; ve_ratio = 0.3; ac_alpha = 0.5;\n"
         "                ac_beta = 0.2; ac_ratio = 0.2; Nmin = 0.7; };\n"
         "    target: ();\n"
      << fmt::format("    tracked: {{ format = \"json\"; interface: {{ {} }}; }};\n",
                     Interface(o.sst))
      << "};\n\n";

  out << "# Separation and classification: not used by rassl.\n"
         "sss:\n{\n    mode_sep = \"dds\";\n    mode_pf = \"ms\";\n    gain_sep = 1.0;\n"
         "    gain_pf = 10.0;\n    dds: { };\n    dgss: { mu = 0.01; lambda = 0.5; };\n"
         "    dmvdr: { };\n"
         "    ms: { alphaPmin = 0.07; eta = 0.5; alphaZ = 0.8; thetaWin = 0.3; alphaWin = 0.3;\n"
         "          maxAbsenceProb = 0.9; Gmin = 0.01; winSizeLocal = 3; winSizeGlobal = 23;\n"
         "          winSizeFrame = 256; };\n"
         "    ss: { Gmin = 0.01; Gmid = 0.9; Gslope = 10.0; };\n"
      << fmt::format(
             "    separated: {{ fS = {}; hopSize = {}; nBits = 16; interface: {{ type = "
             "\"blackhole\"; }}; }};\n"
             "    postfiltered: {{ fS = {}; hopSize = {}; nBits = 16; interface: {{ type = "
             "\"blackhole\"; }}; }};\n",
             rate, o.hop_size, rate, o.hop_size)
      << "};\n\n"
         "classify:\n{\n    frameSize = 1024;\n    winSize = 3;\n    tauMin = 32;\n    tauMax = "
         "200;\n"
         "    deltaTauMax = 7;\n    alpha = 0.3;\n    gamma = 0.05;\n    phiMin = 0.15;\n    r0 = "
         "0.2;\n"
         "    category: { format = \"undefined\"; interface: { type = \"blackhole\"; }; };\n};\n";
}

}  // namespace rassl::odas
