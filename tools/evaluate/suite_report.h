// The category summary of a suite's evaluation (issue 12): for each
// placement x motion (line of sight / occluded / around the corner x static
// / moving / intermittent) and for the whole suite, the error statistics at
// the highest evaluated order over every frame with an estimate of the
// category's worlds (median, p90, share within 0.5 m and 1 m), the gain over
// direct-only (1 - mean error at the highest order / mean at order 0, as in
// the per-scenario table), the 95% ellipsoid coverage, the frames off by more
// than 1 m with the share of them in which the search missed the source
// (ScoreRow::far_frames), and an error CDF picture. It is computed from the worlds' errors.csv
// texts only, so a merge of shards and an unsharded run give the same bytes.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "core/localize/metrics.h"
#include "tools/evaluate/suite_evaluation.h"

namespace rassl::tools {

struct CategoryRow {
  std::string placement;  // or "all"
  std::string motion;     // or "all"
  int worlds = 0;
  int failed = 0;
  int order = 0;                  // the highest order evaluated
  int frames = 0;                 // frames at that order
  ErrorStats error;               // at that order, frames with an estimate
  ErrorStats direct;              // at order 0
  double gain_over_direct = 0.0;  // meaningful when both have estimates
  bool has_gain = false;
  double ellipsoid_coverage = 0.0;
  // Frames off by more than kFarError with a truth_lead, and the share of
  // them in which the truth scores higher than the estimate (ScoreRow's).
  int far_frames = 0;
  double far_truth_higher = 0.0;
  // Frames off by more than kFarError in which no filter ran (ScoreRow's);
  // the older, 7-field errors.csv files cannot tell, and count none.
  int far_carried = 0;
  std::vector<double> errors;         // the sample behind `error`, for the CDF
  std::vector<double> direct_errors;  // ... and behind `direct`
};

// The rows in a fixed order: every category with a world, then "all".
// Throws rassl::Error naming the world for an errors.csv it cannot read.
std::vector<CategoryRow> SummarizeSuite(const std::vector<WorldResult>& results);

std::string CategoriesCsv(const std::vector<CategoryRow>& rows);
std::string CategoriesJson(const std::vector<CategoryRow>& rows);
std::string FormatCategoryTable(const std::vector<CategoryRow>& rows);

// "cdf_<placement>_<motion>.svg" -> the picture, for every row.
std::map<std::string, std::string> CdfPictures(const std::vector<CategoryRow>& rows);

}  // namespace rassl::tools
