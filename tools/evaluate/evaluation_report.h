// The outputs of `rassl evaluate`: metrics.json, metrics.csv, frames.csv,
// the printed table, and the SVG pictures (error over time with silent
// periods shaded and the generalized variance beside it; a top view with the
// trajectory, estimates, 95% ellipses and one frame's ray paths; error
// against the maximum reflection order).
#pragma once

#include <filesystem>
#include <string>

#include "core/formats/atomic_file.h"
#include "core/localize/inverse_ray_tracer.h"
#include "tools/evaluate/evaluation.h"

namespace rassl::tools {

// With `timings` false the latency fields (wall time, which differs from run
// to run) are left out, so the files are a function of the inputs and seeds
// alone (the suite outputs, which must be the same bytes however sharded).
void WriteMetricsJson(const EvaluationResult& result, const std::filesystem::path& path,
                      bool timings = true);
std::string MetricsJsonText(const EvaluationResult& result, bool timings = true);
std::string MetricsCsvText(const EvaluationResult& result, bool timings = true);
void WriteMetricsCsv(const EvaluationResult& result, const std::filesystem::path& path,
                     bool timings = true);
void WriteFramesCsv(const EvaluationResult& result, const std::filesystem::path& path);

// One line per scenario x window x order, then the gain of the highest order
// over direct-only.
std::string FormatTable(const EvaluationResult& result);

// Writes error_time_<s>.svg, top_view_<s>.svg and error_vs_order_<s>.svg for
// each scenario into the output set `dir`; returns the files written.
std::vector<std::filesystem::path> WritePictures(const EvaluationResult& result,
                                                 const InverseTracerOptions& tracer,
                                                 OutputFolder& dir);

}  // namespace rassl::tools
