// The localizer's options on the command line, shared by `rassl localize` and
// `rassl evaluate`: one option per parameter of core/localize/localizer.h,
// each with its default and unit, every bad value a usage error (status 2).
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "core/localize/localizer.h"

namespace rassl::tools {

// What the options fill: the localizer's options, and the spellings that are
// turned into them once the command line is parsed (FinishLocalizerOptions).
struct LocalizerCliOptions {
  LocalizerOptions options;
  std::string init = "rays";
  std::string likelihood = "robust";
  bool no_air_absorption = false;
  bool no_planar_surfaces = false;
};

// Adds the tracer, filter and tracking options (not --seed) to `app`.
void AddLocalizerOptions(CLI::App* app, LocalizerCliOptions& cli);

// Turns the spellings into options and validates the whole; throws
// CLI::ValidationError (a usage error) naming the command and the problem.
void FinishLocalizerOptions(const std::string& command, LocalizerCliOptions& cli);

}  // namespace rassl::tools
