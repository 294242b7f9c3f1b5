// The suite's category summary on hand-made per-frame errors: the pooled
// statistics, the gain over direct-only, the coverage and the failed worlds
// come out as computed by hand.
#include "tools/evaluate/suite_report.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.h"

namespace rassl::tools {
namespace {

using ::testing::HasSubstr;

// A world's errors.csv: order-2 errors `top`, order-0 errors `direct`, the
// first `inside` order-2 estimates inside their ellipsoid, and one frame
// without an estimate at order 2.
WorldResult World(int64_t index, const std::string& placement, const std::string& motion,
                  const std::vector<double>& top, const std::vector<double>& direct,
                  size_t inside) {
  WorldResult w;
  w.world.index = index;
  w.world.name = "world-000" + std::to_string(index);
  w.world.placement = placement;
  w.world.motion = motion;
  w.ok = true;
  w.errors_csv = "order,frame,time,active,estimate,error,inside_95\n";
  for (size_t k = 0; k < direct.size(); ++k) {
    w.errors_csv += "0," + std::to_string(k) + ",0,1,1," + std::to_string(direct[k]) + ",0\n";
  }
  for (size_t k = 0; k < top.size(); ++k) {
    w.errors_csv += "2," + std::to_string(k) + ",0,1,1," + std::to_string(top[k]) + "," +
                    (k < inside ? "1" : "0") + "\n";
  }
  w.errors_csv += "2,99,0,0,0,,0\n";
  return w;
}

TEST(SuiteReport, CategoryRowsPoolTheirWorldsFrames) {
  std::vector<WorldResult> worlds = {
      World(0, "line_of_sight", "static", {0.25, 0.75}, {1.0, 1.0}, 1),
      World(1, "line_of_sight", "static", {0.25, 1.75}, {2.0, 4.0}, 2),
      World(2, "occluded", "moving", {3.0}, {3.0}, 0),
  };
  WorldResult failed;
  failed.world = {3, "world-0003", "occluded", "moving", "l", {}};
  failed.message = "broken";
  worlds.push_back(failed);

  const std::vector<CategoryRow> rows = SummarizeSuite(worlds);
  ASSERT_EQ(rows.size(), 3u);  // two categories, then all
  const CategoryRow& los = rows[0];
  EXPECT_EQ(los.placement, "line_of_sight");
  EXPECT_EQ(los.worlds, 2);
  EXPECT_EQ(los.failed, 0);
  EXPECT_EQ(los.order, 2);
  EXPECT_EQ(los.frames, 6);  // 4 estimates and 2 frames without
  EXPECT_EQ(los.error.count, 4);
  // Errors 0.25, 0.25, 0.75, 1.75: median 0.5, within 0.5 m 2/4, within 1 m 3/4.
  EXPECT_DOUBLE_EQ(los.error.median, 0.5);
  EXPECT_DOUBLE_EQ(los.error.within_0_5, 0.5);
  EXPECT_DOUBLE_EQ(los.error.within_1, 0.75);
  EXPECT_DOUBLE_EQ(los.ellipsoid_coverage, 0.75);
  // Mean 0.75 against direct-only's mean 2.0.
  ASSERT_TRUE(los.has_gain);
  EXPECT_DOUBLE_EQ(los.gain_over_direct, 1.0 - 0.75 / 2.0);

  const CategoryRow& occluded = rows[1];
  EXPECT_EQ(occluded.worlds, 2);
  EXPECT_EQ(occluded.failed, 1);
  EXPECT_DOUBLE_EQ(occluded.gain_over_direct, 0.0);

  const CategoryRow& all = rows[2];
  EXPECT_EQ(all.placement, "all");
  EXPECT_EQ(all.worlds, 4);
  EXPECT_EQ(all.failed, 1);
  EXPECT_EQ(all.error.count, 5);

  // The outputs name every row, and one CDF picture per row.
  EXPECT_THAT(CategoriesCsv(rows), HasSubstr("line_of_sight,static,2,0,2,6,4,"));
  EXPECT_THAT(FormatCategoryTable(rows), HasSubstr("occluded"));
  const auto pictures = CdfPictures(rows);
  EXPECT_EQ(pictures.size(), 3u);
  EXPECT_EQ(pictures.count("cdf_occluded_moving.svg"), 1u);
}

// A world's errors.csv with the truth_lead column: (error, lead) at order
// 2, an empty lead where the filter did not run.
WorldResult LeadWorld(int64_t index, const std::vector<std::pair<double, std::string>>& frames) {
  WorldResult w;
  w.world.index = index;
  w.world.name = "world-000" + std::to_string(index);
  w.world.placement = "around_corner";
  w.world.motion = "static";
  w.ok = true;
  w.errors_csv = "order,frame,time,active,estimate,error,inside_95,truth_lead\n";
  for (size_t k = 0; k < frames.size(); ++k) {
    w.errors_csv += "2," + std::to_string(k) + ",0,1,1," + std::to_string(frames[k].first) + ",0," +
                    frames[k].second + "\n";
  }
  return w;
}

TEST(SuiteReport, FarFramesCountThoseWhereTheSourceScoresHigher) {
  // Far (> 1 m) with a lead: 2.0 (+1.5), 3.0 (-2), 1.5 (+0.25); 4.0 has no
  // lead (carried: no filter ran), 0.5 is near. A world of the older,
  // 7-field files counts neither far frames nor carried ones (it cannot
  // tell them apart).
  const std::vector<WorldResult> worlds = {
      LeadWorld(0, {{0.5, "3"}, {2.0, "1.5"}, {3.0, "-2"}, {4.0, ""}}),
      LeadWorld(1, {{1.5, "0.25"}}),
      World(2, "around_corner", "static", {5.0}, {}, 0),
  };
  const std::vector<CategoryRow> rows = SummarizeSuite(worlds);
  ASSERT_EQ(rows.size(), 2u);  // the one category, then all
  EXPECT_EQ(rows[0].far_frames, 3);
  EXPECT_DOUBLE_EQ(rows[0].far_truth_higher, 2.0 / 3.0);
  EXPECT_EQ(rows[1].far_frames, 3);
  EXPECT_EQ(rows[0].far_carried, 1);
  EXPECT_EQ(rows[1].far_carried, 1);
  EXPECT_THAT(CategoriesCsv(rows), HasSubstr(",3,0.666667,1\n"));
  EXPECT_THAT(FormatCategoryTable(rows), HasSubstr("67%       1\n"));
  EXPECT_THAT(CategoriesJson(rows), HasSubstr("\"far_frames_carried\": 1"));
}

TEST(SuiteReport, ABadTruthLeadIsNamed) {
  for (const std::string lead : {"x", "nan", "1e999", "2,"}) {
    try {
      SummarizeSuite({LeadWorld(0, {{2.0, lead}})});
      ADD_FAILURE() << "accepted truth_lead " << lead;
    } catch (const Error& e) {
      EXPECT_THAT(std::string(e.what()), HasSubstr("world-0000.errors.csv")) << lead;
    }
  }
}

TEST(SuiteReport, AMalformedErrorsFileIsNamed) {
  WorldResult w = World(0, "line_of_sight", "static", {1.0}, {1.0}, 0);
  w.errors_csv += "2,3\n";
  try {
    SummarizeSuite({w});
    ADD_FAILURE() << "accepted a short line";
  } catch (const Error& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("world-0000.errors.csv"));
  }
}

}  // namespace
}  // namespace rassl::tools
