// A generated world as a scenario file (the format of scenes/README.md), so
// that every tool that reads scenarios reads a suite's worlds too.
#pragma once

#include <string>

#include "sim/worlds/suite_file.h"
#include "sim/worlds/world_generator.h"

namespace rassl::sim {

// The scenario TOML of `world`, its mesh named `mesh_file` (relative to the
// scenario's folder). Numbers are written in the shortest form that reads
// back to the same double, so the text is a fixed function of the world.
std::string WorldScenarioToml(const GeneratedWorld& world, const SuiteSpec& suite,
                              const std::string& mesh_file);

}  // namespace rassl::sim
