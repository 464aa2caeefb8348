#pragma once
// What the designs whose slaves hand photons to each other share (peer_to_peer, replicated): one
// synchronous exchange of a round's messages between any ranks, sized beforehand by the byte counts
// (one alltoall, or routed in log2 steps; no probing, see channel.hpp); the tree every slave holds,
// kept once per process; the terminal counts every slave gathers at the master at a frame's end; and
// the distributed photon map brought to the master when it is asked for.
#include "common/frame_record.hpp"
#include "common/run_plan.hpp"
#include "rank/channel.hpp"
#include "rank/compute_meter.hpp"
#include "rank/leaf_bouncer.hpp"
#include "rank/rank_group.hpp"

#include "emission.hpp"

#include "kdtree.hpp"

#include "photon.hpp"
#include "wire_format.hpp"
#include "work_counters.hpp"

#include <cstdint>
#include <memory>
#include <vector>

namespace gisim::designs {

// The k-d tree's node and leaf arrays and bounds, master -> every slave, so each can route a photon
// to the next leaf's owner itself (a few KiB at a few leaves per slave).
void send_tree(Channel& channel, const Partition& tree, int machines, int tag);
void receive_tree(Channel& channel, Partition& tree, int tag);
// As receive_tree, the tree then kept once per process: ranks that receive the same tree share one
// copy (under SMPI every rank lives in one process, and at thousands of slaves N copies of an
// N-leaf tree would not fit). Each rank still receives all of it, and counts it as held.
std::shared_ptr<const Partition> receive_shared_tree(Channel& channel, int tag);

// One message of a round: `bytes` bytes at `offset` of the round's send buffer, to rank `peer`.
struct PeerMessage {
  int peer = 0;
  std::size_t offset = 0, bytes = 0;
};
// One received message: from rank `source`, at `offset` of the receive buffer.
struct ReceivedPart {
  int source = 0;
  std::size_t offset = 0, bytes = 0;
};

// One count of a round: `source` sends `destination` `bytes` bytes.
struct RoutedCount {
  std::uint32_t source = 0, destination = 0;
  std::uint64_t bytes = 0;
};

// The bytes each rank sends this one this round, by source (no zeros), from one MPI_Alltoall of
// byte counts (N+1 entries a rank). Collective over the group.
std::vector<RoutedCount> counts_by_alltoall(RankGroup& group, const std::vector<PeerMessage>& messages);

struct RoutedRound {
  std::vector<RoutedCount> incoming;  // as counts_by_alltoall's
  bool in_flight = false;             // whether any rank sends a photon this round
};

// The counts of this rank's `messages` delivered to their destinations without a dense array: in
// ceil(log2 P) steps over the P ranks, at step 2^k each rank hands rank + 2^k (mod P) the counts
// whose remaining distance (destination - holder, mod P) has bit k set, and takes those of
// rank - 2^k (Bruck's all-to-all, carrying only the counts there are). The same steps OR every
// rank's `sending` (a dissemination: after them each rank has heard from every other), so the round
// needs no allreduce to know whether the frame is over. Collective over the group.
RoutedRound route_counts(RankGroup& group, const std::vector<PeerMessage>& messages, bool sending, int tag);

// Sends `messages` out of `send` and receives what every rank sends this one (`incoming`, by source)
// into `receive` (grown as needed), in rank order whatever order they arrive in. Collective over the
// group.
std::vector<ReceivedPart> exchange_round(RankGroup& group, const std::vector<std::uint8_t>& send,
                                         const std::vector<PeerMessage>& messages,
                                         const std::vector<RoutedCount>& incoming, std::vector<std::uint8_t>& receive,
                                         int tag);

// What one slave's photons became in a frame, gathered at the master at the frame's end.
struct SlaveCounts {
  std::uint64_t escaped = 0, absorbed = 0, cut_at_limit = 0, numerical = 0, hits = 0, left = 0, handed = 0;
  // Adds what one bounced batch became; its stored hits are appended to `hits_kept`.
  void take(const BounceBatch& batch, std::vector<Hit>& hits_kept) {
    hits_kept.insert(hits_kept.end(), batch.hits.begin(), batch.hits.begin() + std::ptrdiff_t(batch.stored));
    absorbed += batch.report.absorbed;
    cut_at_limit += batch.report.cut_at_limit;
    numerical += batch.report.numerical;
    hits += batch.stored;
    left += batch.left.size();
  }
};

// The master's photons of frame `frame` (the kernels' dispatcher on `backend`) into `photons`;
// returns the modelled seconds of the emission.
double emit_frame(const RunPlan& plan, kernels::Backend backend, const LightTable& lights, int frame,
                  std::int64_t count, kernels::PhotonStreams& streams, std::vector<Photon>& photons,
                  WorkCounters& counters);

// The leaf a photon's ray enters: the first along it for a fresh photon, else the next one after
// its t_min; kNoLeaf when it leaves the scene. The ray is the one the receiver unpacks from `format`
// (leaf_entered_on_arrival); a photon that stays on this rank keeps its own ray (Float).
inline LeafEntry entered_leaf(const Partition& tree, const Photon& p, bool fresh, WireFormat format,
                              WorkCounters& counters) {
  return leaf_entered_on_arrival(tree.view(), p, fresh, format, &counters);
}

// Gathers every rank's counts at the master and adds them to its record's budget, per-slave
// photons that left a leaf and photons handed between slaves. Collective over the group.
void gather_slave_counts(RankGroup& group, int machines, const SlaveCounts& mine, FrameRecord& record);

// Every slave's `hits` to the master, slave by slave, sized by what each stored; the master's
// `map` gets them in slave order (its unpacking charged at `element_s` per hit), from the slaves
// taking part. Collective over the group; `tag` as the group codes it.
void gather_hits(RankGroup& group, int machines, const std::vector<Hit>& hits, WireFormat format, double element_s,
                 ComputeMeter& meter, WorkCounters& counters, std::vector<std::uint8_t>& send,
                 std::vector<std::uint8_t>& receive, std::vector<Hit>& map, int tag);

}  // namespace gisim::designs
