// The whole chain from audio in the classroom (issue 5): rendered microphone
// signals -> rassl's direction finder -> the localizer, against the
// direction-level `paper` front-end model on the same scenario, seeds and
// map. The audio chain's mean error must stay within 1.5x of the model's;
// behind the classroom's obstacle, and with a talker instead of claps, it
// must meet issue 10's targets.
#include <gtest/gtest.h>

#include <iostream>
#include <string>

#include "tools/evaluate/evaluation.h"

namespace rassl {
namespace {

// The issue's bound: the audio chain may be this much worse than the model.
constexpr double kAllowedRatio = 1.5;

const tools::ScoreRow& Row(const tools::EvaluationResult& result, const std::string& label,
                           int order) {
  for (const auto& row : result.rows) {
    if (row.scenario == label && row.window == "all" && row.order == order) return row;
  }
  ADD_FAILURE() << "no row " << label << " order " << order;
  return result.rows.front();
}

TEST(AudioChain, ClassroomWithinOneAndAHalfTimesThePaperModel) {
  tools::EvaluationOptions options;
  options.scenarios = {std::string(RASSL_SOURCE_DIR) + "/scenes/classroom/stationary.toml"};
  options.seeds = 2;
  options.orders = {0, 4};
  options.directions = true;
  options.audio = true;
  const tools::EvaluationResult result = tools::RunEvaluation(options, nullptr);

  const auto& model = Row(result, "stationary", 4);
  const auto& audio = Row(result, "stationary.audio", 4);
  const auto& model_direct = Row(result, "stationary", 0);
  const auto& audio_direct = Row(result, "stationary.audio", 0);
  std::cout << "order 4: model " << model.error.mean << " m (median " << model.error.median
            << "), audio " << audio.error.mean << " m (median " << audio.error.median
            << "); direct only: model " << model_direct.error.mean << " m, audio "
            << audio_direct.error.mean << " m\n";
  for (const auto& d : result.direction_rows) {
    std::cout << d.scenario << ": " << d.directions << " directions, " << d.error_mean_deg
              << " deg to the nearest path, direct found in " << d.direct_found << "\n";
  }
  RecordProperty("model_error_mean", std::to_string(model.error.mean));
  RecordProperty("audio_error_mean", std::to_string(audio.error.mean));
  ASSERT_GT(model.error.count, 0);
  ASSERT_GT(audio.error.count, 0);
  EXPECT_LE(audio.error.mean, kAllowedRatio * model.error.mean);
}

// A shipped classroom scene through audio (2 seeds, order 4), its mean error
// held to `target`.
void ExpectAudioMeanWithin(const std::string& scene, double target) {
  tools::EvaluationOptions options;
  options.scenarios = {std::string(RASSL_SOURCE_DIR) + "/scenes/classroom/" + scene + ".toml"};
  options.seeds = 2;
  options.orders = {4};
  options.directions = false;
  options.audio = true;
  const tools::EvaluationResult result = tools::RunEvaluation(options, nullptr);
  const auto& audio = Row(result, scene + ".audio", 4);
  std::cout << scene << " through audio, order 4: " << audio.error.mean << " m (median "
            << audio.error.median << ")\n";
  ::testing::Test::RecordProperty("audio_error_mean", std::to_string(audio.error.mean));
  ASSERT_GT(audio.error.count, 0);
  EXPECT_LE(audio.error.mean, target);
}

TEST(AudioChain, HiddenBehindTheObstacleWithinTheIssuesTarget) {
  // Issue 10's target for the hidden benchmark through audio: 0.7 m mean.
  // The phantom of its mirrored wall reflections took it to 3.04 m (3
  // seeds) until the planar support rule (core/doa/phantom_rejection.h);
  // with it 0.32 m (seeds 104-106), 0.34 m on seeds 154-156.
  ExpectAudioMeanWithin("hidden", 0.7);
}

TEST(AudioChain, ContinuousSpeechWithinTheIssuesTarget) {
  // Issue 10's target for the stationary classroom with a talker: 0.5 m
  // mean. Searched in hops from the strongest onset it was 1.03 m (3 seeds,
  // 0.997 m on 8); with the continuous mode (core/doa/continuous_directions.h)
  // 0.297 m on 3 seeds, 0.324 m on 8, 0.336 m on these 2; with its frames
  // weighted by their onsets (core/doa/continuous_directions.cpp) 0.252 m
  // on these 2.
  ExpectAudioMeanWithin("speech", 0.5);
}

}  // namespace
}  // namespace rassl
