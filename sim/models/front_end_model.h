// The model of a real direction-of-arrival front end (ManyEars, ODAS): what
// it reports of one frame's noise-free specular paths. It drops arrivals
// under its detection floor, cannot separate arrivals closer than its angular
// resolution, misses some, adds angular and energy error and spurious peaks,
// and reports at most a few directions, strongest first. Seeded: the same RNG
// state gives the same bits.
#pragma once

#include <Eigen/Core>
#include <random>
#include <vector>

#include "core/observation.h"
#include "core/truth.h"
#include "sim/scenario/scenario.h"

namespace rassl::sim {

// What the model did to one frame, step by step (counts of arrivals).
struct FrontEndSummary {
  int arrivals = 0;     // paths given, with energy > 0
  int below_floor = 0;  // dropped by the detection floor
  int merged = 0;       // absorbed into a stronger arrival within the merge angle
  int missed = 0;       // dropped by the miss probability
  int clutter = 0;      // spurious directions added
  int capped = 0;       // dropped by the cap on directions per frame
  int reported = 0;     // signals returned
};

struct FrontEndResult {
  std::vector<Signal> signals;  // strongest first; empty: a silent frame
  FrontEndSummary summary;
};

// Applies the front-end model to the paths of one frame (uses each path's
// direction_array, energy and frequency) and returns the reported signals,
// strongest first (empty: a silent frame). The spec's values must be valid
// (checked: probabilities in [0, 1], angles in [0, 180], noise >= 0, all
// finite); the scenario loader and the command line refuse bad ones first.
std::vector<Signal> ApplyFrontEndModel(const std::vector<PathTruth>& paths,
                                       const FrontEndSpec& spec, std::mt19937_64& rng);

// The same, with the summary of what each step did. Both draw the same
// random numbers, so they agree for the same RNG state.
FrontEndResult ApplyFrontEndModelWithSummary(const std::vector<PathTruth>& paths,
                                             const FrontEndSpec& spec, std::mt19937_64& rng);

// The von Mises-Fisher concentration whose angular error has the given
// standard deviation: for small angles E[theta^2] = 2 / kappa, so
// kappa = 2 / sigma^2 with sigma in radians. sigma must be > 0.
double VonMisesFisherKappa(double angular_noise_deg);

// One exact sample of the von Mises-Fisher distribution on the unit sphere
// with mean direction `mean` (unit) and concentration kappa > 0 (Wood 1994).
Eigen::Vector3d SampleVonMisesFisher(const Eigen::Vector3d& mean, double kappa,
                                     std::mt19937_64& rng);

}  // namespace rassl::sim
