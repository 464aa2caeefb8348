#pragma once
// cycle.traffic "sampled", for every design that runs it: the design runs its own frame, unchanged,
// on n = round(fraction x N) of the frame's N photons, bounced for real, and whatever grows with the
// photon count is scaled by the weight w = N / n, so that the frame costs what N photons would:
// - the messages the design's facts name as payloads (photons, hits) go out at the size the full
//   count would give (Channel::scale_payloads); geometry and control messages go as they are;
// - every per-photon, per-node and per-byte rate of the devices is divided by w, and every
//   per-element software cost multiplied by it, so the modelled compute is that of N photons; kernel
//   launch latencies, BVH builds and per-message overheads stay as they are;
// - the frame's counts are the sample's times w (to_full_frame), after the conservation check, which
//   runs on the sample.
// What the sample misses: (round, slave) steps of fewer photons than one sampled photon stands for,
// so a few late rounds and sparse messages. At fraction 1 (w = 1) the run is the physical cycle.
#include "common/design_catalogue.hpp"
#include "common/frame_record.hpp"
#include "common/run_plan.hpp"
#include "rank/channel.hpp"

#include <cstdint>
#include <memory>

namespace gisim {

// The number of photons a frame of `photons` samples at `fraction` (at least 1).
std::int64_t sampled_photon_count(std::int64_t photons, double fraction);

class PhotonSample {
 public:
  // A cell of `photons` per frame under `plan`; for any traffic but "sampled", the whole frame.
  PhotonSample(const RunPlan& plan, std::int64_t photons);

  std::int64_t photons() const { return sample_; }  // bounced for real per frame
  double weight() const { return weight_; }         // frame photons each stands for
  bool sampled() const { return weight_ != 1.0; }
  // The plan the design runs under: device rates and per-element costs scaled by the weight.
  const RunPlan& plan() const { return scaled_ ? *scaled_ : plan_; }

  // Makes `channel` send the messages `facts` names as payloads at their full counts' size.
  void scale_payloads(Channel& channel, const DesignFacts& facts) const;
  // The master's record of a sampled frame, in counts of the full frame.
  void to_full_frame(FrameRecord& record) const;

 private:
  const RunPlan& plan_;              // the caller's, which outlives the sample
  std::unique_ptr<RunPlan> scaled_;  // sampled only: the plan with its rates scaled (unsampled ranks copy none)
  std::int64_t sample_;
  double weight_;
};

}  // namespace gisim
