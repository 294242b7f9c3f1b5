// Octave-band absorption coefficients for generated worlds.
//
// The 125 Hz .. 4 kHz values are the classic rows of the table of sound
// absorption coefficients that architectural-acoustics textbooks have
// reproduced for decades (M. D. Egan, "Architectural Acoustics", McGraw-Hill
// 1988, appendix; F. A. Everest and K. C. Pohlmann, "Master Handbook of
// Acoustics", table of absorption coefficients; the same rows on the
// HyperPhysics page "Sound absorption coefficients" and in the sengpielaudio
// table), and R. F. Barron, "Industrial Noise Control and Acoustics" (2003),
// appendix D, which the shipped scenes already cite. They were copied from
// these secondary tabulations, not re-measured or re-checked here against a
// primary print; a row's `source` names the tabulation it follows. The
// ceiling tile is the shipped classroom's NRC 0.55 grade (scenes/classroom).
// Published tables stop at 4 kHz, so the 8 kHz value repeats the 4 kHz one,
// as the shipped scenes do.
#include "sim/worlds/materials_table.h"

#include <vector>

namespace rassl::sim {
namespace {

constexpr std::string_view kClassicTable =
    "classic absorption table (Egan, Architectural Acoustics, 1988, appendix; Everest & "
    "Pohlmann, Master Handbook of Acoustics; HyperPhysics 'Sound absorption coefficients')";
constexpr std::string_view kBarron =
    "R. F. Barron, Industrial Noise Control and Acoustics (2003), appendix D";
constexpr std::string_view kClassroomTile =
    "NRC 0.55 mineral-fibre tile as in scenes/classroom (generic practitioners' values; "
    "manufacturers list NRC 0.50-0.70 for the grade)";

// 125, 250, 500, 1k, 2k, 4k, 8k (= 4k) Hz.
constexpr MaterialRow kRows[] = {
    {"brick_unglazed",
     "brick, unglazed",
     {0.03, 0.03, 0.03, 0.04, 0.05, 0.07, 0.07},
     kClassicTable},
    {"brick_painted",
     "brick, unglazed, painted",
     {0.01, 0.01, 0.02, 0.02, 0.02, 0.03, 0.03},
     kClassicTable},
    {"concrete_block_coarse",
     "concrete block, coarse",
     {0.36, 0.44, 0.31, 0.29, 0.39, 0.25, 0.25},
     kClassicTable},
    {"concrete_block_painted",
     "concrete block, painted",
     {0.10, 0.05, 0.06, 0.07, 0.09, 0.08, 0.08},
     kBarron},
    {"gypsum_board",
     "gypsum board, 1/2 in, nailed to 2 x 4 studs 16 in o.c.",
     {0.29, 0.10, 0.05, 0.04, 0.07, 0.09, 0.09},
     kClassicTable},
    {"plaster_smooth",
     "plaster, gypsum or lime, smooth finish on tile or brick",
     {0.013, 0.015, 0.02, 0.03, 0.04, 0.05, 0.05},
     kClassicTable},
    {"plaster_on_lath",
     "plaster, gypsum or lime, rough finish on lath",
     {0.14, 0.10, 0.06, 0.05, 0.04, 0.03, 0.03},
     kClassicTable},
    {"plywood_panel",
     "plywood paneling, 3/8 in thick",
     {0.28, 0.22, 0.17, 0.09, 0.10, 0.11, 0.11},
     kClassicTable},
    {"glass_heavy",
     "glass, large panes of heavy plate glass",
     {0.18, 0.06, 0.04, 0.03, 0.02, 0.02, 0.02},
     kClassicTable},
    {"concrete_floor",
     "concrete or terrazzo floor",
     {0.01, 0.01, 0.015, 0.02, 0.02, 0.02, 0.02},
     kClassicTable},
    {"linoleum_on_concrete",
     "linoleum, asphalt, rubber or cork tile on concrete",
     {0.02, 0.03, 0.03, 0.03, 0.03, 0.02, 0.02},
     kClassicTable},
    {"wood_floor", "wood floor", {0.15, 0.11, 0.10, 0.07, 0.06, 0.07, 0.07}, kClassicTable},
    {"carpet_on_concrete",
     "carpet, heavy, on concrete",
     {0.02, 0.06, 0.14, 0.37, 0.60, 0.65, 0.65},
     kClassicTable},
    {"carpet_on_pad",
     "carpet, heavy, on 40 oz hairfelt or foam rubber",
     {0.08, 0.24, 0.57, 0.69, 0.71, 0.73, 0.73},
     kClassicTable},
    {"mineral_tile",
     "suspended mineral-fibre acoustic tile, NRC 0.55",
     {0.32, 0.31, 0.52, 0.68, 0.73, 0.68, 0.68},
     kClassroomTile},
    {"solid_wood", "door, solid wood panel", {0.10, 0.07, 0.05, 0.04, 0.04, 0.04, 0.04}, kBarron},
};

// The rows by name, for the use lists below.
const MaterialRow* Row(std::string_view name) {
  for (const MaterialRow& row : kRows) {
    if (row.name == name) return &row;
  }
  return nullptr;
}

// Which rows each part of a room may take: walls and ceilings the hard and
// the treated finishes, floors the floor rows, obstacles what furniture,
// office partitions and structural pillars are made of.
std::vector<const MaterialRow*> Rows(std::initializer_list<std::string_view> names) {
  std::vector<const MaterialRow*> rows;
  for (std::string_view name : names) rows.push_back(Row(name));
  return rows;
}

}  // namespace

std::span<const MaterialRow* const> MaterialsFor(MaterialUse use) {
  static const std::vector<const MaterialRow*> walls =
      Rows({"brick_unglazed", "brick_painted", "concrete_block_coarse", "concrete_block_painted",
            "gypsum_board", "plaster_smooth", "plaster_on_lath", "plywood_panel", "glass_heavy"});
  static const std::vector<const MaterialRow*> floors =
      Rows({"concrete_floor", "linoleum_on_concrete", "wood_floor", "carpet_on_concrete",
            "carpet_on_pad"});
  static const std::vector<const MaterialRow*> ceilings =
      Rows({"mineral_tile", "gypsum_board", "plaster_smooth", "plaster_on_lath"});
  static const std::vector<const MaterialRow*> furniture = Rows({"solid_wood", "plywood_panel"});
  static const std::vector<const MaterialRow*> partitions =
      Rows({"gypsum_board", "plywood_panel", "glass_heavy"});
  static const std::vector<const MaterialRow*> pillars =
      Rows({"concrete_block_painted", "plaster_smooth", "brick_painted"});
  switch (use) {
    case MaterialUse::kWall:
      return walls;
    case MaterialUse::kFloor:
      return floors;
    case MaterialUse::kCeiling:
      return ceilings;
    case MaterialUse::kFurniture:
      return furniture;
    case MaterialUse::kPartition:
      return partitions;
    case MaterialUse::kPillar:
      return pillars;
  }
  return walls;
}

std::span<const MaterialRow> AllMaterials() { return kRows; }

}  // namespace rassl::sim
