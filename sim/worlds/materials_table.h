// The surface materials the world generator draws from: published octave-band
// energy absorption coefficients, each row with the source it was taken from
// (sim/worlds/materials_table.cpp). They feed the scenario's [materials] table, the
// only absorption model the simulator has (sim/scenario/scenario.h: one coefficient in
// [0, 1] per octave band 125 Hz .. 8 kHz, per surface name).
#pragma once

#include <array>
#include <span>
#include <string_view>

namespace rassl::sim {

// Where in a room a material may be used.
enum class MaterialUse { kWall, kFloor, kCeiling, kFurniture, kPartition, kPillar };

struct MaterialRow {
  std::string_view name;             // short identifier, e.g. "painted_concrete_block"
  std::string_view description;      // what it is, as the source names it
  std::array<double, 7> absorption;  // 125 Hz .. 8 kHz (kOctaveBandsHz)
  std::string_view source;           // where the numbers come from
};

// The rows usable for `use`, in a fixed order (the generator draws an index).
std::span<const MaterialRow* const> MaterialsFor(MaterialUse use);

// Every row once, in table order.
std::span<const MaterialRow> AllMaterials();

}  // namespace rassl::sim
