#pragma once
// The measurement behind cycle.traffic "sampled": a fraction of a frame's photons bounced for real on
// the master, against every slave's share, in the rounds the blocking master cycle would run them
// (sim/rank/designs/master_design.hpp), giving per round and per slave the photons handed in, handed back and
// the hits stored, and the work they cost. sampled_blocking_master.cpp then moves the traffic of the full
// counts through the frame cycle.
//
// Which photons: n = round(fraction x N) of the frame's N, ids floor(i N / n), spread evenly over
// every light's range of ids. Each stands for floor((i+1) N / n) - floor(i N / n) photons of the
// frame (its weight; the weights sum to N), so every count below is a count of the full frame and
// the frame still accounts for every photon (design principle 6). At fraction 1 every weight is 1
// and the counts and modelled seconds are the physical cycle's, exactly.
#include "common/frame_record.hpp"
#include "common/run_plan.hpp"
#include "rank/leaf_bouncer.hpp"
#include "rank/partition_handout.hpp"

#include "work_counters.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace gisim {

// One slave in one round, in photons of the full frame.
struct SampledStep {
  std::uint64_t photons_in = 0;      // master -> slave
  std::uint64_t photons_out = 0;     // slave -> master: those that left its leaf
  std::uint64_t hits = 0;            // slave -> master: hits stored
  std::uint64_t escaped_rebin = 0;   // of photons_out, those the master's re-binning found leaving the scene
  std::uint64_t rebin_kd_nodes = 0;  // k-d nodes the master visits re-binning photons_out
  double slave_compute_s = 0;        // the slave's modelled time for the batch (transfers, bounce, packing)
};

struct SampledFrame {
  std::uint64_t sampled_photons = 0;             // bounced for real
  std::uint64_t emit_kd_nodes = 0;               // k-d nodes the master visits binning the emitted photons
  PhotonBudget budget;                           // of the full frame
  std::vector<std::vector<SampledStep>> rounds;  // rounds[r][slave - 1]
  std::string failure;                           // why the sample lost photons ("" when it did not)
};

// The number of photons a frame of `photons` samples at `fraction` (at least 1).
std::uint64_t sampled_photon_count(std::int64_t photons, double fraction);

class SampledTrafficModel {
 public:
  // Takes the partitioned scene for `photons` photons per frame and builds every slave's share and
  // its leaf bouncer on this rank.
  SampledTrafficModel(const RunPlan& plan, PartitionedScene whole, std::size_t slaves, std::int64_t photons);

  // Bounces frame `frame`'s sample and returns its counts, scaled to the full frame.
  SampledFrame measure(int frame);

  // A slave's modelled BVH build per frame, seconds (as the physical cycle charges it).
  double slave_build_s(std::size_t slave) const { return build_s_.at(slave - 1); }
  std::size_t memory_bytes() const;

 private:
  const RunPlan& plan_;
  PartitionedScene whole_;
  std::int64_t photons_;
  std::uint64_t sample_;
  std::vector<std::unique_ptr<LeafBouncer>> bouncers_;  // [slave - 1]
  std::vector<double> build_s_;
  WorkCounters counters_;
  std::vector<std::uint8_t> wire_;
};

}  // namespace gisim
