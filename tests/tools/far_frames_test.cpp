// The far frames' diagnosis in the scores (tools/evaluate/evaluation.h:
// ScoreRow::far_frames, far_truth_higher, far_carried): which frames count
// and how the share is taken, on hand-made frame records.
#include <gtest/gtest.h>

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "sim/scenario/scenario.h"
#include "tools/evaluate/evaluation.h"

namespace rassl::tools {
namespace {

FrameRecord Record(int64_t frame, std::optional<double> error, std::optional<double> truth_lead) {
  FrameRecord r;
  r.scenario = "room";
  r.order = 2;
  r.frame = frame;
  r.time = 0.25 * static_cast<double>(frame);
  r.active = true;
  r.estimate.latency_ms = 1.0;
  if (error) {
    r.estimate.position = Eigen::Vector3d(*error, 0.0, 0.0);
    r.error = *error;
  }
  r.truth_lead = truth_lead;
  return r;
}

TEST(FarFrames, OnlyFramesOffByMoreThanAMetreWithADiagnosisCount) {
  const std::vector<FrameRecord> frames = {
      Record(0, 0.4, std::nullopt),  // near: not far
      Record(1, 2.0, 1.5),           // far, the source's side scores higher
      Record(2, 3.0, -2.0),          // far, the estimate's side scores higher
      Record(3, 4.0, std::nullopt),  // far, but no filter ran this frame
      Record(4, std::nullopt, 0.5),  // no estimate
      Record(5, kFarError, 9.0),     // exactly at the bound: not far
      Record(6, 1.5, 0.0),           // a tie is not a miss
  };
  sim::Scenario scenario;
  const std::vector<ScoreRow> rows = ScoreFrames(frames, {{"room", &scenario}});
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].far_frames, 3);
  EXPECT_DOUBLE_EQ(rows[0].far_truth_higher, 1.0 / 3.0);
  // Frame 3, far with no filter run, is carried: only it.
  EXPECT_EQ(rows[0].far_carried, 1);
}

TEST(FarFrames, NoFarFrameGivesNoShare) {
  sim::Scenario scenario;
  const std::vector<ScoreRow> rows = ScoreFrames(
      {Record(0, 0.2, std::nullopt), Record(1, 0.3, std::nullopt)}, {{"room", &scenario}});
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].far_frames, 0);
  EXPECT_DOUBLE_EQ(rows[0].far_truth_higher, 0.0);
  EXPECT_EQ(rows[0].far_carried, 0);
}

}  // namespace
}  // namespace rassl::tools
