// Tests of the inverse tracer's edge branches (InverseTracerOptions::
// max_edge_branches): a ray that meets an obstacle's edge its direction may
// have passed also goes on past it; a wall met face on, a floor met at a
// grazing angle and a hole of the map are no edges; and the filter reads a
// branched path's segments by their own start lengths.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "core/localize/inverse_ray_tracer.h"
#include "core/localize/particle_filter.h"
#include "core/voxel_map.h"
#include "tests/core/random_geometry.h"

namespace rassl {
namespace {

constexpr double kRes = 0.1;
constexpr int kNx = 50, kNy = 40, kNz = 25;  // a 5 x 4 x 2.5 m box of one-voxel walls

VoxelMap Box() {
  VoxelMap map(kRes);
  for (int x = 0; x <= kNx; ++x)
    for (int y = 0; y <= kNy; ++y)
      for (int z = 0; z <= kNz; ++z)
        if (x == 0 || x == kNx || y == 0 || y == kNy || z == 0 || z == kNz) map.Insert({x, y, z});
  return map;
}

// The box with a floor-to-ceiling pillar over x in [2.0, 2.5], y in [1.5, 2.0] m.
VoxelMap BoxWithPillar() {
  VoxelMap map = Box();
  for (int x = 20; x < 25; ++x)
    for (int y = 15; y < 20; ++y)
      for (int z = 1; z < kNz; ++z) map.Insert({x, y, z});
  return map;
}

Eigen::Vector3d Horizontal(double degrees) {
  const double a = degrees * M_PI / 180.0;
  return {std::cos(a), std::sin(a), 0.0};
}

double ClosestApproach(const std::vector<RaySegment>& segments, const Eigen::Vector3d& p) {
  double best = INFINITY;
  for (const RaySegment& s : segments) {
    const double l = std::clamp((p - s.origin).dot(s.direction), 0.0, s.length);
    best = std::min(best, (s.origin + l * s.direction - p).norm());
  }
  return best;
}

std::vector<RaySegment> Branch(const RayPath& path, int branch) {
  std::vector<RaySegment> out;
  for (const RaySegment& s : path.segments)
    if (s.branch == branch) out.push_back(s);
  return out;
}

std::string PathString(const RayPath& path) {
  std::ostringstream out;
  for (const RaySegment& s : path.segments)
    out << "\n  branch " << s.branch << " order " << s.order << " from " << s.origin.transpose()
        << " along " << s.direction.transpose() << " length " << s.length << " after "
        << s.start_length;
  return out.str();
}

// The array 1 m in front of the pillar's left face, level with its lower
// corner's top by 0.5 m. The source is 3 m away at -27.5 degrees, so the line
// to it passes 1 degree below the corner (at -26.57 degrees); the reported
// direction, 2.5 degrees off it (-25), meets the pillar's face 3.4 cm above
// the corner. Within the default 3 degrees a ray passes the corner.
const Eigen::Vector3d kArray(1.0, 2.0, 1.2);
const Eigen::Vector3d kSource = kArray + 3.0 * Horizontal(-27.5);

TEST(EdgeBranches, ARayThatMeetsAnEdgeWithinItsErrorAlsoGoesOnPastIt) {
  InverseTracerOptions options;
  const InverseRayTracer tracer(BoxWithPillar(), options);
  const TraceResult r = tracer.TraceWithSummary(kArray, Horizontal(-25.0), 1.0, 2000.0);
  ASSERT_GE(r.branches, 1) << PathString(r.path);
  // The ray as traced reflects off the pillar's face, back toward the
  // array's wall, far from the source (later reflections in this small box
  // pass within half a metre of it).
  const std::vector<RaySegment> ray = Branch(r.path, 0);
  ASSERT_GE(ray.size(), 2u);
  EXPECT_NEAR(ray[0].origin.x() + ray[0].length * ray[0].direction.x(), 2.0, kRes);
  EXPECT_LT(ray[1].direction.x(), 0.0);
  EXPECT_GT(ClosestApproach({ray[0], ray[1]}, kSource), 1.0) << PathString(r.path);
  EXPECT_GT(ClosestApproach(ray, kSource), 0.4) << PathString(r.path);
  // The branch leaves from the array past the corner, at the least deviation
  // that clears it: within the 3 degrees, and a few cm from the source.
  const std::vector<RaySegment> branch = Branch(r.path, 1);
  ASSERT_FALSE(branch.empty());
  EXPECT_EQ(branch[0].origin, kArray);
  EXPECT_EQ(branch[0].order, 0);
  EXPECT_EQ(branch[0].start_length, 0.0);
  const double tilt = std::acos(branch[0].direction.dot(Horizontal(-25.0))) * 180.0 / M_PI;
  EXPECT_GT(tilt, 1.57);
  EXPECT_LE(tilt, 3.0 + 1e-9);
  EXPECT_LT(ClosestApproach(branch, kSource), 0.1) << PathString(r.path);
  // Its later segments follow on from it, with their start lengths.
  for (size_t k = 1; k < branch.size(); ++k) {
    EXPECT_NEAR(branch[k].start_length, branch[k - 1].start_length + branch[k - 1].length, 1e-9);
    EXPECT_EQ(branch[k].order, branch[k - 1].order + 1);
  }
}

TEST(EdgeBranches, NoneWithTheOptionOffOrWhenTheErrorCannotReachTheEdge) {
  InverseTracerOptions off;
  off.max_edge_branches = 0;
  InverseTracerOptions on;
  const VoxelMap map = BoxWithPillar();
  const InverseRayTracer with(map, on), without(map, off);
  const TraceResult a = with.TraceWithSummary(kArray, Horizontal(-25.0), 1.0, 2000.0);
  const TraceResult b = without.TraceWithSummary(kArray, Horizontal(-25.0), 1.0, 2000.0);
  EXPECT_EQ(b.branches, 0);
  // The ray as traced is the same either way.
  const std::vector<RaySegment> ray = Branch(a.path, 0);
  ASSERT_EQ(ray.size(), b.path.segments.size());
  for (size_t k = 0; k < ray.size(); ++k) {
    EXPECT_EQ(ray[k].origin, b.path.segments[k].origin);
    EXPECT_EQ(ray[k].direction, b.path.segments[k].direction);
    EXPECT_EQ(ray[k].length, b.path.segments[k].length);
  }
  // A signal that says its direction is known to 1 degree still branches at
  // the tracer's 3 (a front end's own spread may leave out its bias); one
  // known to 0.5 degrees with the tracer's angle at 1 does not reach the
  // corner 2.5 degrees off (nor does a tracer angle of 0).
  EXPECT_GE(with.TraceWithSummary(kArray, Horizontal(-25.0), 1.0, 2000.0, 1.0).branches, 1);
  InverseTracerOptions narrow;
  narrow.edge_angle_deg = 1.0;
  const InverseRayTracer tight(map, narrow);
  const TraceResult c = tight.TraceWithSummary(kArray, Horizontal(-25.0), 1.0, 2000.0, 0.5);
  EXPECT_EQ(Branch(c.path, 1).size(), 0u) << PathString(c.path);
  narrow.edge_angle_deg = 0.0;
  EXPECT_EQ(InverseRayTracer(map, narrow)
                .TraceWithSummary(kArray, Horizontal(-25.0), 1.0, 2000.0)
                .branches,
            0);
}

TEST(EdgeBranches, AWallMetFaceOnAndAFloorMetAtAGrazingAngleAreNoEdges) {
  InverseTracerOptions options;
  options.max_order = 0;  // the first hit only
  const InverseRayTracer tracer(Box(), options);
  std::mt19937_64 rng(20261223);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int traced = 0;
  for (int i = 0; i < 500; ++i) {
    // From the middle of the room toward the middle part of a wall: no ray
    // within 6 degrees (the doubled tilt) of it reaches another wall's edge.
    const Eigen::Vector3d o(2.0 + unit(rng), 1.5 + unit(rng), 1.0 + 0.5 * unit(rng));
    const Eigen::Vector3d target(kNx * kRes, 1.0 + 2.0 * unit(rng), 0.7 + 1.1 * unit(rng));
    const TraceResult r = tracer.TraceWithSummary(o, (target - o).normalized(), 1.0, 2000.0);
    EXPECT_EQ(r.branches, 0) << PathString(r.path);
    // Toward the floor 2 to 6 degrees down from 0.3 m: a ray tilted up meets
    // the far wall, and none goes below the floor's plane.
    const Eigen::Vector3d low(0.5 + unit(rng), 1.0 + 2.0 * unit(rng), 0.3);
    const double down = (2.0 + 4.0 * unit(rng)) * M_PI / 180.0;
    const Eigen::Vector3d d(std::cos(down), 0.0, -std::sin(down));
    const TraceResult g = tracer.TraceWithSummary(low, d, 1.0, 2000.0);
    EXPECT_EQ(g.branches, 0) << PathString(g.path);
    traced += 2;
  }
  EXPECT_EQ(traced, 1000);
}

TEST(EdgeBranches, AHoleInAPartitionIsNoEdge) {
  // A partition across the room at x = 3.5 m, with single-voxel holes in a
  // tenth of its voxels (five times a `slam` map's share) and 1.5 m of room
  // behind it: a ray tilted by the 3 degrees may slip through a hole, but
  // the ray tilted by twice that mostly meets the partition again. Measured:
  // 14 of these 400 rays branch through holes, 100 without the doubled check.
  VoxelMap map = Box();
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int y = 1; y < kNy; ++y)
    for (int z = 1; z < kNz; ++z)
      if (unit(rng) >= 0.1) map.Insert({35, y, z});
  InverseTracerOptions options;
  options.max_order = 0;
  const InverseRayTracer tracer(map, options);
  int hit = 0, branched = 0;
  for (int i = 0; i < 400; ++i) {
    const Eigen::Vector3d o(1.0 + unit(rng), 1.5 + unit(rng), 1.0 + 0.5 * unit(rng));
    const Eigen::Vector3d target(3.5, 1.0 + 2.0 * unit(rng), 0.7 + 1.1 * unit(rng));
    const TraceResult r = tracer.TraceWithSummary(o, (target - o).normalized(), 1.0, 2000.0);
    const RaySegment& first = r.path.segments.front();
    hit += (first.origin + first.length * first.direction).x() < 3.6;
    branched += r.branches;
  }
  EXPECT_GT(hit, 320);  // the rest are aimed into a hole
  EXPECT_LE(branched, 25);
}

TEST(EdgeBranches, TheFilterReadsABranchedPathBySegment) {
  // A path whose ray reflects away at 1 m, and a branch from the array that
  // goes on to the source: the source explains the signal through the
  // branch, and the near field holds on the branch's first segment too.
  const Eigen::Vector3d array(0, 0, 0), source(3, 0.1, 0);
  RayPath path;
  path.segments.push_back(RaySegment{array, {0, 1, 0}, 1.0, 1.0, 0, 0.0, 0});
  path.segments.push_back(RaySegment{{0, 1, 0}, {0, 0, 1}, 1.0, 1.1, 1, 1.0, 0});
  path.segments.push_back(RaySegment{array, {1, 0, 0}, 4.0, 1.0, 0, 0.0, 1});
  path.segments.push_back(RaySegment{{4, 0, 0}, {-1, 0, 0}, 2.0, 1.1, 1, 4.0, 1});
  const SegmentSet set = MakeSegmentSet({path}, 1.0);
  ASSERT_EQ(set.num_paths(), 1u);
  ASSERT_EQ(set.num_segments(), 4u);
  EXPECT_EQ(set.s0, (std::vector<double>{0.0, 1.0, 0.0, 4.0}));
  EXPECT_EQ(set.lo, (std::vector<double>{1.0, 0.0, 1.0, 0.0}));
  ParticleFilterOptions options;
  const double floor = std::log(options.outlier_share);
  EXPECT_GT(ReferenceRobustLogLikelihood(source, set, 0.05, options), floor + 1.0);
  // Near the array, on the branch's first segment: the floor only.
  EXPECT_NEAR(ReferenceRobustLogLikelihood({0.5, 0, 0}, set, 0.05, options), floor, 1e-9);
}

}  // namespace
}  // namespace rassl
