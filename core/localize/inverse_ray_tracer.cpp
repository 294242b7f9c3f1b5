// Inverse acoustic ray tracing (An et al., "Reflection-Aware Sound Source
// Localization", ICRA 2018, Sec. IV-A): rays cast from the array along the
// reported directions (Eq. 1), amplified along their length (Eq. 2), reflected
// specularly with a normal fitted by SVD over the hit voxel's neighbourhood
// (Eq. 6) and divided by 1 - alpha_s at each reflection (Eq. 3).
#include "core/localize/inverse_ray_tracer.h"

#include <cmath>
#include <optional>
#include <sstream>
#include <unordered_map>

#include "core/check.h"
#include "core/localize/surface_normals.h"
#include "core/localize/voxel_grid.h"

namespace rassl {

std::string InverseTracerOptions::Validate() const {
  std::ostringstream bad;
  if (max_order < 0 || max_order > kMaxOrderCap)
    bad << "max_order " << max_order << " is outside 0.." << kMaxOrderCap;
  else if (!(std::isfinite(energy_bound_db) && energy_bound_db >= 0.0))
    bad << "energy_bound_db " << energy_bound_db << " is not a finite number >= 0";
  else if (!(std::isfinite(max_length) && max_length > 0.0))
    bad << "max_length " << max_length << " is not a finite number > 0";
  else if (normal_half_width < 1 || normal_half_width > 8)
    bad << "normal_half_width " << normal_half_width << " is outside 1..8";
  else if (!(max_planarity > 0.0 && max_planarity <= 1.0))
    bad << "max_planarity " << max_planarity << " is outside (0, 1]";
  else if (!(surface_absorption >= 0.0 && surface_absorption < 1.0))
    bad << "surface_absorption " << surface_absorption << " is outside [0, 1)";
  else if (!(std::isfinite(air.temperature_c) && air.temperature_c > -273.15))
    bad << "air.temperature_c " << air.temperature_c << " is not a finite temperature";
  else if (!(air.relative_humidity >= 0.0 && air.relative_humidity <= 100.0))
    bad << "air.relative_humidity " << air.relative_humidity << " is outside [0, 100]";
  else if (!(std::isfinite(air.pressure_kpa) && air.pressure_kpa > 0.0))
    bad << "air.pressure_kpa " << air.pressure_kpa << " is not a finite number > 0";
  else if (const std::string problem = segmentation.Validate(); !problem.empty())
    bad << "segmentation: " << problem;
  return bad.str();
}

namespace {

// A reflected ray passes through voxels of the surface it leaves
// (InverseRayTracer::Impl::FirstHitOffSurface explains and measures these).
constexpr double kSurfaceBand = 2.0;       // voxels from the plane, centre to plane
constexpr double kSurfaceAngleDeg = 30.0;  // between the voxel's plane and the surface's
constexpr int kMaxSurfacePasses = 16;      // voxels of it passed through, at most
constexpr double kPastEntry = 1e-6;        // m past a voxel's entry face, to start inside it

}  // namespace

struct InverseRayTracer::Impl {
  InverseTracerOptions options;
  VoxelGrid grid;
  // Fitted planes per hit voxel, filled lazily by const Trace (single-threaded).
  mutable std::unordered_map<VoxelKey, std::optional<SurfaceFit>, VoxelKeyHash> fits;

  // The map's planar surfaces, if asked for.
  std::optional<SurfaceSegmentation> surfaces;

  Impl(const VoxelMap& map, const InverseTracerOptions& o) : options(o), grid(map) {
    if (o.planar_surfaces) surfaces = SurfaceSegmentation::Segment(map, o.segmentation);
  }

  const std::optional<SurfaceFit>& Fit(const VoxelKey& key) const {
    auto it = fits.find(key);
    if (it == fits.end()) it = fits.emplace(key, SurfaceOrLocalFit(key)).first;
    return it->second;
  }

  // The plane of the voxel's surface, else the local fit.
  std::optional<SurfaceFit> SurfaceOrLocalFit(const VoxelKey& key) const {
    if (surfaces) {
      if (const PlanarSurface* surface = surfaces->SurfaceOf(key)) {
        return SurfaceFit{surface->normal, surface->centroid, surface->voxels, 0.0};
      }
    }
    return AdaptiveFit(key);
  }

  // A reflected ray's first hit that is not the surface it leaves. A map
  // built by SLAM has holes and a second layer in places (pose noise): a
  // ray reflecting in a hole starts in a free voxel, so FirstOccupied does
  // not skip the surface, and the next voxel of the same floor was a hit a
  // few centimetres on, whose normal, oriented against the ray, turned it
  // back into the floor (a zero-length segment, and the ray under the floor
  // or out of the map). So a hit whose voxel lies within kSurfaceBand
  // voxels of the plane the ray reflected from, with a plane within
  // kSurfaceAngleDeg of it, is that surface: the ray goes on through it.
  // On the standard suite (216 worlds, `paper` front end, `slam` map, order
  // 4) 19% of the first frames' paths had such a segment (under 1.5 voxels,
  // between two reflections), 8% after; medians around the corner (static /
  // moving / intermittent) 1.50 / 3.21 / 1.39 -> 1.42 / 2.03 / 1.08 m, and
  // on suites drawn with seeds 2019 and 777 1.41 / 2.52 / 1.56 -> 0.99 /
  // 2.02 / 1.38 m and 1.91 / 1.56 / 1.34 -> 1.19 / 1.16 / 1.26 m; in line of
  // sight the medians moved by -0.03 to +0.02 m (README, "Benchmark
  // suites"). A band of one voxel left more of them (1.52 / 2.89 / 1.14 m
  // around the corner); an angle of 10 degrees changed little.
  std::optional<VoxelHit> FirstHitOffSurface(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                                             double length,
                                             const VoxelGrid::Surface& surface) const {
    std::optional<VoxelHit> hit = grid.FirstOccupied(o, d, length, &surface);
    // Each pass goes on past one voxel of the surface (a run of them is
    // skipped by FirstOccupied, which then starts inside it).
    for (int pass = 0; pass < kMaxSurfacePasses && hit && hit->t > 0.0; ++pass) {
      if (!OfSurface(hit->key, surface)) break;
      const double from = hit->t + kPastEntry;
      if (from >= length) return std::nullopt;
      std::optional<VoxelHit> next = grid.FirstOccupied(o + from * d, d, length - from, &surface);
      if (next && !(next->t > 0.0)) break;  // trapped past it: keep the hit
      if (next) next->t += from;
      hit = next;
    }
    return hit;
  }

  // Whether an occupied voxel is part of the surface a ray reflects from.
  bool OfSurface(const VoxelKey& key, const VoxelGrid::Surface& surface) const {
    const Eigen::Vector3d c = grid.CenterOf(key);
    const double band = kSurfaceBand * grid.resolution();
    if (std::abs((c - surface.point).dot(surface.normal)) > band) return false;
    const std::optional<SurfaceFit>& fit = Fit(key);
    return fit &&
           std::abs(fit->normal.dot(surface.normal)) >= std::cos(kSurfaceAngleDeg * M_PI / 180.0);
  }

  // The SVD fit, over a cube shrunk near edges if asked (core/localize/surface_normals.h).
  std::optional<SurfaceFit> AdaptiveFit(const VoxelKey& key) const {
    if (!options.adaptive_normal_width) return FitSurface(grid, key, options.normal_half_width);
    return FitSurfaceAdaptive(grid, key, options.normal_half_width, options.max_planarity);
  }
};

InverseRayTracer::InverseRayTracer(const VoxelMap& map, const InverseTracerOptions& options) {
  const std::string invalid = options.Validate();
  RASSL_CHECK_MSG(invalid.empty(), invalid);
  RASSL_CHECK_MSG(!map.empty(), "the inverse tracer needs a map with occupied voxels");
  impl_ = std::make_unique<Impl>(map, options);
}

InverseRayTracer::~InverseRayTracer() = default;
InverseRayTracer::InverseRayTracer(InverseRayTracer&&) noexcept = default;
InverseRayTracer& InverseRayTracer::operator=(InverseRayTracer&&) noexcept = default;

const InverseTracerOptions& InverseRayTracer::options() const { return impl_->options; }

RayPath InverseRayTracer::Trace(const Eigen::Vector3d& origin_world,
                                const Eigen::Vector3d& direction_world, double energy,
                                double frequency) const {
  return TraceWithSummary(origin_world, direction_world, energy, frequency).path;
}

TraceResult InverseRayTracer::TraceWithSummary(const Eigen::Vector3d& origin_world,
                                               const Eigen::Vector3d& direction_world,
                                               double energy, double frequency) const {
  RASSL_CHECK_MSG(origin_world.allFinite(), "origin " << origin_world.transpose());
  RASSL_CHECK_MSG(direction_world.allFinite() && direction_world.norm() > 0.0,
                  "direction " << direction_world.transpose());
  RASSL_CHECK_MSG(std::isfinite(energy) && energy > 0.0, "energy " << energy);
  RASSL_CHECK_MSG(std::isfinite(frequency) && frequency > 0.0, "frequency " << frequency);
  const InverseTracerOptions& opt = impl_->options;
  const VoxelGrid& grid = impl_->grid;

  // Per-path constants: the air's amplification rate and the energy bound.
  const double m = opt.air_absorption ? AirAttenuation(frequency, opt.air) : 0.0;
  const double energy_limit = energy * std::pow(10.0, opt.energy_bound_db / 10.0);
  const double reach = (2 * opt.normal_half_width + 1) * grid.resolution();

  TraceResult result;
  Eigen::Vector3d o = origin_world;
  Eigen::Vector3d d = direction_world.normalized();
  double i = energy;
  double travelled = 0.0;
  VoxelGrid::Surface surface;  // the plane the current ray reflected from (k > 0)
  surface.half_thickness = grid.resolution();
  for (int k = 0;; ++k) {
    const double remaining = opt.max_length - travelled;
    RaySegment segment{o, d, 0.0, i, k};

    // No hit: the segment ends where the ray leaves the box, or at max_length.
    const std::optional<VoxelHit> hit = k > 0 ? impl_->FirstHitOffSurface(o, d, remaining, surface)
                                              : grid.FirstOccupied(o, d, remaining, nullptr);
    if (!hit) {
      const double exit = std::max(grid.ExitDistance(o, d).value_or(0.0), 0.0);
      segment.length = std::min(exit, remaining);
      result.stop = exit >= remaining ? TraceStop::kMaxLength : TraceStop::kLeftMap;
      result.path.segments.push_back(segment);
      return result;
    }

    // A reflected ray whose first hit is where it starts is trapped in a corner.
    if (k > 0 && hit->t <= 0.0) {
      result.stop = TraceStop::kTrapped;
      return result;
    }

    // The normal at the hit: the SVD fit oriented against the ray, else the face's axis.
    const std::optional<SurfaceFit>& fit = impl_->Fit(hit->key);
    const bool fitted = fit && std::abs(fit->normal.dot(d)) > 1e-9;
    const Eigen::Vector3d n = fitted ? OrientAgainst(fit->normal, d) : hit->face_normal;
    if (!fitted) ++result.fallback_normals;

    // The reflection point: where the ray meets the fitted plane, if that lies
    // within twice the cube the plane was fitted to (a plane extrapolated that
    // far is still a plane; only rays within ~6 deg of grazing fall back) and,
    // if it lies beyond the entry point, inside an occupied voxel (so that near
    // an edge it cannot lie past the other wall, outside the room); else the
    // entry point.
    double t_reflect = hit->t;
    if (opt.reflection_point == ReflectionPoint::kFittedPlane && fitted) {
      const double t_plane = (fit->centroid - o).dot(n) / d.dot(n);
      const Eigen::Vector3d p_plane = o + t_plane * d;
      const bool near = (p_plane - grid.CenterOf(hit->key)).lpNorm<Eigen::Infinity>() <= reach;
      const bool inside = t_plane <= hit->t || grid.Occupied(grid.KeyOf(p_plane));
      if (t_plane > 0.0 && near && inside) t_reflect = t_plane;
    }
    if (t_reflect >= remaining) {
      segment.length = remaining;
      result.stop = TraceStop::kMaxLength;
      result.path.segments.push_back(segment);
      return result;
    }
    segment.length = t_reflect;
    result.path.segments.push_back(segment);
    if (k == opt.max_order) {
      result.stop = TraceStop::kMaxOrder;
      return result;
    }

    // Energy after the segment and the reflection (Eqs. 2-3).
    const double i_next = i * std::exp(m * t_reflect) / (1.0 - opt.surface_absorption);
    if (i_next > energy_limit) {
      result.stop = TraceStop::kEnergyBound;
      return result;
    }

    // The specular ray from the reflection point.
    travelled += t_reflect;
    o += t_reflect * d;
    surface.point = fitted ? fit->centroid : hit->point;
    surface.normal = n;
    d = (d - 2.0 * d.dot(n) * n).normalized();
    i = i_next;
  }
}

std::vector<RayPath> InverseRayTracer::TraceObservation(const Observation& observation) const {
  std::vector<RayPath> paths;
  paths.reserve(observation.signals.size());
  for (size_t s = 0; s < observation.signals.size(); ++s) {
    const Signal& signal = observation.signals[s];
    const Eigen::Vector3d d_world =
        observation.world_T_array.DirectionToWorld(signal.direction_array).normalized();
    RayPath path =
        Trace(observation.world_T_array.position, d_world, signal.energy, signal.frequency);
    path.signal = static_cast<int>(s);
    paths.push_back(std::move(path));
  }
  return paths;
}

}  // namespace rassl
