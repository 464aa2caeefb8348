#pragma once
// The run plan: what the gisim front end hands to the MPI frame-cycle program (one JSON file).
// It holds only resolved values: cells to run, cycle parameters and the host cost model.
#include "common/token_bucket.hpp"
#include "common/train_gaps.hpp"
#include "device_model.hpp"
#include "wire_format.hpp"

#include <cstdint>
#include <initializer_list>
#include <string>
#include <vector>

namespace gisim {

// cycle.sample_fraction's range is [kMinSampleFraction, 1].
constexpr double kMinSampleFraction = 1e-4;

struct CycleParameters {
  // "worst_case" (the paper's section 5.1), "physical" (real photons) or "sampled" (a fraction of
  // them bounced for real, the full counts' traffic moved: sim/rank/traffic/photon_sample.hpp)
  std::string traffic = "worst_case";
  // The design (sim/rank/designs/): "master" (the paper's), "image_space", "peer_to_peer", "replicated".
  std::string distribution = "master";
  std::string variant =
      "blocking";  // "blocking" (as the paper implemented, section 4.2) or "async" (its design, 3.2.2)
  int bounce_limit = 3;
  int frames = 10;
  int photon_bytes = 36;         // one photon on the wire: origin, direction, power as 3 floats each
  int hit_bytes = 36;            // one photon-map hit: position, incoming direction, power as 3 floats each
  double sample_fraction = 0.1;  // traffic "sampled": the share of each frame's photons bounced for real
};

// The traffic models that emit and bounce real photons on a scene (all but the worst case).
inline bool traffic_uses_scene(const std::string& traffic) { return traffic != "worst_case"; }

// Software costs on the reference core (seconds), charged by the cycle as simulated compute.
struct HostCosts {
  double master_message_s = 0.0;  // per message the master sends or receives (MPI + TCP stack)
  double slave_message_s = 0.0;   // per message a slave sends or receives
  double master_element_s = 0.0;  // per photon or hit packed or unpacked by the master
  double slave_element_s = 0.0;   // per photon or hit packed or unpacked by a slave
  // > 0: a rank blocked in MPI on an oversubscribed host busy-polls in CPU slices of this length
  // (platform "oversubscription" block; sim/rank/host_sharing.hpp).
  double poll_slice_s = 0.0;
  // > 0 instead: such a rank computes and polls only in its own ticks of its host's cores
  // (TickSchedule, sim/rank/host_sharing.hpp).
  double scheduler_tick_s = 0.0;
  // Non-empty: a message that follows another on a busy link is paced by these measured gaps
  // (platform "message_trains" block; sim/rank/train_pacing.hpp).
  TrainGaps train_gaps;
  // Non-empty: every host's link has this token-bucket shaper, both ways (platform "token_bucket"
  // block; sim/rank/shaped_links.hpp).
  TokenBucket token_bucket;
};

// The replicated design's keys (cycle.replication, sim/rank/designs/replicated.cpp). Slaves are 1-based.
struct ReplicationParameters {
  int replicas = 2;              // slaves holding each partition; the slave count must be a multiple
  int leaves_per_partition = 4;  // k-d leaves per partition: the grain the load balancing moves
  int rebalance_every = 2;       // frames between re-choosing partition boundaries; 0: never
  int slow_slave = 0;            // straggler: this slave's compute takes `slowdown` times as long ...
  int slow_from_frame = 0;       // ... from this frame on
  double slowdown = 1.0;
  int stop_slave = 0;  // fault: this slave stops at frame `stop_at_frame` (0: none)
  int stop_at_frame = 0;
  // > 0, on the MPICH back end: wall seconds the master waits for any reply before a slave that
  // does not answer is dropped and its replicas run the frame again (rank/straggler_group.hpp).
  double reply_deadline_s = 0.0;
};

// What the physical traffic mode needs beyond the cycle: the scene, the wire format, the devices.
struct PhysicalParameters {
  std::string scene_file;             // absolute path; loaded by the master only
  std::string wire_format = "float";  // "float" (lossless) or "compact" (Jensen-style)
  std::uint32_t seed = 1;
  kernels::DeviceModel master_device;  // emission and binning
  kernels::DeviceModel slave_device;   // LBVH build and bounce (and emission in image_space)
  // Where each role's kernels run (kernels/dispatch.hpp): "cpu" (the CPU twins), "cuda", "auto".
  // Only the wall clock and the back end differ; the photon map and the modelled times do not.
  std::string master_kernels = "auto";
  std::string slave_kernels = "auto";
  double memory_limit_bytes = 0;         // per rank; 0: no limit
  std::string memory_limit_source;       // "file: key" named when the limit is exceeded
  std::string photon_map_directory;      // non-empty: the master writes each cell's last photon map here
  bool gather_map = false;               // peer_to_peer: gather the distributed map at the master every frame
  std::string peer_counts = "alltoall";  // peer_to_peer: a round's byte counts by "alltoall" or "routed"
  ReplicationParameters replication;     // distribution "replicated" only
  int hierarchy_groups = 0;              // distribution "hierarchical": groups of slaves; 0: round(sqrt(slaves))
  int test_drop_every = 0;               // test hook: slaves silently lose every k-th returned photon
};

struct Cell {
  int machines = 1;  // slave machines (ranks 1..machines); rank 0 is the master
  std::int64_t photons = 1000;
};

// `gisim run --trace`: the cell whose first frames every rank records, and where each writes its
// fragment (trace_fragment.hpp). No cell: nothing is recorded.
struct TracePlan {
  int cell = -1;  // an index into the plan's cells; -1: none
  int frames = 0;
  std::string directory;  // absolute: the cycle program runs inside the work folder
  bool traces(int cell_index, int frame) const { return cell_index == cell && frame < frames; }
};

struct RunPlan {
  CycleParameters cycle;
  HostCosts costs;
  PhysicalParameters physical;  // used when traffic_uses_scene(cycle.traffic)
  std::vector<Cell> cells;
  TracePlan trace;
  int max_machines() const;
};

// The plan's wire format for photons and hits (physical traffic).
inline WireFormat wire_format_of(const RunPlan& plan) {
  return plan.physical.wire_format == "compact" ? WireFormat::Compact : WireFormat::Float;
}

void write_run_plan(const RunPlan& plan, const std::string& path);
RunPlan read_run_plan(const std::string& path);

}  // namespace gisim
