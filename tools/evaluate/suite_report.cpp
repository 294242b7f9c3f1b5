// The suite's category summary (tools/evaluate/suite_report.h).
#include "tools/evaluate/suite_report.h"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "core/error.h"
#include "tools/evaluate/svg.h"

namespace rassl::tools {
namespace {

// The categories in report order (sim/worlds/suite_file.h's names).
const char* const kPlacements[] = {"line_of_sight", "occluded", "around_corner"};
const char* const kMotions[] = {"static", "moving", "intermittent"};

// The CDF's x range: beyond 4 m an estimate is in the wrong room part.
constexpr double kCdfMaxError = 4.0;  // m

// One parsed line of errors.csv.
struct FrameError {
  int order = 0;
  bool estimate = false;
  double error = 0.0;
  bool inside = false;
  std::optional<double> truth_lead;  // written since 2026-12-24; older shards have none
  bool has_lead_field = false;       // the file has the truth_lead column at all
};

std::vector<FrameError> ParseErrors(const WorldResult& world) {
  std::vector<FrameError> frames;
  std::istringstream in(world.errors_csv);
  std::string line;
  std::getline(in, line);  // header
  long number = 1;
  while (std::getline(in, line)) {
    ++number;
    std::vector<std::string> f;
    std::stringstream fields(line);
    for (std::string field; std::getline(fields, field, ',');) f.push_back(field);
    if (!line.empty() && line.back() == ',') f.emplace_back();
    if (f.size() != 7 && f.size() != 8) {
      throw Error(WorldErrorsName(world.world), number, "expected 7 or 8 fields");
    }
    FrameError e;
    const auto order = std::from_chars(f[0].data(), f[0].data() + f[0].size(), e.order);
    if (order.ec != std::errc() || order.ptr != f[0].data() + f[0].size() || e.order < 0) {
      throw Error(WorldErrorsName(world.world), number, "bad order (" + f[0] + ")");
    }
    e.estimate = f[4] == "1";
    if (e.estimate) {
      const auto [ptr, ec] = std::from_chars(f[5].data(), f[5].data() + f[5].size(), e.error);
      if (ec != std::errc() || ptr != f[5].data() + f[5].size() || !(e.error >= 0.0)) {
        throw Error(WorldErrorsName(world.world), number, "bad error value (" + f[5] + ")");
      }
    }
    e.inside = f[6] == "1";
    e.has_lead_field = f.size() == 8;
    if (f.size() == 8 && !f[7].empty()) {
      double lead = 0.0;
      const auto [ptr, ec] = std::from_chars(f[7].data(), f[7].data() + f[7].size(), lead);
      if (ec != std::errc() || ptr != f[7].data() + f[7].size() || !std::isfinite(lead)) {
        throw Error(WorldErrorsName(world.world), number, "bad truth_lead (" + f[7] + ")");
      }
      e.truth_lead = lead;
    }
    frames.push_back(e);
  }
  return frames;
}

double Mean(const std::vector<double>& v) {
  double sum = 0.0;
  for (double x : v) sum += x;
  return v.empty() ? 0.0 : sum / static_cast<double>(v.size());
}

// Adds a world's frames to a row.
void Accumulate(CategoryRow& row, const std::vector<FrameError>& frames, int order, int& inside) {
  for (const FrameError& e : frames) {
    if (e.order == order) {
      ++row.frames;
      if (e.estimate) {
        row.errors.push_back(e.error);
        inside += e.inside ? 1 : 0;
        if (e.error > kFarError && e.truth_lead) {
          ++row.far_frames;
          row.far_truth_higher += *e.truth_lead > 0.0 ? 1.0 : 0.0;  // a count until Finish
        } else if (e.error > kFarError && e.has_lead_field) {
          ++row.far_carried;
        }
      }
    }
    if (e.order == 0 && e.estimate) row.direct_errors.push_back(e.error);
  }
}

void Finish(CategoryRow& row, int inside) {
  row.error = SummarizeErrors(row.errors);
  row.direct = SummarizeErrors(row.direct_errors);
  row.ellipsoid_coverage =
      row.errors.empty() ? 0.0
                         : static_cast<double>(inside) / static_cast<double>(row.errors.size());
  row.has_gain = row.order > 0 && !row.errors.empty() && !row.direct_errors.empty() &&
                 Mean(row.direct_errors) > 0.0;
  if (row.has_gain) row.gain_over_direct = 1.0 - Mean(row.errors) / Mean(row.direct_errors);
  if (row.far_frames > 0) row.far_truth_higher /= row.far_frames;
}

std::string Num(double x) { return fmt::format("{:.6g}", x); }

}  // namespace

std::vector<CategoryRow> SummarizeSuite(const std::vector<WorldResult>& results) {
  // Parse every world once; the highest order anywhere is the one scored.
  std::vector<std::vector<FrameError>> parsed(results.size());
  int order = 0;
  for (size_t w = 0; w < results.size(); ++w) {
    if (!results[w].ok) continue;
    parsed[w] = ParseErrors(results[w]);
    for (const FrameError& e : parsed[w]) order = std::max(order, e.order);
  }

  std::vector<CategoryRow> rows;
  auto fill = [&](const std::string& placement, const std::string& motion) {
    CategoryRow row;
    row.placement = placement;
    row.motion = motion;
    row.order = order;
    int inside = 0;
    for (size_t w = 0; w < results.size(); ++w) {
      const SuiteWorld& world = results[w].world;
      if (placement != "all" && (world.placement != placement || world.motion != motion)) continue;
      ++row.worlds;
      if (!results[w].ok) {
        ++row.failed;
        continue;
      }
      Accumulate(row, parsed[w], order, inside);
    }
    Finish(row, inside);
    return row;
  };
  for (const char* placement : kPlacements) {
    for (const char* motion : kMotions) {
      CategoryRow row = fill(placement, motion);
      if (row.worlds > 0) rows.push_back(std::move(row));
    }
  }
  rows.push_back(fill("all", "all"));
  return rows;
}

std::string CategoriesCsv(const std::vector<CategoryRow>& rows) {
  std::string csv =
      "placement,motion,worlds,failed,order,frames,frames_with_estimate,error_mean,error_median,"
      "error_p90,within_0_5m,within_1m,ellipsoid_95_coverage,direct_error_median,"
      "gain_over_direct,far_frames,far_truth_scores_higher,far_frames_carried\n";
  for (const CategoryRow& r : rows) {
    csv += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", r.placement,
                       r.motion, r.worlds, r.failed, r.order, r.frames, r.error.count,
                       Num(r.error.mean), Num(r.error.median), Num(r.error.p90),
                       Num(r.error.within_0_5), Num(r.error.within_1), Num(r.ellipsoid_coverage),
                       Num(r.direct.median), r.has_gain ? Num(r.gain_over_direct) : "",
                       r.far_frames, Num(r.far_truth_higher), r.far_carried);
  }
  return csv;
}

std::string CategoriesJson(const std::vector<CategoryRow>& rows) {
  nlohmann::ordered_json j;
  j["schema"] = "rassl.suite-metrics/1";
  j["rows"] = nlohmann::ordered_json::array();
  for (const CategoryRow& r : rows) {
    nlohmann::ordered_json row;
    row["placement"] = r.placement;
    row["motion"] = r.motion;
    row["worlds"] = r.worlds;
    row["failed"] = r.failed;
    row["order"] = r.order;
    row["frames"] = r.frames;
    row["frames_with_estimate"] = r.error.count;
    row["error_mean"] = r.error.mean;
    row["error_median"] = r.error.median;
    row["error_p90"] = r.error.p90;
    row["within_0_5m"] = r.error.within_0_5;
    row["within_1m"] = r.error.within_1;
    row["ellipsoid_95_coverage"] = r.ellipsoid_coverage;
    row["direct_error_median"] = r.direct.median;
    row["gain_over_direct"] =
        r.has_gain ? nlohmann::ordered_json(r.gain_over_direct) : nlohmann::ordered_json(nullptr);
    row["far_error_m"] = kFarError;
    row["far_frames"] = r.far_frames;
    row["far_truth_scores_higher"] = r.far_truth_higher;
    row["far_frames_carried"] = r.far_carried;
    j["rows"].push_back(row);
  }
  return j.dump(2) + "\n";
}

std::string FormatCategoryTable(const std::vector<CategoryRow>& rows) {
  std::string table = fmt::format(
      "{:<14} {:<13} {:>6} {:>6} {:>7} {:>7} {:>7} {:>6} {:>6} {:>6} {:>8} {:>6} {:>5} "
      "{:>6} {:>7}\n",
      "placement", "motion", "worlds", "failed", "n", "median", "p90", "<0.5m", "<1m", "in95",
      "dir_med", "gain", "far", "missed", "carried");
  for (const CategoryRow& r : rows) {
    table += fmt::format(
        "{:<14} {:<13} {:>6} {:>6} {:>7} {:>7.3f} {:>7.3f} {:>6.2f} {:>6.2f} {:>6.2f} {:>8.3f} "
        "{:>6} {:>5} {:>6} {:>7}\n",
        r.placement, r.motion, r.worlds, r.failed, r.error.count, r.error.median, r.error.p90,
        r.error.within_0_5, r.error.within_1, r.ellipsoid_coverage, r.direct.median,
        r.has_gain ? fmt::format("{:.0f}%", 100.0 * r.gain_over_direct) : "", r.far_frames,
        r.far_frames > 0 ? fmt::format("{:.0f}%", 100.0 * r.far_truth_higher) : "", r.far_carried);
  }
  return table;
}

std::map<std::string, std::string> CdfPictures(const std::vector<CategoryRow>& rows) {
  std::map<std::string, std::string> pictures;
  for (const CategoryRow& r : rows) {
    Svg svg(640, 440);
    svg.Text(320, 22,
             fmt::format("{} / {}: error CDF ({} worlds, {} estimates)", r.placement, r.motion,
                         r.worlds - r.failed, r.error.count),
             14, "middle");
    Chart chart(svg, 70, 40, 520, 320, 0.0, kCdfMaxError, 0.0, 1.0);
    chart.DrawAxes("3D error (m)", "share of estimates with error <= x");
    // The empirical CDF as a staircase, clipped at the x range.
    auto curve = [&](std::vector<double> errors, const std::string& color, double width) {
      if (errors.empty()) return;
      std::sort(errors.begin(), errors.end());
      std::vector<std::pair<double, double>> line = {chart(0.0, 0.0)};
      const double n = static_cast<double>(errors.size());
      for (size_t k = 0; k < errors.size(); ++k) {
        if (errors[k] > kCdfMaxError) break;
        line.push_back(chart(errors[k], k / n));
        line.push_back(chart(errors[k], (k + 1) / n));
      }
      const auto below = std::upper_bound(errors.begin(), errors.end(), kCdfMaxError);
      line.push_back(chart(kCdfMaxError, static_cast<double>(below - errors.begin()) / n));
      svg.Polyline(line, color, width);
    };
    curve(r.direct_errors, "#999999", 1.2);
    curve(r.errors, "#1f5fbf", 1.8);
    for (double x : {0.5, 1.0}) {
      svg.Line(chart.X(x), chart.top(), chart.X(x), chart.top() + chart.height(), "#cccccc", 1.0,
               "4 3");
    }
    svg.Line(80, 420, 100, 420, "#1f5fbf", 2.0);
    svg.Text(105, 424, fmt::format("order {}", r.order), 11);
    svg.Line(180, 420, 200, 420, "#999999", 2.0);
    svg.Text(205, 424, "direct only (order 0)", 11);
    pictures[fmt::format("cdf_{}_{}.svg", r.placement, r.motion)] = svg.str();
  }
  return pictures;
}

}  // namespace rassl::tools
