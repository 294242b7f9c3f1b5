#include "tools/pose_coverage.h"

#include <fmt/format.h>

#include <cstdio>

#include "core/check.h"

namespace rassl::tools {

PoseCoverage::PoseCoverage(const PoseTrack& track, double frame_rate)
    : first_(track.poses().front().time),
      last_(track.poses().back().time),
      slack_(0.5 / frame_rate) {
  RASSL_CHECK_MSG(frame_rate > 0.0, "frame rate " << frame_rate);
}

void PoseCoverage::Count(double time) {
  ++frames_;
  before_ += time < first_ - slack_;
  after_ += time > last_ + slack_;
}

void PoseCoverage::Note(const std::string& command, const std::string& name) const {
  if (before_ + after_ == 0) return;
  fmt::print(stderr,
             "{}: note: {} has poses from {:g} to {:g} s; {} of the {} frames lie outside that "
             "({} before, {} after) and take the nearest pose\n",
             command, name, first_, last_, before_ + after_, frames_, before_, after_);
}

}  // namespace rassl::tools
