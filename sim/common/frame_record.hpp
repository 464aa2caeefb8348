#pragma once
// One frame's measurements, as the master records them. Times carry their clock in the name:
// every *_s field is seconds on the record's `clock`: simulated (SMPI) or measured wall (MPICH).
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace gisim {

// Where one rank's frame time went, on the record's clock.
struct RankTime {
  double compute_s = 0;  // modelled (SMPI) or measured (MPICH) work
  double send_s = 0;     // inside MPI send calls (and waits for sends)
  double receive_s = 0;  // inside MPI receive calls (and waits for receives)
  double idle_s = 0;     // the rest of the frame: barrier and waiting between calls
};

// The photon budget of a physical frame: every emitted photon ends in exactly one terminal state.
struct PhotonBudget {
  std::uint64_t emitted = 0;
  std::uint64_t escaped = 0;       // left the scene (no leaf along its ray), decided by the master
  std::uint64_t absorbed = 0;      // ended by Russian roulette on a diffuse surface (or zero power)
  std::uint64_t cut_at_limit = 0;  // survived its bounce-limit-th interaction
  std::uint64_t numerical = 0;     // ended for a non-finite value (counted, never propagated)
  std::uint64_t hits_stored = 0;   // photon-map entries (a photon may store several)
  std::uint64_t terminated() const { return escaped + absorbed + cut_at_limit + numerical; }
};

struct FrameRecord {
  int cell = 0;
  int frame = 0;
  int machines = 0;
  std::int64_t photons = 0;
  std::string clock;     // "simulated" (SMPI) or "wall" (MPICH run for real)
  double frame_s = 0.0;  // frame time on `clock`, seconds: barrier to barrier at the master
  double wall_s = 0.0;   // wall-clock seconds this frame took to simulate (or run)
  int rounds = 0;        // send/receive rounds until no photon was left
  std::uint64_t master_messages_sent = 0;
  std::uint64_t master_messages_received = 0;
  std::uint64_t master_bytes_sent = 0;
  std::uint64_t master_bytes_received = 0;
  std::uint64_t photons_sent = 0;      // photon elements master -> slaves
  std::uint64_t photons_returned = 0;  // bounced photon elements slaves -> master
  std::uint64_t hits_returned = 0;     // photon-map hits slaves -> master

  // Physical traffic only (empty or zero otherwise):
  PhotonBudget budget;
  std::vector<std::uint64_t> photons_left_partition;  // per slave: photons that left its leaf
  std::uint64_t photons_handed_between_slaves = 0;    // peer_to_peer: slave -> slave photon elements
  std::uint64_t partition_bytes_moved = 0;            // replicated: scene shares re-sent when leaves change hands
  std::uint64_t photons_resent = 0;                   // replicated: photons re-sent to a stopped slave's replicas
  // replicated on MPICH: runs of this frame, and of the frame cycle's calls since the last frame,
  // abandoned for a rank not answering
  std::uint64_t attempts_abandoned = 0;
  std::uint64_t slaves_dropped = 0;  // ... and the slaves dropped for it (reply_deadline_s)
  // Traffic "sampled": the photons bounced for real; the counts above are theirs scaled to the frame's
  // `photons` (rank/traffic/photon_sample.hpp), so they add up only to within rounding.
  std::uint64_t sampled_photons = 0;
  std::uint64_t spheres_reallocated = 0;         // moving objects: spheres added to or removed from a slave
  std::uint64_t reallocation_bytes = 0;          // moving objects: bytes of those reallocation messages
  std::vector<std::uint64_t> link_bytes;         // per slave: bytes between the master and it
  std::vector<std::uint64_t> rank_memory_bytes;  // per rank: geometry, BVH and buffers held
  std::vector<std::uint64_t> rank_bytes_sent;    // per rank: point-to-point bytes it sent in the frame
  std::vector<RankTime> rank_times;              // per rank, master first

  std::uint64_t elements_moved() const { return photons_sent + photons_returned + hits_returned; }
};

// Why `budget` does not account for every emitted photon ("" when it does): the conservation check
// every physical design's frame passes (design principle 6).
std::string photon_budget_failure(const PhotonBudget& budget);

// `with_wall` adds wall_s, which differs run to run; result files that must be reproducible leave it out.
nlohmann::json to_json(const FrameRecord& r, bool with_wall = true);
FrameRecord frame_record_from_json(const nlohmann::json& j);

// Where the frame-cycle program appends each cell's records as the cell completes (beside the
// whole run's FRAMES_OUT, written at the end): what an interrupted run keeps.
inline std::string completed_cells_path(const std::string& frames_path) { return frames_path + ".cells"; }

}  // namespace gisim
