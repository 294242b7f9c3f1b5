// The localizer's options on the command line (tools/localizer_options.h).
#include "tools/localizer_options.h"

#include <fmt/format.h>

#include <algorithm>

#include "tools/option_checks.h"

namespace rassl::tools {
namespace {

// The deepest reflection order accepted: beyond it the paths are longer than
// any room's energy bound allows, and a typo (--max-order 400) is refused.
constexpr int kMaxOrderCap = 16;

void AddTracerOptions(CLI::App* app, InverseTracerOptions& t, bool& no_air_absorption,
                      bool& no_planar_surfaces) {
  app->add_option("--max-order", t.max_order,
                  "reflections traced per signal (0: direct rays only, the baseline), 0.." +
                      std::to_string(kMaxOrderCap))
      ->capture_default_str()
      ->check(CLI::Range(0, kMaxOrderCap));
  app->add_option("--energy-bound-db", t.energy_bound_db,
                  "stop a path once its inverse energy exceeds the signal's own by this, dB (> 0)")
      ->capture_default_str()
      ->check(kFiniteNumber)
      ->check(kPositive);
  app->add_option("--max-length", t.max_length, "longest path traced, m (> 0)")
      ->capture_default_str()
      ->check(kFiniteNumber)
      ->check(kPositive);
  app->add_option("--normal-half-width", t.normal_half_width,
                  "half width h of the SVD normal neighbourhood, a cube of 2h+1 voxels, 1..8")
      ->capture_default_str()
      ->check(CLI::Range(1, 8));
  app->add_option("--absorption", t.surface_absorption,
                  "surface absorption alpha_s assumed at every reflection, in [0, 0.999] (the "
                  "inverse model divides by 1 - alpha_s)")
      ->capture_default_str()
      ->check(kFiniteNumber)
      ->check(CLI::Range(0.0, 0.999));
  app->add_option("--temperature", t.air.temperature_c, "air temperature, degrees Celsius")
      ->capture_default_str()
      ->check(kFiniteNumber)
      ->check(CLI::Range(-50.0, 60.0));
  app->add_option("--humidity", t.air.relative_humidity, "relative humidity, percent in [0, 100]")
      ->capture_default_str()
      ->check(kFiniteNumber)
      ->check(CLI::Range(0.0, 100.0));
  app->add_option("--edge-branches", t.max_edge_branches,
                  "branches per signal past edges its direction may have passed within "
                  "--direction-std (0: one path per signal, as in the paper), 0.." +
                      std::to_string(InverseTracerOptions::kMaxEdgeBranchesCap))
      ->capture_default_str()
      ->check(CLI::Range(0, InverseTracerOptions::kMaxEdgeBranchesCap));
  app->add_flag("--no-planar-surfaces", no_planar_surfaces,
                "reflect off the local SVD fit at every hit voxel, not off the plane of the map's "
                "segmented surface the voxel belongs to");
  app->add_flag("--no-air-absorption", no_air_absorption,
                "do not amplify energies by the air's absorption along the rays (paper Eq. 2)");
}

void AddFilterOptions(CLI::App* app, ParticleFilterOptions& f, std::string& init,
                      std::string& likelihood) {
  app->add_option("--particles", f.num_particles, "particle count W (>= 1)")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000000));
  app->add_option("--sigma-s", f.sigma_s, "largest prediction step std, m (> 0; the paper's 1 m)")
      ->capture_default_str()
      ->check(kFiniteNumber)
      ->check(kPositive);
  app->add_option("--sigma-s-scale", f.sigma_s_scale,
                  "prediction step per unit of cloud spread GV^(1/6) (> 0)")
      ->capture_default_str()
      ->check(kFiniteNumber)
      ->check(kPositive);
  app->add_option("--sigma-s-min", f.sigma_s_min, "smallest prediction step std, m (> 0)")
      ->capture_default_str()
      ->check(kFiniteNumber)
      ->check(kPositive);
  app->add_option("--sigma-w-scale", f.sigma_w_scale,
                  "likelihood width per unit of cloud spread: sigma_w = clamp(k GV^(1/6), min, "
                  "max) (> 0)")
      ->capture_default_str()
      ->check(kFiniteNumber)
      ->check(kPositive);
  app->add_option("--sigma-w-min", f.sigma_w_min, "smallest likelihood width, m (> 0)")
      ->capture_default_str()
      ->check(kFiniteNumber)
      ->check(kPositive);
  app->add_option("--sigma-w-max", f.sigma_w_max, "largest likelihood width, m (> 0)")
      ->capture_default_str()
      ->check(kFiniteNumber)
      ->check(kPositive);
  app->add_option("--sigma-c", f.sigma_c,
                  "convergence threshold on the generalized variance det(covariance), m^6 (> 0; "
                  "the paper's 0.01)")
      ->capture_default_str()
      ->check(kFiniteNumber)
      ->check(kPositive);
  app->add_option("--max-converged-std", f.max_converged_std,
                  "convergence also needs the largest std of the cloud below this, m (> 0)")
      ->capture_default_str()
      ->check(kFiniteNumber)
      ->check(kPositive);
  app->add_option("--max-iterations", f.max_iterations, "filter iterations per frame (>= 1)")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  app->add_option("--near-field-radius", f.near_field_radius,
                  "feet on a path's first segment nearer than this to the array are ignored, so "
                  "the microphones (where all rays meet) attract no particles, m (>= 0)")
      ->capture_default_str()
      ->check(kFiniteNumber)
      ->check(CLI::NonNegativeNumber);
  app->add_option("--init", init,
                  "particle initialisation: rays (along the first frame's rays) or uniform (over "
                  "the map's bounds)")
      ->capture_default_str()
      ->check(CLI::IsMember({"rays", "uniform"}));
  app->add_option("--likelihood", likelihood,
                  "robust: a product over signals of a cone kernel with an outlier floor, weighted "
                  "by energy; paper: the paper's Eq. 7, a sum over signals of a Gaussian of the "
                  "distance to the nearest ray")
      ->capture_default_str()
      ->check(CLI::IsMember({"robust", "paper"}));
  app->add_option("--direction-std", f.direction_std_deg,
                  "the front end's angular error sigma_theta, degrees in [0, 90]: the robust "
                  "likelihood's cone widens by it with the length travelled (a signal's own "
                  "direction_std_deg overrides it)")
      ->capture_default_str()
      ->check(kFiniteNumber)
      ->check(CLI::Range(0.0, 90.0));
  app->add_option("--elevation-std", f.elevation_std_deg,
                  "the robust likelihood's cone in the vertical, degrees in [0, 90], for signals "
                  "without their own direction_std_deg: at least this across the ray in the "
                  "vertical plane, --direction-std in the horizontal (0: a round cone)")
      ->capture_default_str()
      ->check(kFiniteNumber)
      ->check(CLI::Range(0.0, 90.0));
  app->add_option("--outlier-share", f.outlier_share,
                  "the robust likelihood's outlier floor per signal, in (0, 1)")
      ->capture_default_str()
      ->check(kFiniteNumber)
      ->check(CLI::Range(1e-6, 0.999));
  app->add_option("--energy-std-db", f.energy_std_db,
                  "the energies' consistency term: the spread of the source levels a point "
                  "implies through each signal (its energy, the inverse model's amplification and "
                  "the spreading over the length travelled) costs spread / (2 sigma_E^2), sigma_E "
                  "in dB in [0, 100] (0: off)")
      ->capture_default_str()
      ->check(kFiniteNumber)
      ->check(CLI::Range(0.0, 100.0));
  app->add_option("--delay-std", f.delay_std_m,
                  "the delays' consistency: where the observations give a signal's delay, it "
                  "explains a point only if (length travelled to the point - speed of sound x "
                  "delay) agrees with the frame's other signals' within this, m, in [0, 100] "
                  "(0: off)")
      ->capture_default_str()
      ->check(kFiniteNumber)
      ->check(CLI::Range(0.0, 100.0));
  app->add_option("--energy-exponent", f.energy_exponent,
                  "a signal's weight in the robust likelihood is (energy / the frame's "
                  "strongest)^this, in [0, 4] (0: all signals count the same)")
      ->capture_default_str()
      ->check(kFiniteNumber)
      ->check(CLI::Range(0.0, 4.0));
}

}  // namespace

void AddLocalizerOptions(CLI::App* app, LocalizerCliOptions& cli) {
  AddTracerOptions(app, cli.options.tracer, cli.no_air_absorption, cli.no_planar_surfaces);
  AddFilterOptions(app, cli.options.filter, cli.init, cli.likelihood);
  app->add_option(
         "--pool-frames", cli.options.pool_frames,
         "paths of the last K frames (silent ones included) pooled into each update (>= 1)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  app->add_option("--challenge-evidence", cli.options.challenge_evidence,
                  "a fresh cloud run beside the tracked one replaces it once its summed lead "
                  "(robust log-likelihood at the means, less --challenge-drift a frame) reaches "
                  "this (0: off), in [0, " +
                      fmt::format("{:g}", LocalizerOptions::kMaxChallengeEvidence) + "]")
      ->capture_default_str()
      ->check(kFiniteNumber)
      ->check(CLI::Range(0.0, LocalizerOptions::kMaxChallengeEvidence));
  app->add_option("--challenge-drift", cli.options.challenge_drift,
                  "what the challenger's lead must exceed each frame to add to its evidence, in "
                  "[0, " +
                      fmt::format("{:g}", LocalizerOptions::kMaxChallengeEvidence) + "]")
      ->capture_default_str()
      ->check(kFiniteNumber)
      ->check(CLI::Range(0.0, LocalizerOptions::kMaxChallengeEvidence));
  app->add_option("--process-noise", cli.options.process_noise,
                  "random walk of the source between updates, m/sqrt(s) (>= 0): silent frames "
                  "grow the covariance by its square per second")
      ->capture_default_str()
      ->check(kFiniteNumber)
      ->check(CLI::NonNegativeNumber);
}

void FinishLocalizerOptions(const std::string& command, LocalizerCliOptions& cli) {
  cli.options.tracer.air_absorption = !cli.no_air_absorption;
  cli.options.tracer.planar_surfaces = !cli.no_planar_surfaces;
  // One sigma_theta: the cone's width and the edges a ray may have passed.
  cli.options.tracer.edge_angle_deg =
      std::min(cli.options.filter.direction_std_deg, InverseTracerOptions::kMaxEdgeAngleDeg);
  cli.options.filter.init =
      cli.init == "uniform" ? ParticleInit::kUniform : ParticleInit::kAlongRays;
  cli.options.filter.likelihood =
      cli.likelihood == "paper" ? LikelihoodModel::kPaper : LikelihoodModel::kRobust;
  const std::string problem = cli.options.Validate();
  if (!problem.empty()) throw CLI::ValidationError(command, problem);
}

}  // namespace rassl::tools
