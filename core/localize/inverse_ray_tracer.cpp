// Inverse acoustic ray tracing (An et al., "Reflection-Aware Sound Source
// Localization", ICRA 2018, Sec. IV-A): rays cast from the array along the
// reported directions (Eq. 1), amplified along their length (Eq. 2), reflected
// specularly with a normal fitted by SVD over the hit voxel's neighbourhood
// (Eq. 6) and divided by 1 - alpha_s at each reflection (Eq. 3).
#include "core/localize/inverse_ray_tracer.h"

#include <algorithm>
#include <cmath>
#include <deque>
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
  else if (max_edge_branches < 0 || max_edge_branches > kMaxEdgeBranchesCap)
    bad << "max_edge_branches " << max_edge_branches << " is outside 0.." << kMaxEdgeBranchesCap;
  else if (!(edge_angle_deg >= 0.0 && edge_angle_deg <= kMaxEdgeAngleDeg))
    bad << "edge_angle_deg " << edge_angle_deg << " is outside [0, " << kMaxEdgeAngleDeg << "]";
  return bad.str();
}

namespace {

// A reflected ray passes through voxels of the surface it leaves
// (InverseRayTracer::Impl::FirstHitOffSurface explains and measures these).
constexpr double kSurfaceBand = 2.0;       // voxels from the plane, centre to plane
constexpr double kSurfaceAngleDeg = 30.0;  // between the voxel's plane and the surface's
constexpr int kMaxSurfacePasses = 16;      // voxels of it passed through, at most
constexpr double kPastEntry = 1e-6;        // m past a voxel's entry face, to start inside it

// The edge branches (InverseRayTracer::Impl::EdgeBranch explains them).
// kEdgeClearance: voxels beyond the hit's plane that a passing ray reaches.
// One voxel let the audio chain's hidden ceiling ray branch where its doubled
// tilt meets the ceiling 1.8 voxels beyond, but around the corner the
// standard suite went 1.06 / 1.05 / 0.94 -> 1.16 / 1.10 / 0.95 m (README).
constexpr double kEdgeClearance = 2.0;
constexpr double kMaxEdgeTilt = 0.35;      // rad (20 deg): the largest tilt tried
constexpr double kMaxEdgeCheckTilt = 0.6;  // rad: the largest of the second, doubled tilt
constexpr int kEdgeBisections = 6;         // the least passing tilt to 1/64 of the tilt tried
constexpr double kEdgeMargin = 1.2;        // the branch's tilt over the least passing one

// A ray being traced: the start of its next segment.
struct RayState {
  Eigen::Vector3d origin;
  Eigen::Vector3d direction;
  double energy = 0.0;
  double travelled = 0.0;  // m from the array to origin
  int order = 0;
  VoxelGrid::Surface surface;  // the plane it reflected from (order > 0)
  int branch = 0;
};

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

  // The first hit of a ray of the given order: a reflected ray passes
  // through the surface it leaves.
  std::optional<VoxelHit> FirstHit(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                                   double length, int order,
                                   const VoxelGrid::Surface& surface) const {
    return order > 0 ? FirstHitOffSurface(o, d, length, surface)
                     : grid.FirstOccupied(o, d, length, nullptr);
  }

  // Whether a ray from o along d goes kEdgeClearance voxels beyond the plane
  // through p with normal n (oriented against the ray that hit p) before its
  // first hit, the box's edge or `length` (so a hole in an outer wall, with
  // the map's edge just behind it, lets no ray pass). Only as far as that
  // point is traversed: a ray that does not head beyond the plane is not
  // traced at all.
  bool PassesBeyond(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double length,
                    const RayState& ray, const Eigen::Vector3d& p, const Eigen::Vector3d& n) const {
    const double approach = d.dot(n);  // < 0: toward the plane's far side
    if (!(approach < 0.0)) return false;
    const double beyond = ((o - p).dot(n) + kEdgeClearance * grid.resolution()) / -approach;
    if (!(beyond < length)) return false;
    const std::optional<double> exit = grid.ExitDistance(o, d);
    if (!exit || !(beyond < *exit)) return false;
    return !FirstHit(o, d, beyond, ray.order, ray.surface);
  }

  // The direction of an edge branch where the ray from o along d hits a
  // surface at distance t with normal n, if a ray within the direction's
  // error passes the surface. The error, sigma_theta over the whole length
  // travelled to the hit, is a lateral offset (s + t) tan(sigma_theta) there:
  // seen from o, a tilt alpha = atan((s + t) tan(sigma_theta) / t) (at most
  // kMaxEdgeTilt). Rays tilted by alpha toward four sides are tried: away
  // from the surface, into it, and both ways along it. A side passes if the
  // rays tilted by alpha and by 2 alpha both go kEdgeClearance voxels beyond
  // the plane of the hit before their first hit: beyond an obstacle's edge
  // every larger tilt passes too, while a hole of the map (a voxel or two)
  // lets one of them through, not both; and no ray passes a floor met at a
  // grazing angle, as none goes below its plane. The branch takes the least
  // passing tilt of that side (bisected) and kEdgeMargin more, so as to clear
  // the edge's voxels: the direction nearest the reported one that the map
  // lets past.
  std::optional<Eigen::Vector3d> EdgeBranch(const RayState& ray, double t, double length,
                                            const Eigen::Vector3d& n, double sigma_rad) const {
    const Eigen::Vector3d& o = ray.origin;
    const Eigen::Vector3d& d = ray.direction;
    const Eigen::Vector3d p = o + t * d;
    const double alpha =
        std::min(std::atan((ray.travelled + t) * std::tan(sigma_rad) / t), kMaxEdgeTilt);
    const double check = std::min(2.0 * alpha, kMaxEdgeCheckTilt);
    Eigen::Vector3d away = n - n.dot(d) * d;
    away = away.norm() < 1e-6 ? d.unitOrthogonal() : away.normalized();
    const Eigen::Vector3d along = d.cross(away).normalized();
    auto tilted = [&](const Eigen::Vector3d& side, double tilt) {
      return (d + std::tan(tilt) * side).normalized();
    };
    for (const Eigen::Vector3d& side :
         {away, Eigen::Vector3d(-away), along, Eigen::Vector3d(-along)}) {
      if (!PassesBeyond(o, tilted(side, alpha), length, ray, p, n) ||
          !PassesBeyond(o, tilted(side, check), length, ray, p, n)) {
        continue;
      }
      double lo = 0.0, hi = alpha;
      for (int b = 0; b < kEdgeBisections; ++b) {
        const double mid = 0.5 * (lo + hi);
        (PassesBeyond(o, tilted(side, mid), length, ray, p, n) ? hi : lo) = mid;
      }
      return tilted(side, std::min(kEdgeMargin * hi, alpha));
    }
    return std::nullopt;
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
                                double frequency, double direction_std_deg) const {
  return TraceWithSummary(origin_world, direction_world, energy, frequency, direction_std_deg).path;
}

TraceResult InverseRayTracer::TraceWithSummary(const Eigen::Vector3d& origin_world,
                                               const Eigen::Vector3d& direction_world,
                                               double energy, double frequency,
                                               double direction_std_deg) const {
  RASSL_CHECK_MSG(origin_world.allFinite(), "origin " << origin_world.transpose());
  RASSL_CHECK_MSG(direction_world.allFinite() && direction_world.norm() > 0.0,
                  "direction " << direction_world.transpose());
  RASSL_CHECK_MSG(std::isfinite(energy) && energy > 0.0, "energy " << energy);
  RASSL_CHECK_MSG(std::isfinite(frequency) && frequency > 0.0, "frequency " << frequency);
  RASSL_CHECK_MSG(direction_std_deg >= 0.0 && direction_std_deg <= 90.0,
                  "direction std " << direction_std_deg);
  const InverseTracerOptions& opt = impl_->options;
  const VoxelGrid& grid = impl_->grid;

  // Per-path constants: the air's amplification rate, the energy bound and
  // the direction's error for the edge branches.
  const double m = opt.air_absorption ? AirAttenuation(frequency, opt.air) : 0.0;
  const double energy_limit = energy * std::pow(10.0, opt.energy_bound_db / 10.0);
  const double reach = (2 * opt.normal_half_width + 1) * grid.resolution();
  const double sigma_rad = std::max(direction_std_deg, opt.edge_angle_deg) * M_PI / 180.0;

  TraceResult result;
  // The ray as traced, then its branches in the order they were found.
  std::deque<RayState> rays;
  RayState start;
  start.origin = origin_world;
  start.direction = direction_world.normalized();
  start.energy = energy;
  start.surface = {origin_world, Eigen::Vector3d::Zero(), grid.resolution()};  // unused at order 0
  rays.push_back(start);
  for (; !rays.empty(); rays.pop_front()) {
    RayState ray = rays.front();
    auto stop = [&](TraceStop why) {
      if (ray.branch == 0) result.stop = why;
    };
    for (;; ++ray.order) {
      const Eigen::Vector3d& o = ray.origin;
      const Eigen::Vector3d& d = ray.direction;
      const double remaining = opt.max_length - ray.travelled;
      RaySegment segment{o, d, 0.0, ray.energy, ray.order, ray.travelled, ray.branch};

      // No hit: the segment ends where the ray leaves the box, or at max_length.
      const std::optional<VoxelHit> hit = impl_->FirstHit(o, d, remaining, ray.order, ray.surface);
      if (!hit) {
        const double exit = std::max(grid.ExitDistance(o, d).value_or(0.0), 0.0);
        segment.length = std::min(exit, remaining);
        stop(exit >= remaining ? TraceStop::kMaxLength : TraceStop::kLeftMap);
        result.path.segments.push_back(segment);
        break;
      }

      // A reflected ray whose first hit is where it starts is trapped in a corner.
      if (ray.order > 0 && hit->t <= 0.0) {
        stop(TraceStop::kTrapped);
        break;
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

      // An edge the ray may have passed: a branch goes on past it, unreflected.
      if (result.branches < opt.max_edge_branches && sigma_rad > 0.0 && t_reflect > 0.0) {
        if (const auto passing = impl_->EdgeBranch(ray, t_reflect, remaining, n, sigma_rad)) {
          RayState branch = ray;
          branch.direction = *passing;
          branch.branch = ++result.branches;
          rays.push_back(branch);
        }
      }

      if (t_reflect >= remaining) {
        segment.length = remaining;
        stop(TraceStop::kMaxLength);
        result.path.segments.push_back(segment);
        break;
      }
      segment.length = t_reflect;
      result.path.segments.push_back(segment);
      if (ray.order == opt.max_order) {
        stop(TraceStop::kMaxOrder);
        break;
      }

      // Energy after the segment and the reflection (Eqs. 2-3).
      const double i_next = ray.energy * std::exp(m * t_reflect) / (1.0 - opt.surface_absorption);
      if (i_next > energy_limit) {
        stop(TraceStop::kEnergyBound);
        break;
      }

      // The specular ray from the reflection point.
      ray.surface.point = fitted ? fit->centroid : hit->point;
      ray.surface.normal = n;
      ray.travelled += t_reflect;
      ray.origin += t_reflect * d;
      ray.direction = (d - 2.0 * d.dot(n) * n).normalized();
      ray.energy = i_next;
    }
  }
  return result;
}

std::vector<RayPath> InverseRayTracer::TraceObservation(const Observation& observation) const {
  std::vector<RayPath> paths;
  paths.reserve(observation.signals.size());
  for (size_t s = 0; s < observation.signals.size(); ++s) {
    const Signal& signal = observation.signals[s];
    const Eigen::Vector3d d_world =
        observation.world_T_array.DirectionToWorld(signal.direction_array).normalized();
    RayPath path = Trace(observation.world_T_array.position, d_world, signal.energy,
                         signal.frequency, std::min(signal.direction_std_deg.value_or(0.0), 90.0));
    path.signal = static_cast<int>(s);
    paths.push_back(std::move(path));
  }
  return paths;
}

}  // namespace rassl
