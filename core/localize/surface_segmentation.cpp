// Region growing of planar surfaces on local PCA fits (Rabbani et al., ISPRS
// 2006), with least-squares plane refits as a region grows (Poppinga et al.,
// IROS 2008) and a final nearest-plane reassignment. The steps are numbered
// as in surface_segmentation.h. Positions are in voxel units
// relative to the lowest key, so the moments of a region are sums of small
// integers (exact in double before the scatter is formed).
#include "core/localize/surface_segmentation.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <numeric>
#include <optional>
#include <sstream>
#include <tuple>

#include "core/check.h"
#include "core/localize/surface_normals.h"
#include "core/localize/voxel_grid.h"

namespace rassl {
namespace {

constexpr int32_t kNoRegion = -1;

// Step 4 stops after this many passes even if a voxel still changes surface
// (a voxel between two planes could in principle flip back and forth). A
// pass in key order moves the assignment at least one voxel into an
// unassigned strip, and the strips along edges are about normal_half_width
// voxels wide on each wall (measured: at most 7 passes over both rounds in
// the tests).
constexpr int kMaxReassignPasses = 32;

// Middle scatter eigenvalue (voxel^2) below which the voxels lie on a line
// and span no plane: a refit keeps the previous plane then.
constexpr double kCollinear = 1e-9;

bool KeyLess(const VoxelKey& p, const VoxelKey& q) {
  return std::tie(p.x, p.y, p.z) < std::tie(q.x, q.y, q.z);
}

// A plane in voxel units: unit normal and a point on it.
struct Plane {
  Eigen::Vector3d normal;
  Eigen::Vector3d point;
  double Distance(const Eigen::Vector3d& q) const { return std::abs(normal.dot(q - point)); }
};

// Zeroth, first and second moments of a set of voxel positions.
struct Moments {
  int count = 0;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();

  void Add(const Eigen::Vector3d& q) {
    ++count;
    sum += q;
    second.noalias() += q * q.transpose();
  }
  void Add(const Moments& other) {
    count += other.count;
    sum += other.sum;
    second += other.second;
  }

  // The least-squares plane and the sum of squared distances to it (voxel^2),
  // or nullopt if the positions are collinear (or fewer than 3).
  struct Fit {
    Plane plane;
    double sum_squares = 0.0;
    // The width of a strip of voxels with the same spread along the plane's
    // narrower in-plane axis, in voxels: w consecutive voxels have variance
    // (w^2 - 1) / 12, so w = sqrt(12 lambda_1 / count + 1).
    double width = 0.0;
  };
  std::optional<Fit> FitPlane() const {
    if (count < 3) return std::nullopt;
    const Eigen::Vector3d mean = sum / count;
    const Eigen::Matrix3d scatter = second - count * mean * mean.transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(scatter);
    if (solver.info() != Eigen::Success || !(solver.eigenvalues()[1] > kCollinear)) {
      return std::nullopt;
    }
    return Fit{{solver.eigenvectors().col(0).normalized(), mean},
               std::max(solver.eigenvalues()[0], 0.0),
               std::sqrt(12.0 * solver.eigenvalues()[1] / count + 1.0)};
  }
};

// The occupied voxels in sorted key order, their positions (voxel units
// relative to the lowest key) and their 26-neighbours (compressed rows).
struct VoxelTable {
  std::vector<VoxelKey> keys;
  std::vector<Eigen::Vector3d> positions;
  std::vector<int32_t> row;  // neighbours of i: neighbours[row[i] .. row[i + 1])
  std::vector<int32_t> neighbours;
};

VoxelTable BuildTable(const VoxelMap& map, const VoxelGrid& grid) {
  VoxelTable table;
  // Keys in sorted order, the determinism of every later step.
  table.keys.assign(map.occupied().begin(), map.occupied().end());
  std::sort(table.keys.begin(), table.keys.end(), KeyLess);
  const int n = static_cast<int>(table.keys.size());
  std::unordered_map<VoxelKey, int32_t, VoxelKeyHash> index;
  index.reserve(n);
  for (int i = 0; i < n; ++i) index.emplace(table.keys[i], i);

  // Positions relative to the first key.
  const VoxelKey& origin = table.keys.front();
  table.positions.reserve(n);
  for (const VoxelKey& k : table.keys) {
    table.positions.emplace_back(k.x - origin.x, k.y - origin.y, k.z - origin.z);
  }

  // Occupied 26-neighbours, in a fixed offset order; the grid's bit test
  // spares the hash lookup of the free ones (about two thirds on a wall).
  table.row.reserve(n + 1);
  table.row.push_back(0);
  for (const VoxelKey& k : table.keys) {
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const VoxelKey q{k.x + dx, k.y + dy, k.z + dz};
          if ((dx == 0 && dy == 0 && dz == 0) || !grid.Occupied(q)) continue;
          table.neighbours.push_back(index.find(q)->second);
        }
    table.row.push_back(static_cast<int32_t>(table.neighbours.size()));
  }
  return table;
}

// Step 1: the local fit of a voxel, in voxel units.
struct LocalFit {
  bool valid = false;
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  // voxel units, table positions' frame
  double planarity = 1.0;
  bool seed = false;  // may seed a region (step 2)
  double rank = 1.0;  // seeds go in increasing rank: the planarity that made it a seed
};

// How much a plane's planarity must fall from cube half-width h to h + 1 for
// its voxel to seed although it is above max_seed_planarity: halfway
// between no fall (an edge or corner: two planes look alike at any scale)
// and the fall of a thick wall or a noisy one, whose spread across the plane
// is fixed while the spread along it grows as the cube, (h / (h + 1))^2.
double SeedPlanarityFall(int h) {
  const double thick = (double(h) / (h + 1)) * (double(h) / (h + 1));
  return 0.5 * (1.0 + thick);
}

std::vector<LocalFit> LocalFits(const VoxelMap& map, const VoxelGrid& grid, const VoxelTable& table,
                                const SegmentationOptions& options) {
  const int h = options.normal_half_width;
  const double fall = SeedPlanarityFall(h);
  const Eigen::Vector3d origin_center = map.CenterOf(table.keys.front());
  std::vector<LocalFit> fits(table.keys.size());
  for (size_t i = 0; i < table.keys.size(); ++i) {
    const std::optional<SurfaceFit> fit = FitSurface(grid, table.keys[i], h);
    if (!fit) continue;
    LocalFit& local = fits[i];
    local.valid = true;
    local.normal = fit->normal;
    local.centroid = (fit->centroid - origin_center) / map.resolution();
    local.planarity = fit->planarity;
    local.seed = fit->planarity <= options.max_seed_planarity;
    local.rank = fit->planarity;
    // A thick or noisy wall: the planarity falls with the cube's size. Such
    // seeds rank by the wider cube's planarity, which is lower away from edges
    // (all voxels inside a thick wall tie at h).
    if (!local.seed) {
      const std::optional<SurfaceFit> wider = FitSurface(grid, table.keys[i], h + 1);
      local.seed = wider && wider->planarity <= fall * fit->planarity;
      if (wider) local.rank = wider->planarity;
    }
  }
  return fits;
}

// Step 2: the seeds, most planar first (by rank), ties by key (the table's order).
std::vector<int32_t> SeedOrder(const std::vector<LocalFit>& fits) {
  std::vector<int32_t> seeds;
  for (size_t i = 0; i < fits.size(); ++i) {
    if (fits[i].seed) seeds.push_back(static_cast<int32_t>(i));
  }
  std::stable_sort(seeds.begin(), seeds.end(),
                   [&](int32_t a, int32_t b) { return fits[a].rank < fits[b].rank; });
  return seeds;
}

// The state of the segmentation while it is built.
struct Regions {
  std::vector<int32_t> label;  // per voxel, its region or kNoRegion
  std::vector<Plane> planes;   // per region
  int dropped = 0;
};

// Step 3: a region grown from a seed.
struct GrownRegion {
  std::vector<int32_t> members;  // already labelled with the region
  Plane plane;
  double width = 0.0;  // voxels, Moments::Fit::width
};

// Grows one region from `seed` into unassigned voxels, labelling them `region`.
GrownRegion GrowRegion(const VoxelTable& table, const std::vector<LocalFit>& fits,
                       const SegmentationOptions& options, int32_t seed, int32_t region,
                       std::vector<int32_t>& label) {
  const double min_cos = std::cos(options.max_angle_deg * std::numbers::pi / 180.0);
  const int cube_side = 2 * options.normal_half_width + 1;
  GrownRegion grown{{seed}, {fits[seed].normal, fits[seed].centroid}, 0.0};
  Moments moments;
  // The seed's plane stands for about one cube face of voxels; refit once
  // the region covers that much, then each time it doubles.
  int next_refit = cube_side * cube_side;
  const auto refit = [&] {
    if (const auto fit = moments.FitPlane()) {
      grown.plane = fit->plane;
      grown.width = fit->width;
    }
  };
  std::vector<int32_t>& members = grown.members;
  label[seed] = region;
  moments.Add(table.positions[seed]);
  for (size_t head = 0; head < members.size(); ++head) {
    const int32_t i = members[head];
    for (int32_t e = table.row[i]; e < table.row[i + 1]; ++e) {
      const int32_t j = table.neighbours[e];
      // Unassigned, with a local plane, near the region's plane and parallel to it.
      if (label[j] != kNoRegion || !fits[j].valid) continue;
      if (grown.plane.Distance(table.positions[j]) > options.max_distance_voxels) continue;
      if (std::abs(grown.plane.normal.dot(fits[j].normal)) < min_cos) continue;
      label[j] = region;
      members.push_back(j);
      moments.Add(table.positions[j]);
      if (moments.count >= next_refit) {
        refit();
        next_refit *= 2;
      }
    }
  }
  refit();
  return grown;
}

Regions GrowRegions(const VoxelTable& table, const std::vector<LocalFit>& fits,
                    const SegmentationOptions& options) {
  Regions regions;
  regions.label.assign(table.keys.size(), kNoRegion);
  std::vector<bool> tried(table.keys.size(), false);
  for (const int32_t seed : SeedOrder(fits)) {
    if (regions.label[seed] != kNoRegion || tried[seed]) continue;
    const int32_t region = static_cast<int32_t>(regions.planes.size());
    const GrownRegion grown = GrowRegion(table, fits, options, seed, region, regions.label);
    // Too small or too narrow: free its voxels for later regions, but seed
    // none of them again.
    if (static_cast<int>(grown.members.size()) < options.min_voxels ||
        grown.width < options.min_width_voxels) {
      for (const int32_t i : grown.members) {
        regions.label[i] = kNoRegion;
        tried[i] = true;
      }
      ++regions.dropped;
      continue;
    }
    regions.planes.push_back(grown.plane);
  }
  return regions;
}

// The moments of every region's voxels.
std::vector<Moments> RegionMoments(const VoxelTable& table, const Regions& regions) {
  std::vector<Moments> moments(regions.planes.size());
  for (size_t i = 0; i < table.keys.size(); ++i) {
    if (regions.label[i] != kNoRegion) moments[regions.label[i]].Add(table.positions[i]);
  }
  return moments;
}

// Refits every region's plane to its current voxels; a region left with no
// plane (too few or collinear voxels) keeps its previous one.
void RefitPlanes(const VoxelTable& table, Regions& regions) {
  const std::vector<Moments> moments = RegionMoments(table, regions);
  for (size_t r = 0; r < moments.size(); ++r) {
    if (const auto fit = moments[r].FitPlane()) regions.planes[r] = fit->plane;
  }
}

// Step 4b: merges adjacent regions that are one plane: normals within
// max_angle_deg, and the smaller region's centroid within
// max_distance_voxels of the larger one's plane (the better estimate: in the
// slam classroom a 191-voxel strip's normal was 2.7 deg off its wall's, which
// put the wall's centroid 1.8 voxels from the strip's plane). A wall that
// crosses from one voxel layer to the next (a map rotated by its
// registration error) grows as two parallel regions a voxel apart: the local
// fits over the one-voxel step tilt by about atan(0.3) = 17 deg at h = 2, so
// growth stops there, and step 4's first passes make the two adjacent. The
// two faces of a 0.2 m panel, two voxels apart, stay apart. Pairs are
// visited in order of their region indices, and a merged region keeps the
// lower index (the earlier, more planar seed).
int MergeRegions(const VoxelTable& table, const SegmentationOptions& options, Regions& regions) {
  const double min_cos = std::cos(options.max_angle_deg * std::numbers::pi / 180.0);
  // The pairs of regions with 26-neighbouring voxels, sorted.
  std::vector<std::pair<int32_t, int32_t>> pairs;
  for (size_t i = 0; i < table.keys.size(); ++i) {
    const int32_t a = regions.label[i];
    if (a == kNoRegion) continue;
    for (int32_t e = table.row[i]; e < table.row[i + 1]; ++e) {
      const int32_t b = regions.label[table.neighbours[e]];
      if (b != kNoRegion && a < b) pairs.emplace_back(a, b);
    }
  }
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());

  // Union-find over the regions, with the merged moments and plane at each root.
  std::vector<int32_t> root(regions.planes.size());
  std::iota(root.begin(), root.end(), 0);
  const auto find = [&](int32_t r) {
    while (root[r] != r) r = root[r] = root[root[r]];
    return r;
  };
  std::vector<Moments> moments = RegionMoments(table, regions);
  int merges = 0;
  for (const auto& [a, b] : pairs) {
    const int32_t ra = find(a), rb = find(b);
    if (ra == rb) continue;
    // The larger region's plane is the better estimate: the smaller one's
    // centroid must lie near it.
    const bool a_larger = moments[ra].count >= moments[rb].count;
    const Plane& larger = regions.planes[a_larger ? ra : rb];
    const Plane& smaller = regions.planes[a_larger ? rb : ra];
    if (std::abs(larger.normal.dot(smaller.normal)) < min_cos ||
        larger.Distance(smaller.point) > options.max_distance_voxels) {
      continue;
    }
    const int32_t keep = std::min(ra, rb), gone = std::max(ra, rb);
    root[gone] = keep;
    moments[keep].Add(moments[gone]);
    if (const auto fit = moments[keep].FitPlane()) regions.planes[keep] = fit->plane;
    ++merges;
  }

  // The surviving regions renumbered in order, and the voxels relabelled.
  std::vector<int32_t> index(regions.planes.size(), kNoRegion);
  std::vector<Plane> planes;
  for (size_t r = 0; r < regions.planes.size(); ++r) {
    if (find(static_cast<int32_t>(r)) != static_cast<int32_t>(r)) continue;
    index[r] = static_cast<int32_t>(planes.size());
    planes.push_back(regions.planes[r]);
  }
  for (int32_t& label : regions.label) {
    if (label != kNoRegion) label = index[find(label)];
  }
  regions.planes = std::move(planes);
  return merges;
}

// Step 4: passes in key order that give each voxel the nearest plane, within
// max_distance, among its own and its neighbours' regions; returns the passes
// run. A voxel leaves its region only for a plane nearer by more than
// kSwitchVoxels. On the line where two planes meet, voxels are equally near
// both, and were near-ties decided by the distance alone one region would
// creep along the whole line (in the exact classroom the obstacle's face,
// an exact plane, took a 7 m row of the floor, whose plane was tilted by
// 0.01 deg). A voxel that region growing took across an edge is a voxel
// nearer the other wall, and unassigned voxels take the nearest plane, ties
// to the lower region (the earlier, more planar seed).
constexpr double kSwitchVoxels = 0.25;

int Reassign(const VoxelTable& table, double max_distance, Regions& regions) {
  int passes = 0;
  bool changed = true;
  while (changed && passes < kMaxReassignPasses) {
    changed = false;
    ++passes;
    for (size_t i = 0; i < table.keys.size(); ++i) {
      const Eigen::Vector3d& q = table.positions[i];
      const int32_t own = regions.label[i];
      // The voxel's own region, if its plane is within reach.
      int32_t best = kNoRegion;
      double best_distance = 0.0;
      if (own != kNoRegion) {
        const double d = regions.planes[own].Distance(q);
        if (d <= max_distance) {
          best = own;
          best_distance = d;
        }
      }
      // Its neighbours' regions.
      for (int32_t e = table.row[i]; e < table.row[i + 1]; ++e) {
        const int32_t r = regions.label[table.neighbours[e]];
        if (r == kNoRegion || r == best) continue;
        const double d = regions.planes[r].Distance(q);
        if (d > max_distance) continue;
        const bool better = best == own ? d < best_distance - kSwitchVoxels
                                        : d < best_distance || (d == best_distance && r < best);
        if (best == kNoRegion || better) {
          best = r;
          best_distance = d;
        }
      }
      if (best != own) {
        regions.label[i] = best;
        changed = true;
      }
    }
  }
  return passes;
}

// The normal's sign chosen so its largest component is positive.
Eigen::Vector3d CanonicalSign(const Eigen::Vector3d& n) {
  Eigen::Index largest = 0;
  n.cwiseAbs().maxCoeff(&largest);
  return n[largest] < 0.0 ? Eigen::Vector3d(-n) : n;
}

}  // namespace

std::string SegmentationOptions::Validate() const {
  std::ostringstream bad;
  if (normal_half_width < 1 || normal_half_width > 8)
    bad << "normal_half_width " << normal_half_width << " is outside 1..8";
  else if (!(max_angle_deg > 0.0 && max_angle_deg < 90.0))
    bad << "max_angle_deg " << max_angle_deg << " is outside (0, 90)";
  else if (!(std::isfinite(max_distance_voxels) && max_distance_voxels > 0.0))
    bad << "max_distance_voxels " << max_distance_voxels << " is not a finite number > 0";
  else if (min_voxels < 3)
    bad << "min_voxels " << min_voxels << " is below 3 (a plane needs 3 voxels)";
  else if (!(max_seed_planarity > 0.0 && max_seed_planarity <= 1.0))
    bad << "max_seed_planarity " << max_seed_planarity << " is outside (0, 1]";
  else if (!(std::isfinite(min_width_voxels) && min_width_voxels >= 0.0))
    bad << "min_width_voxels " << min_width_voxels << " is not a finite number >= 0";
  return bad.str();
}

std::string SegmentationSummary::BriefReport() const {
  const double share = voxels > 0 ? 100.0 * voxels_in_surfaces / voxels : 0.0;
  char line[160];
  std::snprintf(line, sizeof(line), "%d surfaces, %d of %d voxels (%.1f%%), %.3f s, %.2f MB",
                surfaces, voxels_in_surfaces, voxels, share, seconds, bytes / 1e6);
  return line;
}

const PlanarSurface* SurfaceSegmentation::SurfaceOf(const VoxelKey& key) const {
  const auto it = surface_of_.find(key);
  return it == surface_of_.end() ? nullptr : &surfaces_[it->second];
}

SurfaceSegmentation SurfaceSegmentation::Segment(const VoxelMap& map,
                                                 const SegmentationOptions& options) {
  const std::string invalid = options.Validate();
  RASSL_CHECK_MSG(invalid.empty(), invalid);
  const double resolution = map.resolution();
  RASSL_CHECK_MSG(std::isfinite(resolution) && resolution > 0.0, "resolution " << resolution);
  const auto start = std::chrono::steady_clock::now();
  SurfaceSegmentation result(resolution);
  result.summary_.voxels = static_cast<int>(map.size());
  if (map.empty()) return result;

  // Steps 1-3: local fits, seeds, growth.
  const VoxelGrid grid(map);
  const VoxelTable table = BuildTable(map, grid);
  const std::vector<LocalFit> fits = LocalFits(map, grid, table, options);
  Regions regions = GrowRegions(table, fits, options);

  // Step 4: voxels to the nearest adjacent plane; regions on one plane
  // merged (the first passes make the parts of a stepped wall adjacent), the
  // planes refitted and the voxels reassigned to them.
  int passes = Reassign(table, options.max_distance_voxels, regions);
  result.summary_.merged_regions = MergeRegions(table, options, regions);
  RefitPlanes(table, regions);
  passes += Reassign(table, options.max_distance_voxels, regions);
  result.summary_.reassign_passes = passes;

  // Step 5: each region's final moments and the box of its voxels.
  std::vector<Moments> moments(regions.planes.size());
  std::vector<Eigen::AlignedBox3d> boxes(regions.planes.size());
  for (size_t i = 0; i < table.keys.size(); ++i) {
    const int32_t r = regions.label[i];
    if (r == kNoRegion) continue;
    moments[r].Add(table.positions[i]);
    boxes[r].extend(table.positions[i]);
  }

  // The surfaces: regions of min_voxels or more with a plane, largest first.
  const Eigen::Vector3d origin_center = map.CenterOf(table.keys.front());
  std::vector<int32_t> order(regions.planes.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int32_t a, int32_t b) { return moments[a].count > moments[b].count; });
  std::vector<int32_t> surface_of_region(regions.planes.size(), kNoRegion);
  for (const int32_t r : order) {
    const auto fit = moments[r].FitPlane();
    if (!fit || moments[r].count < options.min_voxels || fit->width < options.min_width_voxels) {
      ++regions.dropped;
      continue;
    }
    PlanarSurface surface;
    surface.normal = CanonicalSign(fit->plane.normal);
    surface.centroid = origin_center + fit->plane.point * resolution;
    surface.rms = std::sqrt(fit->sum_squares / moments[r].count) * resolution;
    surface.voxels = moments[r].count;
    const Eigen::Vector3d half = Eigen::Vector3d::Constant(0.5);
    surface.bounds = Eigen::AlignedBox3d(origin_center + (boxes[r].min() - half) * resolution,
                                         origin_center + (boxes[r].max() + half) * resolution);
    surface_of_region[r] = static_cast<int32_t>(result.surfaces_.size());
    result.surfaces_.push_back(surface);
    result.summary_.voxels_in_surfaces += surface.voxels;
  }

  // The voxel-to-surface table, for the voxels in a surface.
  result.surface_of_.reserve(result.summary_.voxels_in_surfaces);
  for (size_t i = 0; i < table.keys.size(); ++i) {
    const int32_t r = regions.label[i];
    if (r != kNoRegion && surface_of_region[r] != kNoRegion) {
      result.surface_of_.emplace(table.keys[i], surface_of_region[r]);
    }
  }

  // The summary. A hash node holds the next pointer, the value and the cached
  // hash (libstdc++ caches it for a hash that is not noexcept); the
  // allocator's own overhead is not counted.
  SegmentationSummary& summary = result.summary_;
  summary.surfaces = static_cast<int>(result.surfaces_.size());
  summary.dropped_regions = regions.dropped;
  summary.unfit_voxels = static_cast<int>(
      std::count_if(fits.begin(), fits.end(), [](const LocalFit& f) { return !f.valid; }));
  constexpr size_t kNodeBytes =
      sizeof(void*) + sizeof(std::pair<const VoxelKey, int32_t>) + sizeof(size_t);
  summary.bytes =
      sizeof(SurfaceSegmentation) + result.surfaces_.capacity() * sizeof(PlanarSurface) +
      result.surface_of_.bucket_count() * sizeof(void*) + result.surface_of_.size() * kNodeBytes;
  summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace rassl
