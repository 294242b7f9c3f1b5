#include "tools/evaluate/evaluation_report.h"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "core/formats/atomic_file.h"
#include "sim/mesh/mesh_loader.h"
#include "tools/evaluate/svg.h"

namespace rassl::tools {
namespace {

using nlohmann::ordered_json;

// The chi-square quantile of 2 degrees of freedom at 0.95, for the 2D
// (top-view) marginal of the 95% ellipsoid.
constexpr double kChiSquare2Dof95 = 5.991464547107979;

int HighestOrder(const EvaluationResult& result) {
  int highest = 0;
  for (const ScoreRow& row : result.rows) highest = std::max(highest, row.order);
  return highest;
}

const ScoreRow* FindRow(const EvaluationResult& result, const std::string& scenario,
                        const std::string& window, int order) {
  for (const ScoreRow& row : result.rows) {
    if (row.scenario == scenario && row.window == window && row.order == order) return &row;
  }
  return nullptr;
}

// 1 - mean(highest order) / mean(direct only), per scenario and window.
std::optional<double> GainOverDirect(const EvaluationResult& result, const ScoreRow& row) {
  if (row.order == 0) return std::nullopt;
  const ScoreRow* direct = FindRow(result, row.scenario, row.window, 0);
  if (direct == nullptr || direct->error.count == 0 || row.error.count == 0) return std::nullopt;
  return 1.0 - row.error.mean / direct->error.mean;
}

ordered_json RowJson(const EvaluationResult& result, const ScoreRow& row, bool timings) {
  ordered_json j;
  j["scenario"] = row.scenario;
  j["window"] = row.window;
  j["order"] = row.order;
  j["frames"] = row.frames;
  j["frames_with_estimate"] = row.error.count;
  j["frames_without_estimate"] = row.frames_without_estimate;
  j["error_mean"] = row.error.mean;
  j["error_median"] = row.error.median;
  j["error_p90"] = row.error.p90;
  j["error_std"] = row.error.stddev;
  j["within_0_5m"] = row.error.within_0_5;
  j["within_1m"] = row.error.within_1;
  j["ellipsoid_95_coverage"] = row.ellipsoid_coverage;
  j["onsets"] = row.onsets;
  j["onsets_fixed"] = row.onsets_fixed;
  j["time_to_first_fix"] = row.time_to_first_fix;
  if (timings) {
    j["latency_mean_ms"] = row.latency_mean_ms;
    j["latency_p99_ms"] = row.latency_p99_ms;
  }
  const auto gain = GainOverDirect(result, row);
  j["gain_over_direct"] = gain ? ordered_json(*gain) : ordered_json(nullptr);
  j["far_error_m"] = kFarError;
  j["far_frames"] = row.far_frames;
  j["far_truth_scores_higher"] = row.far_truth_higher;
  j["far_frames_carried"] = row.far_carried;
  return j;
}

std::string CsvNumber(double value) { return fmt::format("{:.6g}", value); }

// The silent spans of a sample: runs of frames where the source is quiet.
std::vector<std::pair<double, double>> SilentSpans(const ScenarioSample& sample) {
  std::vector<std::pair<double, double>> spans;
  const double dt = 1.0 / sample.scenario.frame_rate;
  for (const TruthFrame& frame : sample.truth) {
    const bool active = !frame.sources.empty() && frame.sources.front().active;
    if (active) continue;
    if (!spans.empty() && std::abs(spans.back().second - frame.time) < 1e-9) {
      spans.back().second = frame.time + dt;
    } else {
      spans.emplace_back(frame.time, frame.time + dt);
    }
  }
  return spans;
}

std::vector<const FrameRecord*> RunOf(const EvaluationResult& result, const std::string& scenario,
                                      uint64_t seed, int order) {
  std::vector<const FrameRecord*> run;
  for (const FrameRecord& record : result.frames) {
    if (record.scenario == scenario && record.seed == seed && record.order == order) {
      run.push_back(&record);
    }
  }
  return run;
}

// Error over time (top) and generalized variance (bottom), silent spans shaded.
std::string ErrorTimePicture(const EvaluationResult& result, const ScenarioSample& sample) {
  const std::string& name = sample.label;
  const int order = HighestOrder(result);
  const auto run = RunOf(result, name, sample.scenario.seed, order);
  const auto direct = RunOf(result, name, sample.scenario.seed, 0);
  const double t_end = sample.scenario.duration;
  double max_error = 1.0;
  double min_gv = 1e-6, max_gv = 1.0;
  for (const FrameRecord* r : run) {
    if (!r->estimate.position) continue;
    max_error = std::max(max_error, r->error);
    if (r->estimate.generalized_variance > 0) {
      min_gv = std::min(min_gv, r->estimate.generalized_variance);
      max_gv = std::max(max_gv, r->estimate.generalized_variance);
    }
  }
  max_error = std::min(max_error * 1.05, 8.0);

  Svg svg(900, 590);
  svg.Text(450, 22,
           fmt::format("{}: localization error over time (seed {}, order {} vs direct only)", name,
                       sample.scenario.seed, order),
           14, "middle");
  Chart error(svg, 70, 40, 800, 250, 0.0, t_end, 0.0, max_error);
  Chart gv(svg, 70, 385, 800, 150, 0.0, t_end, min_gv, max_gv, /*log_y=*/true);
  for (const auto& [begin, end] : SilentSpans(sample)) {
    for (Chart* chart : {&error, &gv}) {
      svg.Rect(chart->X(begin), chart->top(), chart->X(std::min(end, t_end)) - chart->X(begin),
               chart->height(), "#f4a6a6", 0.35);
    }
  }
  error.DrawAxes("time (s)", "3D error (m)");
  gv.DrawAxes("time (s)", "generalized variance (m^6)");

  // Lines break where a frame has no estimate.
  auto draw = [&](const std::vector<const FrameRecord*>& records, const std::string& color,
                  double width, bool dots) {
    std::vector<std::pair<double, double>> line;
    for (const FrameRecord* r : records) {
      if (!r->estimate.position) {
        svg.Polyline(line, color, width);
        line.clear();
        continue;
      }
      line.push_back(error(r->time, std::min(r->error, max_error)));
      if (dots) {
        const bool converged = r->estimate.status == EstimateStatus::kConverged;
        svg.Circle(error.X(r->time), error.Y(std::min(r->error, max_error)), 2.2,
                   converged ? "#1f5fbf" : "#e08a00");
      }
    }
    svg.Polyline(line, color, width);
  };
  draw(direct, "#999999", 1.0, false);
  draw(run, "#1f5fbf", 1.5, true);
  std::vector<std::pair<double, double>> gv_line;
  for (const FrameRecord* r : run) {
    if (r->estimate.position && r->estimate.generalized_variance > 0) {
      gv_line.push_back(gv(r->time, r->estimate.generalized_variance));
    }
  }
  svg.Polyline(gv_line, "#2a8a2a", 1.2);
  svg.Line(gv.X(0), gv.Y(0.01), gv.X(t_end), gv.Y(0.01), "#2a8a2a", 1.0, "4 3");

  // Legend.
  svg.Circle(80, 346, 3, "#1f5fbf");
  svg.Text(88, 350, fmt::format("order {} (converged)", order), 11);
  svg.Circle(230, 346, 3, "#e08a00");
  svg.Text(238, 350, "tracking", 11);
  svg.Line(310, 346, 330, 346, "#999999");
  svg.Text(336, 350, "direct only", 11);
  svg.Rect(420, 340, 14, 10, "#f4a6a6", 0.6);
  svg.Text(440, 350, "source silent", 11);
  svg.Line(540, 346, 560, 346, "#2a8a2a", 1.0, "4 3");
  svg.Text(566, 350, "sigma_c = 0.01", 11);
  return svg.str();
}

// Top view: walls and occluders, trajectory, estimates with 95% ellipses,
// and the ray paths of the frame with the most signals.
std::string TopViewPicture(const EvaluationResult& result, const ScenarioSample& sample,
                           const InverseTracerOptions& tracer_options) {
  const std::string& name = sample.label;
  const sim::TriangleMesh mesh = sim::LoadMesh(sample.scenario.mesh);
  const Eigen::AlignedBox3d box = mesh.Bounds();
  const double margin = 0.5;
  const double x0 = box.min().x() - margin, x1 = box.max().x() + margin;
  const double y0 = box.min().y() - margin, y1 = box.max().y() + margin;
  const double scale = std::min(640.0 / (x1 - x0), 640.0 / (y1 - y0));
  const double w = (x1 - x0) * scale, h = (y1 - y0) * scale;

  Svg svg(w + 110, h + 126);
  svg.Text((w + 110) / 2, 22, fmt::format("{}: top view (seed {})", name, sample.scenario.seed), 14,
           "middle");
  Chart chart(svg, 70, 40, w, h, x0, x1, y0, y1);
  chart.DrawAxes("x (m)", "y (m)");

  // Vertical triangles project to wall and occluder outlines.
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const Eigen::Vector3i& tri = mesh.triangles[t];
    const Eigen::Vector3d a = mesh.vertices[tri[0]], b = mesh.vertices[tri[1]],
                          c = mesh.vertices[tri[2]];
    const Eigen::Vector3d n = (b - a).cross(c - a).normalized();
    if (std::abs(n.z()) > 0.1) continue;
    for (auto [p, q] : {std::pair{a, b}, std::pair{b, c}, std::pair{c, a}}) {
      if ((p - q).head<2>().norm() < 1e-6) continue;
      svg.Line(chart.X(p.x()), chart.Y(p.y()), chart.X(q.x()), chart.Y(q.y()), "#333", 1.6);
    }
  }

  // One frame's ray paths.
  size_t busiest = 0;
  for (size_t i = 0; i < sample.observations.size(); ++i) {
    if (sample.observations[i].signals.size() > sample.observations[busiest].signals.size()) {
      busiest = i;
    }
  }
  InverseTracerOptions options = tracer_options;
  options.max_order = HighestOrder(result);
  const InverseRayTracer tracer(sample.map, options);
  const char* kOrderColors[] = {"#d62728", "#ff7f0e", "#9467bd", "#8c564b", "#17becf"};
  if (!sample.observations.empty()) {
    for (const RayPath& path : tracer.TraceObservation(sample.observations[busiest])) {
      for (const RaySegment& segment : path.segments) {
        const Eigen::Vector3d end = segment.origin + segment.length * segment.direction;
        // An edge branch (core/localize/inverse_ray_tracer.h) dashed.
        svg.Line(chart.X(segment.origin.x()), chart.Y(segment.origin.y()), chart.X(end.x()),
                 chart.Y(end.y()), kOrderColors[std::min(segment.order, 4)], 0.8,
                 segment.branch > 0 ? "4,3" : "");
      }
    }
  }

  // Trajectory of the source and of the array.
  std::vector<std::pair<double, double>> source_line, array_line;
  for (const TruthFrame& frame : sample.truth) {
    if (!frame.sources.empty()) {
      source_line.push_back(chart(frame.sources[0].position.x(), frame.sources[0].position.y()));
    }
    array_line.push_back(chart(frame.world_T_array.position.x(), frame.world_T_array.position.y()));
  }
  svg.Polyline(source_line, "#2a8a2a", 2.5, 0.8);
  if (!source_line.empty()) {
    svg.Circle(source_line.front().first, source_line.front().second, 5, "#2a8a2a");
  }
  svg.Polyline(array_line, "#000", 2.0);
  if (!array_line.empty())
    svg.Circle(array_line.front().first, array_line.front().second, 5, "#000");

  // Estimates with their 95% ellipses (the xy marginal).
  for (const FrameRecord* r : RunOf(result, name, sample.scenario.seed, HighestOrder(result))) {
    if (!r->estimate.position) continue;
    const Eigen::Vector3d& p = *r->estimate.position;
    svg.Circle(chart.X(p.x()), chart.Y(p.y()), 2.0, "#1f5fbf", 0.7);
    if (!r->estimate.covariance) continue;
    const Eigen::Matrix2d c = r->estimate.covariance->topLeftCorner<2, 2>();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eigen(c);
    if (eigen.info() != Eigen::Success || eigen.eigenvalues().minCoeff() <= 0) continue;
    const double rx = std::sqrt(kChiSquare2Dof95 * eigen.eigenvalues()[1]) * scale;
    const double ry = std::sqrt(kChiSquare2Dof95 * eigen.eigenvalues()[0]) * scale;
    const Eigen::Vector2d major = eigen.eigenvectors().col(1);
    // Screen y points down, so the angle flips sign.
    const double angle = -std::atan2(major.y(), major.x()) * 180.0 / M_PI;
    svg.Ellipse(chart.X(p.x()), chart.Y(p.y()), rx, ry, angle, "#1f5fbf", 0.25);
  }

  // Legend.
  const double ly = h + 96;
  svg.Circle(80, ly - 4, 4, "#2a8a2a");
  svg.Text(95, ly, "source", 11);
  svg.Circle(160, ly - 4, 4, "#000");
  svg.Text(168, ly, "array", 11);
  svg.Circle(215, ly - 4, 3, "#1f5fbf");
  svg.Text(222, ly, "estimates, 95% ellipses", 11);
  svg.Text(370, ly, fmt::format("rays of frame {} by order:", busiest), 11);
  for (int k = 0; k <= 4; ++k) {
    svg.Line(520 + 40 * k, ly - 4, 540 + 40 * k, ly - 4, kOrderColors[k], 2.0);
    svg.Text(543 + 40 * k, ly, std::to_string(k), 11);
  }
  svg.Line(70, ly + 14, 90, ly + 14, "#555", 2.0, "4,3");
  svg.Text(95, ly + 18, "edge branch (past an edge within the direction's error)", 11);
  return svg.str();
}

// Mean error +- one standard deviation against the maximum order, per window.
std::string ErrorOrderPicture(const EvaluationResult& result, const std::string& name) {
  std::map<std::string, std::vector<const ScoreRow*>> by_window;
  double max_error = 0.5;
  int max_order = 0;
  for (const ScoreRow& row : result.rows) {
    if (row.scenario != name || row.error.count == 0) continue;
    by_window[row.window].push_back(&row);
    max_error = std::max(max_error, row.error.mean + row.error.stddev);
    max_order = std::max(max_order, row.order);
  }
  Svg svg(640, 420);
  svg.Text(320, 22, fmt::format("{}: error against maximum reflection order", name), 14, "middle");
  Chart chart(svg, 70, 40, 520, 300, -0.5, max_order + 0.5, 0.0, max_error * 1.1);
  chart.DrawAxes("maximum reflection order (0: direct only)", "3D error (m), mean +- std",
                 max_order + 1);
  const char* kColors[] = {"#1f5fbf", "#d62728", "#2a8a2a", "#9467bd", "#ff7f0e"};
  int index = 0;
  for (const auto& [window, rows] : by_window) {
    const std::string color = kColors[index % 5];
    const double offset = 0.08 * (index - 0.5 * (by_window.size() - 1));
    std::vector<std::pair<double, double>> line;
    for (const ScoreRow* row : rows) {
      const double x = row->order + offset;
      svg.Line(chart.X(x), chart.Y(row->error.mean - row->error.stddev), chart.X(x),
               chart.Y(row->error.mean + row->error.stddev), color, 1.2);
      svg.Circle(chart.X(x), chart.Y(row->error.mean), 3.5, color);
      line.push_back(chart(x, row->error.mean));
    }
    svg.Polyline(line, color, 1.2);
    svg.Line(90 + 110 * index, 400, 110 + 110 * index, 400, color, 2.0);
    svg.Text(115 + 110 * index, 404, window, 11);
    ++index;
  }
  return svg.str();
}

void WriteText(const std::filesystem::path& path, const std::string& text) {
  WriteFileAtomically(path, [&](std::ostream& out) { out << text; });
}

}  // namespace

void WriteMetricsJson(const EvaluationResult& result, const std::filesystem::path& path,
                      bool timings) {
  WriteText(path, MetricsJsonText(result, timings));
}

std::string MetricsJsonText(const EvaluationResult& result, bool timings) {
  ordered_json j;
  j["schema"] = "rassl.metrics/1";
  j["rows"] = ordered_json::array();
  for (const ScoreRow& row : result.rows) j["rows"].push_back(RowJson(result, row, timings));
  j["directions"] = ordered_json::array();
  for (const DirectionScoreRow& row : result.direction_rows) {
    ordered_json d;
    d["scenario"] = row.scenario;
    d["frames"] = row.frames;
    d["directions"] = row.directions;
    d["error_mean_deg"] = row.error_mean_deg;
    d["error_median_deg"] = row.error_median_deg;
    d["error_p90_deg"] = row.error_p90_deg;
    d["matched_within_deg"] = kMatchAngleDeg;
    d["matched"] = row.matched;
    d["direct_found"] = row.direct_found;
    d["first_is_direct"] = row.first_is_direct;
    d["direct_error_mean_deg"] = row.direct_error_mean_deg;
    d["direct_error_median_deg"] = row.direct_error_median_deg;
    d["spurious_max_order"] = kSpuriousMaxOrder;
    d["spurious"] = row.spurious;
    d["strongest_spurious"] = row.strongest_spurious;
    d["delays"] = row.delays;
    d["delay_error_median_s"] = row.delay_error_median;
    d["delay_error_p90_s"] = row.delay_error_p90;
    d["delay_within_0_2ms"] = row.delay_within_0_2ms;
    d["delay_floor_margin_db"] = kDelayFloorMarginDb;
    d["delays_above_floor"] = row.delays_above_floor;
    d["delay_above_floor_error_median_s"] = row.delay_above_floor_error_median;
    d["delay_above_floor_error_p90_s"] = row.delay_above_floor_error_p90;
    d["delay_above_floor_within_0_2ms"] = row.delay_above_floor_within_0_2ms;
    d["matched_within_s"] = kMatchDelay;
    d["timed"] = row.timed;
    d["spurious_timed"] = row.spurious_timed;
    d["strongest_spurious_timed"] = row.strongest_spurious_timed;
    j["directions"].push_back(d);
  }
  return j.dump(2) + "\n";
}

void WriteMetricsCsv(const EvaluationResult& result, const std::filesystem::path& path,
                     bool timings) {
  WriteText(path, MetricsCsvText(result, timings));
}

std::string MetricsCsvText(const EvaluationResult& result, bool timings) {
  std::string csv =
      "scenario,window,order,frames,frames_with_estimate,frames_without_estimate,error_mean,"
      "error_median,error_p90,error_std,within_0_5m,within_1m,ellipsoid_95_coverage,onsets,"
      "onsets_fixed,time_to_first_fix,";
  csv += timings ? "latency_mean_ms,latency_p99_ms,gain_over_direct," : "gain_over_direct,";
  csv += "far_frames,far_truth_scores_higher,far_frames_carried\n";
  for (const ScoreRow& row : result.rows) {
    const auto gain = GainOverDirect(result, row);
    csv += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},", row.scenario, row.window,
                       row.order, row.frames, row.error.count, row.frames_without_estimate,
                       CsvNumber(row.error.mean), CsvNumber(row.error.median),
                       CsvNumber(row.error.p90), CsvNumber(row.error.stddev),
                       CsvNumber(row.error.within_0_5), CsvNumber(row.error.within_1),
                       CsvNumber(row.ellipsoid_coverage), row.onsets, row.onsets_fixed,
                       CsvNumber(row.time_to_first_fix));
    if (timings) {
      csv += fmt::format("{},{},", CsvNumber(row.latency_mean_ms), CsvNumber(row.latency_p99_ms));
    }
    csv += fmt::format("{},{},{},{}\n", gain ? CsvNumber(*gain) : "", row.far_frames,
                       CsvNumber(row.far_truth_higher), row.far_carried);
  }
  return csv;
}

void WriteFramesCsv(const EvaluationResult& result, const std::filesystem::path& path) {
  WriteFileAtomically(path, [&](std::ostream& out) {
    out << "scenario,seed,order,frame,time,active,status,truth_x,truth_y,truth_z,est_x,est_y,"
           "est_z,error,inside_95,generalized_variance,iterations,paths,latency_ms,truth_lead\n";
    for (const FrameRecord& r : result.frames) {
      const auto& e = r.estimate;
      std::string position = ",,";
      std::string error;
      if (e.position) {
        position = fmt::format("{},{},{}", CsvNumber(e.position->x()), CsvNumber(e.position->y()),
                               CsvNumber(e.position->z()));
        error = CsvNumber(r.error);
      }
      out << fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", r.scenario,
                         r.seed, r.order, r.frame, CsvNumber(r.time), r.active ? 1 : 0,
                         ToString(e.status), CsvNumber(r.truth.x()), CsvNumber(r.truth.y()),
                         CsvNumber(r.truth.z()), position, error, r.inside_95 ? 1 : 0,
                         CsvNumber(e.generalized_variance), e.iterations, e.paths,
                         CsvNumber(e.latency_ms), r.truth_lead ? CsvNumber(*r.truth_lead) : "");
    }
  });
}

std::string FormatTable(const EvaluationResult& result) {
  std::string table = fmt::format(
      "{:<24} {:<8} {:>5} {:>6} {:>7} {:>7} {:>7} {:>7} {:>6} {:>6} {:>6} {:>7} {:>8} {:>8} "
      "{:>6} {:>5} {:>6} {:>7}\n",
      "scenario", "window", "order", "n", "mean", "median", "p90", "std", "<0.5m", "<1m", "in95",
      "ttff_s", "lat_ms", "lat99_ms", "gain", "far", "missed", "carried");
  for (const ScoreRow& row : result.rows) {
    const auto gain = GainOverDirect(result, row);
    table += fmt::format(
        "{:<24} {:<8} {:>5} {:>6} {:>7.3f} {:>7.3f} {:>7.3f} {:>7.3f} {:>6.2f} {:>6.2f} {:>6.2f} "
        "{:>7.2f} {:>8.2f} {:>8.2f} {:>6} {:>5} {:>6} {:>7}\n",
        row.scenario, row.window, row.order, row.error.count, row.error.mean, row.error.median,
        row.error.p90, row.error.stddev, row.error.within_0_5, row.error.within_1,
        row.ellipsoid_coverage, row.time_to_first_fix, row.latency_mean_ms, row.latency_p99_ms,
        gain ? fmt::format("{:.0f}%", 100.0 * *gain) : "", row.far_frames,
        row.far_frames > 0 ? fmt::format("{:.0f}%", 100.0 * row.far_truth_higher) : "",
        row.far_carried);
  }

  // The front ends' directions against the true arrival directions.
  table += fmt::format(
      "\n{:<24} {:>6} {:>6} {:>9} {:>9} {:>9} {:>8} {:>8} {:>8} {:>8} {:>8} {:>10} {:>10} "
      "{:>9} {:>9} {:>8} {:>10} {:>9} {:>8} {:>9}\n",
      "directions", "frames", "dirs", "err_deg", "med_deg", "p90_deg",
      fmt::format("<{:g}deg", kMatchAngleDeg), "spurious", "first_sp", "direct", "first",
      "direct_deg", "direct_med", "dly_med_ms", "dly_p90_ms", "dly<0.2",
      fmt::format("+{:g}dB_med", kDelayFloorMarginDb),
      fmt::format("+{:g}dB<0.2", kDelayFloorMarginDb), "sp_time", "first_spt");
  for (const DirectionScoreRow& row : result.direction_rows) {
    table += fmt::format(
        "{:<24} {:>6} {:>6} {:>9.2f} {:>9.2f} {:>9.2f} {:>8.2f} {:>8.2f} {:>8.2f} {:>8.2f} "
        "{:>8.2f} {:>10.2f} {:>10.2f} {:>9} {:>9} {:>8} {:>10} {:>9} {:>8} {:>9}\n",
        row.scenario, row.frames, row.directions, row.error_mean_deg, row.error_median_deg,
        row.error_p90_deg, row.matched, row.spurious, row.strongest_spurious, row.direct_found,
        row.first_is_direct, row.direct_error_mean_deg, row.direct_error_median_deg,
        row.delays > 0 ? fmt::format("{:.3f}", 1e3 * row.delay_error_median) : "-",
        row.delays > 0 ? fmt::format("{:.3f}", 1e3 * row.delay_error_p90) : "-",
        row.delays > 0 ? fmt::format("{:.2f}", row.delay_within_0_2ms) : "-",
        row.delays_above_floor > 0 ? fmt::format("{:.3f}", 1e3 * row.delay_above_floor_error_median)
                                   : "-",
        row.delays_above_floor > 0 ? fmt::format("{:.2f}", row.delay_above_floor_within_0_2ms)
                                   : "-",
        row.timed > 0 ? fmt::format("{:.2f}", row.spurious_timed) : "-",
        row.timed > 0 ? fmt::format("{:.2f}", row.strongest_spurious_timed) : "-");
  }
  return table;
}

std::vector<std::filesystem::path> WritePictures(const EvaluationResult& result,
                                                 const InverseTracerOptions& tracer,
                                                 OutputFolder& dir) {
  std::vector<std::filesystem::path> written;
  for (const ScenarioSample& sample : result.samples) {
    const std::string& name = sample.label;
    const auto error_time = dir.File("error_time_" + name + ".svg");
    const auto top_view = dir.File("top_view_" + name + ".svg");
    const auto error_order = dir.File("error_vs_order_" + name + ".svg");
    WriteText(error_time, ErrorTimePicture(result, sample));
    WriteText(top_view, TopViewPicture(result, sample, tracer));
    WriteText(error_order, ErrorOrderPicture(result, name));
    written.insert(written.end(), {error_time, top_view, error_order});
  }
  return written;
}

}  // namespace rassl::tools
