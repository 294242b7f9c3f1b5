// Tests of core/inverse_ray_tracer against closed-form geometry in a
// voxelized box: the mirror law at every wall (unfolded straight lines), the
// image-source round trip (a known specular path inverted from its arrival
// direction and energy reaches its source with the source's energy), every
// stop condition, and options validation. The box is built here by filling
// the voxels of its six wall planes (not with the sim voxelizer).
#include "core/localize/inverse_ray_tracer.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "core/air.h"
#include "core/observation.h"
#include "core/voxel_map.h"
#include "tests/core/random_geometry.h"

namespace rassl {
namespace {

constexpr double kRes = 0.1;
// Wall layers at keys 0 and kN* per axis; their centre planes are the
// effective surfaces (the fitted plane passes through the voxel centres).
constexpr int kNx = 50, kNy = 40, kNz = 25;

struct Walls {
  Eigen::Vector3d lo, hi;  // the wall planes per axis
};

// The centre planes of the box's wall layers.
Walls LayerCentres() {
  return {Eigen::Vector3d::Constant(0.5 * kRes),
          (Eigen::Vector3d(kNx, kNy, kNz) + Eigen::Vector3d::Constant(0.5)) * kRes};
}

// The voxels of the six planes of `walls`: for each plane the layer of
// voxels containing it, over the box's whole extent. Optionally no ceiling.
VoxelMap BoxMap(const Walls& walls, bool ceiling = true) {
  VoxelMap map(kRes);
  const VoxelKey lo = map.KeyOf(walls.lo), hi = map.KeyOf(walls.hi);
  for (int x = lo.x; x <= hi.x; ++x)
    for (int y = lo.y; y <= hi.y; ++y)
      for (int z = lo.z; z <= hi.z; ++z) {
        if (x == lo.x || x == hi.x || y == lo.y || y == hi.y || z == lo.z || (ceiling && z == hi.z))
          map.Insert({x, y, z});
      }
  return map;
}

// Folds a coordinate into [lo, hi] by mirror reflections (the unfolded
// lattice of a box).
double Fold(double x, double lo, double hi) {
  const double w = hi - lo;
  double u = std::fmod(x - lo, 2.0 * w);
  if (u < 0.0) u += 2.0 * w;
  if (u > w) u = 2.0 * w - u;
  return lo + u;
}
Eigen::Vector3d Fold(const Eigen::Vector3d& p, const Walls& walls) {
  return {Fold(p.x(), walls.lo.x(), walls.hi.x()), Fold(p.y(), walls.lo.y(), walls.hi.y()),
          Fold(p.z(), walls.lo.z(), walls.hi.z())};
}

// Where the straight unfolded line a -> b crosses mirror planes: its
// specular reflections in the box, in order.
struct Reflection {
  double s;               // parameter on a -> b
  int axis;               // the wall's axis
  Eigen::Vector3d point;  // folded into the box
  double edge_distance;   // distance from the point to the nearest other wall
};
std::vector<Reflection> Reflections(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                    const Walls& walls) {
  std::vector<Reflection> out;
  for (int i = 0; i < 3; ++i) {
    const double w = walls.hi[i] - walls.lo[i];
    if (b[i] == a[i]) continue;
    const double dir = b[i] > a[i] ? 1.0 : -1.0;
    for (double j = std::floor((a[i] - walls.lo[i]) / w) + (dir > 0 ? 1 : 0);; j += dir) {
      const double plane = walls.lo[i] + j * w;
      const double s = (plane - a[i]) / (b[i] - a[i]);
      if (s <= 0.0) continue;
      if (s >= 1.0) break;
      out.push_back({s, i, Eigen::Vector3d::Zero(), 0.0});
    }
  }
  std::sort(out.begin(), out.end(),
            [](const Reflection& x, const Reflection& y) { return x.s < y.s; });
  for (Reflection& r : out) {
    r.point = Fold(a + r.s * (b - a), walls);
    r.edge_distance = 1e300;
    for (int j = 0; j < 3; ++j) {
      if (j == r.axis) continue;
      r.edge_distance =
          std::min({r.edge_distance, r.point[j] - walls.lo[j], walls.hi[j] - r.point[j]});
    }
  }
  return out;
}

// The image of `source` with lattice indices n (order |nx| + |ny| + |nz|).
Eigen::Vector3d Image(const Eigen::Vector3d& source, const Eigen::Vector3i& n, const Walls& walls) {
  Eigen::Vector3d image;
  for (int i = 0; i < 3; ++i) {
    const double w = walls.hi[i] - walls.lo[i], u = source[i] - walls.lo[i];
    image[i] = n[i] % 2 == 0 ? walls.lo[i] + n[i] * w + u : walls.lo[i] + (n[i] + 1) * w - u;
  }
  return image;
}

using testing::RandomUnit;

Eigen::Vector3d RandomInside(const Walls& walls, double margin, std::mt19937_64& rng) {
  Eigen::Vector3d p;
  for (int i = 0; i < 3; ++i)
    p[i] = std::uniform_real_distribution<double>(walls.lo[i] + margin, walls.hi[i] - margin)(rng);
  return p;
}

// The segments of a path, for failure messages.
std::string PathString(const RayPath& path) {
  std::ostringstream out;
  for (const RaySegment& s : path.segments)
    out << "\n  order " << s.order << " from " << s.origin.transpose() << " along "
        << s.direction.transpose() << " length " << s.length << " energy " << s.energy;
  return out.str();
}

// Reflection points closer than this to another wall see that wall in their
// SVD cube (half-width h plus the voxel itself and rounding).
double EdgeMargin(int h) { return (h + 1.5) * kRes; }

TEST(InverseRayTracer, ReflectsWithTheMirrorLawAtEveryWall) {
  // Walls on voxel-centre planes: away from edges the fitted normals are the
  // axes and the reflection points lie on the planes, so the traced path must
  // match the unfolded straight line to rounding.
  constexpr double kPointTolerance = 1e-9;  // m; exact planes, double rounding only
  const Walls walls = LayerCentres();
  InverseTracerOptions options;
  options.air_absorption = false;
  const InverseRayTracer tracer(BoxMap(walls), options);
  std::mt19937_64 rng(31);
  int compared = 0;
  for (int ray = 0; ray < 300; ++ray) {
    const Eigen::Vector3d o = RandomInside(walls, 0.3, rng), d = RandomUnit(rng);
    const RayPath path = tracer.Trace(o, d, 1.0, 1000.0);
    const std::vector<Reflection> expected = Reflections(o, o + 40.0 * d, walls);
    Eigen::Vector3d dir = d;
    for (int k = 1; k < static_cast<int>(path.segments.size()) && k <= 4; ++k) {
      const Reflection& r = expected[k - 1];
      if (r.edge_distance < EdgeMargin(options.normal_half_width)) break;
      dir[r.axis] = -dir[r.axis];  // the mirror law on an axis-aligned wall
      const RaySegment& seg = path.segments[k];
      EXPECT_LT((seg.origin - r.point).norm(), kPointTolerance)
          << "ray " << ray << " reflection " << k << ": traced " << seg.origin.transpose()
          << " expected " << r.point.transpose();
      EXPECT_LT((seg.direction - dir).norm(), 1e-9) << "ray " << ray << " reflection " << k;
      EXPECT_EQ(seg.order, k);
      // The previous segment ends where this one starts.
      const RaySegment& prev = path.segments[k - 1];
      EXPECT_LT((prev.origin + prev.length * prev.direction - seg.origin).norm(), 1e-9);
      ++compared;
    }
  }
  EXPECT_GT(compared, 400) << "too few reflections away from edges were compared";
}

// Reflection-point errors of the two models against walls at random sub-voxel
// offsets (the first reflection, away from edges), in voxels.
struct PointError {
  double mean = 0.0, max = 0.0;
  int count = 0;
};
PointError MeasureReflectionPoints(ReflectionPoint mode, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> offset(0.0, kRes);
  PointError error;
  for (int box = 0; box < 10; ++box) {
    Walls walls{Eigen::Vector3d(offset(rng), offset(rng), offset(rng)),
                Eigen::Vector3d(kNx * kRes + offset(rng), kNy * kRes + offset(rng),
                                kNz * kRes + offset(rng))};
    InverseTracerOptions options;
    options.reflection_point = mode;
    // The local fit's plane against the voxel entry point (the segmented
    // planes would replace the first by the wall's own plane).
    options.planar_surfaces = false;
    const InverseRayTracer tracer(BoxMap(walls), options);
    for (int ray = 0; ray < 100; ++ray) {
      const Eigen::Vector3d o = RandomInside(walls, 0.3, rng), d = RandomUnit(rng);
      const std::vector<Reflection> expected = Reflections(o, o + 40.0 * d, walls);
      if (expected.front().edge_distance < EdgeMargin(options.normal_half_width)) continue;
      const RayPath path = tracer.Trace(o, d, 1.0, 1000.0);
      if (path.segments.size() < 2) continue;
      const double e = (path.segments[1].origin - expected.front().point).norm() / kRes;
      error.mean += e;
      error.max = std::max(error.max, e);
      ++error.count;
    }
  }
  error.mean /= error.count;
  return error;
}

TEST(InverseRayTracer, FittedPlaneReflectionPointsBeatVoxelEntryPoints) {
  // A wall plane anywhere inside its voxel layer: the fitted plane (through
  // the layer's centres) is at most half a voxel off it, the entry face up
  // to a whole voxel; along the ray both grow by 1 / cos(incidence).
  const PointError plane = MeasureReflectionPoints(ReflectionPoint::kFittedPlane, 77);
  const PointError entry = MeasureReflectionPoints(ReflectionPoint::kVoxelEntry, 77);
  std::cout << "reflection point error (voxels, " << plane.count
            << " first reflections): fitted plane mean " << plane.mean << " max " << plane.max
            << "; voxel entry mean " << entry.mean << " max " << entry.max << "\n";
  EXPECT_GT(plane.count, 500);
  EXPECT_LT(plane.mean, entry.mean);
  // Bounds: measured means (printed) plus ~20%.
  EXPECT_LT(plane.mean, 0.5);
  EXPECT_LT(entry.mean, 0.9);
}

// The image-source round trip for one box: every specular path of order
// 0..4 from source to array, inverted from its arrival direction and energy.
struct RoundTrip {
  int paths = 0, reached = 0;              // all paths
  int clear_paths = 0, clear_reached = 0;  // paths with no reflection near an edge
  double max_energy_error = 0.0;           // relative, over clear paths that reached
};
RoundTrip RunRoundTrip(const VoxelMap& map, const Walls& walls, const InverseTracerOptions& options,
                       const Eigen::Vector3d& source, const Eigen::Vector3d& array,
                       double frequency, bool expect_clear_reach = true) {
  constexpr double kReach = 2.0 * kRes;  // the source within 2 voxels of its segment
  constexpr double kE0 = 1.0;
  const InverseRayTracer tracer(map, options);
  const double m = options.air_absorption ? AirAttenuation(frequency, options.air) : 0.0;
  RoundTrip result;
  for (int nx = -4; nx <= 4; ++nx)
    for (int ny = -4; ny <= 4; ++ny)
      for (int nz = -4; nz <= 4; ++nz) {
        const int k = std::abs(nx) + std::abs(ny) + std::abs(nz);
        if (k > options.max_order) continue;
        // The forward path: its length, arrival direction and arrival energy.
        const Eigen::Vector3d image = Image(source, {nx, ny, nz}, walls);
        const double length = (image - array).norm();
        const Eigen::Vector3d arrival = (image - array) / length;
        const double energy =
            kE0 * std::pow(1.0 - options.surface_absorption, k) * std::exp(-m * length);
        const std::vector<Reflection> reflections = Reflections(array, image, walls);
        EXPECT_EQ(static_cast<int>(reflections.size()), k);
        bool clear = true;
        for (const Reflection& r : reflections)
          clear = clear && r.edge_distance >= EdgeMargin(options.normal_half_width);

        // Inverted: segment k must pass the source with the source's energy.
        const RayPath path = tracer.Trace(array, arrival, energy, frequency);
        bool reached = false;
        double energy_error = 0.0;
        if (static_cast<int>(path.segments.size()) > k) {
          const RaySegment& seg = path.segments[k];
          const double l = (source - seg.origin).dot(seg.direction);
          const double miss = (seg.origin + l * seg.direction - source).norm();
          reached = l >= -kReach && l <= seg.length + kReach && miss <= kReach;
          energy_error = std::abs(seg.energy * std::exp(m * l) / kE0 - 1.0);
        }
        ++result.paths;
        result.reached += reached;
        if (clear) {
          ++result.clear_paths;
          result.clear_reached += reached;
          if (reached) result.max_energy_error = std::max(result.max_energy_error, energy_error);
          if (expect_clear_reach) {
            EXPECT_TRUE(reached) << "image (" << nx << ", " << ny << ", " << nz << ") source "
                                 << source.transpose() << " array " << array.transpose();
          }
        }
      }
  return result;
}

TEST(InverseRayTracer, ImageSourcePathsInvertedReachTheirSourceWithItsEnergy) {
  // Walls on voxel-centre planes; air absorption at 8 kHz and alpha_s = 0.3 so
  // that a wrong order or length would change the energy by >= 0.5%.
  constexpr double kEnergyTolerance = 1e-6;  // relative; exact planes, rounding only
  const Walls walls = LayerCentres();
  const VoxelMap map = BoxMap(walls);
  InverseTracerOptions options;
  options.surface_absorption = 0.3;
  std::mt19937_64 rng(2018);
  RoundTrip total;
  for (int trial = 0; trial < 6; ++trial) {
    const Eigen::Vector3d source = RandomInside(walls, 0.5, rng);
    const Eigen::Vector3d array = RandomInside(walls, 0.5, rng);
    const RoundTrip r = RunRoundTrip(map, walls, options, source, array, 8000.0);
    total.paths += r.paths;
    total.reached += r.reached;
    total.clear_paths += r.clear_paths;
    total.clear_reached += r.clear_reached;
    total.max_energy_error = std::max(total.max_energy_error, r.max_energy_error);
  }
  std::cout << "round trip: " << total.clear_reached << " of " << total.clear_paths
            << " paths clear of edges reached their source (max energy error "
            << total.max_energy_error << "); " << total.reached << " of " << total.paths
            << " paths in all\n";
  EXPECT_GT(total.clear_paths, 300);
  EXPECT_EQ(total.clear_reached, total.clear_paths);
  EXPECT_LT(total.max_energy_error, kEnergyTolerance);
}

// A box whose walls are voxelized from jittered planes (N(0, jitter) voxels
// along the normal, sampled every 0.2 voxel): a noisy map.
VoxelMap NoisyBoxMap(const Walls& walls, double jitter, std::mt19937_64& rng) {
  VoxelMap map(kRes);
  std::normal_distribution<double> noise(0.0, jitter * kRes);
  const double step = 0.2 * kRes;
  for (int axis = 0; axis < 3; ++axis) {
    const int a = (axis + 1) % 3, b = (axis + 2) % 3;
    for (const double plane : {walls.lo[axis], walls.hi[axis]})
      for (double u = walls.lo[a]; u <= walls.hi[a]; u += step)
        for (double v = walls.lo[b]; v <= walls.hi[b]; v += step) {
          Eigen::Vector3d p;
          p[axis] = plane + noise(rng);
          p[a] = u;
          p[b] = v;
          map.Insert(map.KeyOf(p));
        }
  }
  return map;
}

TEST(InverseRayTracer, NormalHalfWidthChoiceByRoundTrip) {
  // The share of all image paths (edges included) that reach their source,
  // for h = 1, 2, 3, on the exact box and on a jittered one: the measurement
  // behind the default normal_half_width (printed; the default must not be
  // worse than the others by more than 6 points).
  constexpr double kJitter = 0.15;  // voxels; the "slam" map preset moves ~1 voxel in 20
  const Walls walls = LayerCentres();
  std::mt19937_64 rng(404);
  const VoxelMap exact = BoxMap(walls);
  const VoxelMap noisy = NoisyBoxMap(walls, kJitter, rng);
  std::vector<Eigen::Vector3d> sources, arrays;
  for (int i = 0; i < 6; ++i) {
    sources.push_back(RandomInside(walls, 0.5, rng));
    arrays.push_back(RandomInside(walls, 0.5, rng));
  }
  double share[4][4] = {};  // [exact, jittered, exact adaptive, jittered adaptive][h]
  for (int which = 0; which < 4; ++which) {
    for (int h = 1; h <= 3; ++h) {
      InverseTracerOptions options;
      options.normal_half_width = h;
      options.adaptive_normal_width = which >= 2;
      options.planar_surfaces = false;  // the choice of h is the local fit's
      int paths = 0, reached = 0;
      for (size_t i = 0; i < sources.size(); ++i) {
        const RoundTrip r = RunRoundTrip(which % 2 == 0 ? exact : noisy, walls, options, sources[i],
                                         arrays[i], 4000.0, /*expect_clear_reach=*/false);
        paths += r.paths;
        reached += r.reached;
      }
      share[which][h] = 100.0 * reached / paths;
      std::cout << (which % 2 == 0 ? "exact" : "jittered") << (which >= 2 ? " adaptive" : "")
                << " box, h = " << h << ": " << reached << " of " << paths
                << " paths reach the source (" << share[which][h] << "%)\n";
    }
  }
  // The default (adaptive, h = 3) within 6 points of the best configuration
  // on both boxes (measured: exact 74.9% vs 75.6% for fixed h = 1, jittered
  // 43.9% vs 49.0%, 41.9% vs 46.6% before reflected rays passed through the
  // surface they leave, which raised every jittered share); fixed h = 1 is
  // not the default because on tilted planes it errs by 13 deg at p95
  // (surface_normals_test) where h = 3 errs by 2.
  const InverseTracerOptions defaults;
  ASSERT_TRUE(defaults.adaptive_normal_width);
  const int chosen = defaults.normal_half_width;
  for (int box = 0; box < 2; ++box) {
    double best = 0.0;
    for (int which = box; which < 4; which += 2)
      for (int h = 1; h <= 3; ++h) best = std::max(best, share[which][h]);
    EXPECT_GE(share[box + 2][chosen] + 6.0, best) << (box == 0 ? "exact" : "jittered") << " box";
  }
}

// A floor as SLAM maps it: holes (missing voxels) and a second layer in
// places. A ray that reflects off it goes on upward through the floor's own
// voxels; it must not meet the next voxel of the floor a few centimetres on
// and be turned back down into it (a segment under a voxel long, then the
// ray heading into the floor again), as it was before the tracer passed
// through the surface a ray leaves.
TEST(InverseRayTracer, ARayReflectedOffAHoledFloorIsNotTurnedBackIntoIt) {
  const Walls walls = LayerCentres();
  VoxelMap map = BoxMap(walls);
  std::mt19937_64 rng(20261222);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const int floor_z = map.KeyOf(walls.lo).z;
  for (int x = 1; x < kNx; ++x) {
    for (int y = 1; y < kNy; ++y) {
      const double u = unit(rng);
      if (u < 0.15) map.Erase({x, y, floor_z});       // a hole
      if (u > 0.85) map.Insert({x, y, floor_z + 1});  // a second layer
    }
  }
  InverseTracerOptions options;
  options.max_order = 2;
  const InverseRayTracer tracer(map, options);
  int floor_reflections = 0, turned_back = 0;
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d o = RandomInside(walls, 0.5, rng);
    Eigen::Vector3d d = RandomUnit(rng);
    d.z() = -std::abs(d.z()) - 0.2;  // toward the floor, at least ~11 degrees down
    const RayPath path = tracer.Trace(o, d.normalized(), 1.0, 2000.0);
    if (path.segments.size() < 3) continue;
    const RaySegment& in = path.segments[0];
    const Eigen::Vector3d at = in.origin + in.length * in.direction;
    if (at.z() > walls.lo.z() + 2 * kRes || path.segments[1].direction.z() <= 0.0) continue;
    ++floor_reflections;
    turned_back += path.segments[1].length < kRes && path.segments[2].direction.z() < 0.0;
  }
  EXPECT_GT(floor_reflections, 1000);
  EXPECT_EQ(turned_back, 0) << "of " << floor_reflections << " floor reflections";
}

TEST(InverseRayTracer, StopsAtMaxOrder) {
  const Walls walls = LayerCentres();
  InverseTracerOptions options;
  options.max_order = 2;
  const InverseRayTracer tracer(BoxMap(walls), options);
  std::mt19937_64 rng(1);
  int trapped = 0;  // paths that end in a corner first
  for (int i = 0; i < 50; ++i) {
    const TraceResult r =
        tracer.TraceWithSummary(RandomInside(walls, 0.3, rng), RandomUnit(rng), 1.0, 2000.0);
    if (r.stop == TraceStop::kTrapped) {
      ++trapped;
      continue;
    }
    EXPECT_EQ(r.stop, TraceStop::kMaxOrder) << PathString(r.path);
    ASSERT_EQ(r.path.segments.size(), 3u);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(r.path.segments[k].order, k);
  }
  EXPECT_LE(trapped, 3);
  // Order 0: the direct ray only, ending at the first wall.
  options.max_order = 0;
  const InverseRayTracer direct(BoxMap(walls), options);
  const TraceResult r =
      direct.TraceWithSummary({2.0, 2.0, 1.0}, Eigen::Vector3d::UnitX(), 1.0, 2000.0);
  ASSERT_EQ(r.path.segments.size(), 1u);
  EXPECT_NEAR(r.path.segments[0].length, walls.hi.x() - 2.0, 1e-9);
}

TEST(InverseRayTracer, StopsAtTheEnergyBound) {
  // alpha_s = 0.5 doubles the energy per reflection (3.01 dB); a 7 dB bound
  // allows energies 1, 2, 4 and stops before 8.
  const Walls walls = LayerCentres();
  InverseTracerOptions options;
  options.max_order = 10;
  options.surface_absorption = 0.5;
  options.air_absorption = false;
  options.energy_bound_db = 7.0;
  // The local fits: with the walls' planes a ray that meets a corner is
  // trapped there (TraceStop::kTrapped) before the bound can act.
  options.planar_surfaces = false;
  const InverseRayTracer tracer(BoxMap(walls), options);
  std::mt19937_64 rng(2);
  for (int i = 0; i < 50; ++i) {
    const TraceResult r =
        tracer.TraceWithSummary(RandomInside(walls, 0.3, rng), RandomUnit(rng), 1.0, 2000.0);
    EXPECT_EQ(r.stop, TraceStop::kEnergyBound) << PathString(r.path);
    // The ray as traced, and any edge branch (near a corner, where the
    // local fit tilts), stop at the same bound.
    ASSERT_GE(r.path.segments.size(), 3u) << PathString(r.path);
    for (int k = 0; k < 3; ++k) EXPECT_DOUBLE_EQ(r.path.segments[k].energy, std::pow(2.0, k));
    for (const RaySegment& s : r.path.segments) {
      EXPECT_EQ(s.branch == 0, &s - r.path.segments.data() < 3) << PathString(r.path);
      EXPECT_LT(s.order, 3) << PathString(r.path);
      EXPECT_DOUBLE_EQ(s.energy, std::pow(2.0, s.order));
    }
  }
}

TEST(InverseRayTracer, EnergyFollowsEquationsTwoAndThree) {
  // i^{k+1} = i^k exp(m(f) l_k) / (1 - alpha_s) segment by segment.
  const Walls walls = LayerCentres();
  InverseTracerOptions options;
  options.surface_absorption = 0.2;
  const InverseRayTracer tracer(BoxMap(walls), options);
  const double f = 6000.0, m = AirAttenuation(f, options.air);
  ASSERT_GT(m, 0.0);
  std::mt19937_64 rng(3);
  int full = 0;  // rays (branch 0) of all 5 segments (others end trapped in a corner)
  for (int i = 0; i < 50; ++i) {
    const RayPath path = tracer.Trace(RandomInside(walls, 0.3, rng), RandomUnit(rng), 0.25, f);
    ASSERT_GE(path.segments.size(), 2u);
    EXPECT_DOUBLE_EQ(path.segments[0].energy, 0.25);
    for (size_t k = 1; k < path.segments.size(); ++k) {
      const RaySegment& s = path.segments[k];
      const RaySegment& prev = path.segments[k - 1];
      if (s.branch == prev.branch) {
        EXPECT_NEAR(s.energy, prev.energy * std::exp(m * prev.length) / 0.8, 1e-12)
            << PathString(path);
        continue;
      }
      // An edge branch (a ray leaving a wall next to the floor clips the
      // floor's voxels) goes on unreflected: it starts as a segment before it.
      const auto parent = std::find_if(
          path.segments.begin(), path.segments.begin() + k,
          [&](const RaySegment& p) { return p.origin == s.origin && p.order == s.order; });
      ASSERT_NE(parent, path.segments.begin() + k) << PathString(path);
      EXPECT_EQ(s.energy, parent->energy);
      EXPECT_EQ(s.start_length, parent->start_length);
    }
    full += std::count_if(path.segments.begin(), path.segments.end(),
                          [](const RaySegment& s) { return s.branch == 0; }) == 5;
  }
  EXPECT_GE(full, 45);
}

TEST(InverseRayTracer, StopsOnLeavingTheMapAtTheBoxExit) {
  // No ceiling: a ray going up ends where it leaves the map's box, with that length.
  const Walls walls = LayerCentres();
  const VoxelMap map = BoxMap(walls, /*ceiling=*/false);
  const InverseRayTracer tracer(map, InverseTracerOptions{});
  const double top = map.Bounds().max().z();
  const TraceResult up =
      tracer.TraceWithSummary({2.0, 2.0, 1.0}, Eigen::Vector3d::UnitZ(), 1.0, 2000.0);
  EXPECT_EQ(up.stop, TraceStop::kLeftMap);
  ASSERT_EQ(up.path.segments.size(), 1u);
  EXPECT_NEAR(up.path.segments[0].length, top - 1.0, 1e-12);
  // After a reflection off a side wall the last segment also ends on the box top.
  const TraceResult bounced = tracer.TraceWithSummary(
      {2.0, 2.0, 0.5}, Eigen::Vector3d(1.0, 0.0, 0.5).normalized(), 1.0, 2000.0);
  EXPECT_EQ(bounced.stop, TraceStop::kLeftMap);
  ASSERT_GE(bounced.path.segments.size(), 2u);
  const RaySegment& last = bounced.path.segments.back();
  EXPECT_NEAR((last.origin + last.length * last.direction).z(), top, 1e-9);
}

TEST(InverseRayTracer, StopsAtMaxLength) {
  const Walls walls = LayerCentres();
  InverseTracerOptions options;
  options.max_order = InverseTracerOptions::kMaxOrderCap;
  options.surface_absorption = 0.0;
  options.max_length = 7.3;
  const InverseRayTracer tracer(BoxMap(walls), options);
  std::mt19937_64 rng(4);
  int trapped = 0;
  for (int i = 0; i < 50; ++i) {
    const TraceResult r =
        tracer.TraceWithSummary(RandomInside(walls, 0.3, rng), RandomUnit(rng), 1.0, 2000.0);
    // A path may end trapped in a corner first (up to 64 reflections in 7.3 m visit corners).
    if (r.stop == TraceStop::kTrapped) {
      ++trapped;
      continue;
    }
    EXPECT_EQ(r.stop, TraceStop::kMaxLength) << PathString(r.path);
    double total = 0.0;
    for (const RaySegment& s : r.path.segments) total += s.length;
    EXPECT_NEAR(total, 7.3, 1e-9);
  }
  EXPECT_LE(trapped, 5);
}

TEST(InverseRayTracer, TraceObservationRotatesDirectionsIntoTheMap) {
  const Walls walls = LayerCentres();
  const InverseRayTracer tracer(BoxMap(walls), InverseTracerOptions{});
  Observation obs;
  obs.world_T_array.position = {2.0, 1.5, 1.2};
  obs.world_T_array.orientation =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  std::mt19937_64 rng(6);
  for (int i = 0; i < 5; ++i) obs.signals.push_back({RandomUnit(rng), 0.5 + i, 1000.0 + 500 * i});
  const std::vector<RayPath> paths = tracer.TraceObservation(obs);
  ASSERT_EQ(paths.size(), obs.signals.size());
  for (size_t i = 0; i < paths.size(); ++i) {
    EXPECT_EQ(paths[i].signal, static_cast<int>(i));
    const RaySegment& first = paths[i].segments.front();
    EXPECT_LT((first.origin - obs.world_T_array.position).norm(), 1e-15);
    EXPECT_LT(
        (first.direction - obs.world_T_array.orientation * obs.signals[i].direction_array).norm(),
        1e-12);
    EXPECT_DOUBLE_EQ(first.energy, obs.signals[i].energy);
  }
  // A silent frame gives no paths.
  obs.signals.clear();
  EXPECT_TRUE(tracer.TraceObservation(obs).empty());
}

TEST(InverseTracerOptions, ValidateNamesTheBadOption) {
  using ::testing::HasSubstr;
  EXPECT_EQ(InverseTracerOptions{}.Validate(), "");
  const double nan = std::nan("");
  const auto check = [](auto mutate, const std::string& name) {
    InverseTracerOptions o;
    mutate(o);
    EXPECT_THAT(o.Validate(), HasSubstr(name));
  };
  check([](auto& o) { o.max_order = -1; }, "max_order");
  check([](auto& o) { o.max_order = 65; }, "max_order");
  check([&](auto& o) { o.energy_bound_db = nan; }, "energy_bound_db");
  check([](auto& o) { o.energy_bound_db = -1.0; }, "energy_bound_db");
  check([](auto& o) { o.max_length = 0.0; }, "max_length");
  check([](auto& o) { o.max_length = INFINITY; }, "max_length");
  check([](auto& o) { o.normal_half_width = 0; }, "normal_half_width");
  check([](auto& o) { o.normal_half_width = 9; }, "normal_half_width");
  check([](auto& o) { o.max_planarity = 0.0; }, "max_planarity");
  check([&](auto& o) { o.max_planarity = nan; }, "max_planarity");
  check([](auto& o) { o.surface_absorption = 1.0; }, "surface_absorption");
  check([](auto& o) { o.surface_absorption = -0.1; }, "surface_absorption");
  check([&](auto& o) { o.surface_absorption = nan; }, "surface_absorption");
  check([&](auto& o) { o.air.temperature_c = nan; }, "temperature");
  check([](auto& o) { o.air.relative_humidity = 101.0; }, "humidity");
  check([](auto& o) { o.air.pressure_kpa = 0.0; }, "pressure");
}

}  // namespace
}  // namespace rassl

namespace rassl {
namespace {

TEST(InverseRayTracer, LoweringTheEnergyBoundShortensThePaths) {
  // The same rays at 20 dB and at 1 dB (alpha_s = 0.1 amplifies 0.46 dB per
  // reflection, so 1 dB allows two): every path at 1 dB is a prefix of its
  // 20 dB path, and the total length falls.
  const Walls walls = LayerCentres();
  InverseTracerOptions loose;
  loose.max_order = 6;
  loose.planar_surfaces = false;  // as in StopsAtTheEnergyBound: no corner traps
  InverseTracerOptions tight = loose;
  tight.energy_bound_db = 1.0;
  const InverseRayTracer a(BoxMap(walls), loose), b(BoxMap(walls), tight);
  std::mt19937_64 rng(4);
  double length_loose = 0.0, length_tight = 0.0;
  for (int i = 0; i < 30; ++i) {
    const Eigen::Vector3d o = RandomInside(walls, 0.3, rng), d = RandomUnit(rng);
    const TraceResult ra = a.TraceWithSummary(o, d, 1.0, 2000.0);
    const TraceResult rb = b.TraceWithSummary(o, d, 1.0, 2000.0);
    EXPECT_EQ(rb.stop, TraceStop::kEnergyBound) << PathString(rb.path);
    ASSERT_LE(rb.path.segments.size(), 3u);
    ASSERT_LT(rb.path.segments.size(), ra.path.segments.size());
    for (size_t k = 0; k < rb.path.segments.size(); ++k) {
      EXPECT_EQ(rb.path.segments[k].length, ra.path.segments[k].length) << "segment " << k;
      length_tight += rb.path.segments[k].length;
    }
    for (const RaySegment& s : ra.path.segments) length_loose += s.length;
  }
  EXPECT_LT(length_tight, 0.7 * length_loose);
}

}  // namespace
}  // namespace rassl
