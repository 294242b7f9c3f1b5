// Named settings of the front-end and map models. The values imitate the
// hardware the paper used; they are set from that hardware, never tuned to
// make rassl's results look better (see the comments in sim/scenario/presets.cpp).
#pragma once

#include <optional>
#include <string_view>

#include "sim/scenario/scenario.h"

namespace rassl::sim {

// "ideal": no noise, no cap, no merging, no misses, no clutter.
// "paper": an 8-microphone cube array with ManyEars, as in the paper.
std::optional<FrontEndSpec> FrontEndPreset(std::string_view name);

// "ideal": the mesh surfaces exactly. "slam": a map built by RTAB-Map from a
// Kinect and a laser scanner, as in the paper (the default map model).
std::optional<MapModelSpec> MapModelPreset(std::string_view name);

}  // namespace rassl::sim
