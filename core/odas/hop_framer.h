// ODAS hops into rassl frames (rassl.observation/1): ODAS reports a few
// potential sources every hop (8 ms at its usual 128 samples and 16 kHz);
// rassl localizes once a frame (a quarter second in the shipped scenarios),
// from the distinct directions heard in that frame.
//
// Time. Hop k (ODAS's timeStamp, from 1) is the STFT window of samples
// [(k - 1) hop, (k - 1) hop + frame_size); it is placed at the window's
// centre, t_k = ((k - 1) hop + frame_size / 2) / sample_rate. rassl's frame
// f covers [f / frame_rate, (f + 1) / frame_rate), as the simulator's frames
// do, so a frame holds a non-integer number of hops and a hop belongs to the
// frame its centre falls in. Frames in which no hop has a source above the
// threshold are written too, with no signal (silence is information for the
// tracker).
//
// Signals. A source below `min_energy` (E for SSL, activity for SST) is
// dropped: ODAS prints every slot in every hop, silence included, and prints
// 3 decimals, so weak sources read 0.000, which rassl's energy (> 0) cannot
// be. Within a frame, sources within `merge_deg` of a stronger one are the
// same arrival heard in several hops: they merge into one signal (direction:
// the value-weighted mean; energy: the largest value). The `max_signals`
// strongest merged signals are kept. Directions are rotated from ODAS's
// array frame into rassl's (`array_R_odas`) and normalised. ODAS reports no
// frequency; every signal gets `frequency`.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "core/observation.h"
#include "core/odas/odas_reader.h"
#include "core/pose.h"

namespace rassl::odas {

struct HopFraming {
  double sample_rate = 16000.0;  // Hz, ODAS's general.samplerate.mu
  int hop_size = 128;            // samples, ODAS's general.size.hopSize
  int frame_size = 256;          // samples, ODAS's general.size.frameSize
  double frame_rate = 4.0;       // rassl frames per second
  double min_energy = 0.1;       // E or activity below this is no source
  double merge_deg = 10.0;       // sources closer than this in a frame merge
  int max_signals = 4;           // strongest merged signals kept per frame
  double frequency = 3150.0;     // Hz, written to every signal
  Eigen::Quaterniond array_R_odas = Eigen::Quaterniond::Identity();
};

// Checks (throws rassl::Error naming the option) the values above: rates and
// sizes > 0, frame_size >= hop_size, min_energy > 0, merge_deg in [0, 180],
// max_signals in [1, 1024], frequency > 0, all finite.
void CheckHopFraming(const HopFraming& framing);

class HopFramer {
 public:
  // `pose_at(time)` gives the array's pose at a frame's time.
  HopFramer(HopFraming framing, std::function<Pose(double)> pose_at);

  // Takes the next hop (time stamps increasing, as OdasReader checks) and
  // returns the frames it completed, in order: its frame's predecessors,
  // silent ones included. Throws rassl::Error naming the hop's line for a
  // source above the threshold whose direction is zero.
  std::vector<Observation> Add(const OdasHop& hop, const std::string& name);

  // At the end of the input: the frame still open, if any.
  std::vector<Observation> Finish();

  // The centre time of hop `time_stamp`, s.
  double HopTime(uint64_t time_stamp) const;

 private:
  struct Arrival {
    Eigen::Vector3d weighted_sum = Eigen::Vector3d::Zero();  // sum of value * unit direction
    Eigen::Vector3d direction = Eigen::Vector3d::Zero();     // unit, the running mean
    double value = 0.0;                                      // the largest
  };

  Observation Close(int64_t frame) const;
  void Merge(const Eigen::Vector3d& direction, double value);

  HopFraming framing_;
  std::function<Pose(double)> pose_at_;
  std::optional<int64_t> open_frame_;  // the frame whose hops are being gathered
  int64_t closed_ = 0;                 // frames returned so far
  std::vector<Arrival> arrivals_;      // of the open frame
};

}  // namespace rassl::odas
