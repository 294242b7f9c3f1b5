// ODAS hops into rassl frames (see core/odas/hop_framer.h).
#include "core/odas/hop_framer.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "core/error.h"
#include "core/formats/observation_io.h"

namespace rassl::odas {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A hop that jumps further ahead than this would make the framer write that
// many silent frames (ODAS's time stamps are consecutive; a jump is a cut
// stream or a corrupt one): refused. 10^6 frames is 69 hours at 4 Hz.
constexpr int64_t kMaxFrameJump = 1000000;

// Beyond this, a hop's time has no exact frame index (and no real stream
// runs 31,700 years): the observations' own cap on time.
constexpr double kMaxHopTime = 1e12;  // s

}  // namespace

void CheckHopFraming(const HopFraming& f) {
  RequireOption(std::isfinite(f.sample_rate) && f.sample_rate > 0.0, "sample-rate", "must be > 0");
  RequireOption(f.hop_size > 0, "hop", "must be > 0 samples");
  RequireOption(f.frame_size >= f.hop_size, "frame-size", "must be >= the hop size");
  RequireOption(std::isfinite(f.frame_rate) && f.frame_rate > 0.0 && f.frame_rate <= f.sample_rate,
                "frame-rate", "must be > 0 and at most the sample rate");
  RequireOption(std::isfinite(f.min_energy) && f.min_energy > 0.0, "min-energy",
                "must be > 0 (rassl's energies are > 0)");
  RequireOption(std::isfinite(f.merge_deg) && f.merge_deg >= 0.0 && f.merge_deg <= 180.0,
                "merge-deg", "must be in [0, 180] degrees");
  RequireOption(f.max_signals >= 1 && f.max_signals <= 1024, "max-signals", "must be in [1, 1024]");
  RequireOption(std::isfinite(f.frequency) && f.frequency > 0.0, "frequency", "must be > 0 Hz");
  RequireOption(f.array_R_odas.coeffs().allFinite() && std::abs(f.array_R_odas.norm() - 1.0) < 1e-6,
                "rotation", "must be a unit quaternion");
}

HopFramer::HopFramer(HopFraming framing, std::function<Pose(double)> pose_at)
    : framing_(std::move(framing)), pose_at_(std::move(pose_at)) {
  CheckHopFraming(framing_);
}

double HopFramer::HopTime(uint64_t time_stamp) const {
  const double start = static_cast<double>(time_stamp - 1) * framing_.hop_size;
  return (start + 0.5 * framing_.frame_size) / framing_.sample_rate;
}

std::vector<Observation> HopFramer::Add(const OdasHop& hop, const std::string& name) {
  const double time = HopTime(hop.time_stamp);
  if (!(time <= kMaxHopTime)) {
    throw Error(name, hop.line,
                fmt::format("timeStamp {} is {} s into the stream, beyond the {} s an observation "
                            "may have",
                            hop.time_stamp, time, kMaxHopTime));
  }
  const auto frame = static_cast<int64_t>(std::floor(time * framing_.frame_rate));
  std::vector<Observation> done;
  if (open_frame_ && frame != *open_frame_) {
    if (frame - *open_frame_ > kMaxFrameJump) {
      throw Error(name, hop.line,
                  fmt::format("timeStamp {} jumps {} frames ahead; at most {} silent frames are "
                              "filled in (is the stream cut?)",
                              hop.time_stamp, frame - *open_frame_, kMaxFrameJump));
    }
    // Each jump is bounded, but jumps add up: four hops gave 2.8 million
    // frames (400 MB) that no reader takes (a hostile sweep). The output may
    // have the frames an observations file may have.
    const int64_t frames = closed_ + (frame - *open_frame_) + 1;  // with the new open one
    if (frames > kMaxObservationFrames) {
      throw Error(name, hop.line,
                  fmt::format("timeStamp {} makes frame {}, more than the {} frames an "
                              "observations file may have (is the stream cut?)",
                              hop.time_stamp, frames, kMaxObservationFrames));
    }
    done.push_back(Close(*open_frame_));
    for (int64_t silent = *open_frame_ + 1; silent < frame; ++silent) {
      done.push_back(Close(silent));
    }
    closed_ += frame - *open_frame_;
    arrivals_.clear();
  }
  open_frame_ = frame;

  for (size_t i = 0; i < hop.sources.size(); ++i) {
    const OdasSource& source = hop.sources[i];
    if (source.value < framing_.min_energy) continue;
    // stableNorm: a finite but huge or tiny component (4e206, 1e-320) must
    // not overflow or underflow the norm into a zero direction (found by
    // fuzzing: the writer's check then aborted).
    const double norm = source.direction.stableNorm();
    if (!(norm > 0.0) || !std::isfinite(norm)) {
      throw Error(
          name, hop.line,
          fmt::format("src[{}] has a value of {} but no direction (0, 0, 0)", i, source.value));
    }
    Merge(framing_.array_R_odas * (source.direction / norm), source.value);
  }
  return done;
}

std::vector<Observation> HopFramer::Finish() {
  std::vector<Observation> done;
  if (open_frame_) done.push_back(Close(*open_frame_));
  open_frame_.reset();
  arrivals_.clear();
  return done;
}

void HopFramer::Merge(const Eigen::Vector3d& direction, double value) {
  const double cos_merge = std::cos(framing_.merge_deg * kPi / 180.0);
  Arrival* nearest = nullptr;
  double best = -2.0;
  for (Arrival& arrival : arrivals_) {
    const double c = arrival.direction.dot(direction);
    if (c >= cos_merge && c > best) {
      best = c;
      nearest = &arrival;
    }
  }
  if (nearest == nullptr) {
    arrivals_.push_back({value * direction, direction, value});
    return;
  }
  nearest->weighted_sum += value * direction;
  // Two opposite directions of equal weight cannot average; keep the old one.
  if (nearest->weighted_sum.norm() > 0.0) nearest->direction = nearest->weighted_sum.normalized();
  nearest->value = std::max(nearest->value, value);
}

Observation HopFramer::Close(int64_t frame) const {
  Observation o;
  o.frame = frame;
  o.time = static_cast<double>(frame) / framing_.frame_rate;
  o.world_T_array = pose_at_(o.time);
  // Only the open frame has arrivals; the silent frames after it have none.
  if (open_frame_ && frame == *open_frame_) {
    std::vector<Arrival> kept = arrivals_;
    std::stable_sort(kept.begin(), kept.end(),
                     [](const Arrival& a, const Arrival& b) { return a.value > b.value; });
    if (kept.size() > static_cast<size_t>(framing_.max_signals)) kept.resize(framing_.max_signals);
    for (const Arrival& a : kept) o.signals.push_back({a.direction, a.value, framing_.frequency});
  }
  return o;
}

}  // namespace rassl::odas
