// peer_to_peer: the master emits and bins once; slaves hand photons that leave their leaf straight
// to the slave that owns the next leaf along the ray (every slave holds the k-d tree: with one leaf
// per slave its top levels are the whole tree, a few KiB); hits stay on the slave whose partition
// they fall in (a distributed photon map), gathered at the master only when the scenario asks
// (cycle.gather_map) or a photon map is written, which then adds its bytes to the frame.
//
// Who sends a photon where: master -> slave of the photon's first leaf, once; slave -> slave of the
// next leaf, every round; nobody sends photons to the master.
// When a frame ends (distributed termination): rounds are synchronous; at the start of each round
// every rank contributes the photons it is about to send to one MPI_Allreduce (sum, 8 bytes); zero
// means no photon is in flight anywhere, and every rank leaves the loop in the same round. A round
// that continues then tells each rank what it will receive with one MPI_Alltoall of byte counts (8
// bytes per rank pair), so receives are sized by what comes (no probing, see channel.hpp). With
// cycle.peer_counts "routed" both go in one exchange instead: only the counts there are, routed to
// their receivers in ceil(log2(N+1)) steps that also tell every rank whether any is sending
// (route_counts). Cost per round besides the photons: an allreduce and an alltoall, or the routed
// steps (one or two messages each); at the end one gather of each slave's counts (and, when asked,
// of its hits). Chosen over a token ring because its latency is O(log N) per round, not O(N) hops,
// and its state is per round. What each rank holds: the master the scene, the tree and the frame's
// emitted photons; a slave its share, its BVH, the tree (kept once per process under SMPI), its
// round buffers and its part of the map. The alltoall's count arrays are N+1 entries per rank (for
// the round's length only); routed, a rank holds only the counts passing through it.
#include "common/design_catalogue.hpp"

namespace {
// Offsets in the design's block of MPI tags (common/design_catalogue.hpp).
enum PeerTag : int {
  kTagTree,     // master -> slave, once: the k-d tree's node and leaf arrays
  kTagPhotons,  // any rank -> slave: photons entering its leaf
  kTagHits,     // slave -> master, only when the map is gathered
  kTagCounts,   // any rank -> any rank: a round's routed byte counts (cycle.peer_counts "routed")
  kPeerTags,
};
}  // namespace

namespace gisim::design_facts {
DesignFacts peer_to_peer() {
  DesignFacts f;
  f.design = "peer_to_peer";
  f.traffic = {"physical", "sampled"};
  f.distribution = "peer_to_peer";
  f.source = "rank/designs/peer_to_peer.cpp";
  f.sends =
      "master -> the first leaf's slave once, then slave -> the slave of the next leaf; hits stay where they "
      "fall (gathered only for a photon map or `gather_map`)";
  f.frame_ends =
      "one 8-byte `MPI_Allreduce` per round (photons about to be sent; 0 ends the frame) and one "
      "`MPI_Alltoall` of counts per round to size the receives; with `peer_counts` \"routed\" instead one "
      "exchange of ceil(log2(N+1)) steps per round, one or two messages each, carrying only the counts there "
      "are and whether any rank is sending";
  f.holds = "its share and the k-d tree";
  f.own_keys = {"gather_map", "peer_counts"};
  f.tags = kPeerTags;
  f.payload_tags = {kTagPhotons, kTagHits};
  return f;
}
}  // namespace gisim::design_facts

#ifndef GISIM_DESIGN_FACTS_ONLY

#include "rank/design.hpp"

#include "rank/designs/peer_exchange.hpp"
#include "rank/leaf_bouncer.hpp"
#include "rank/moving_spheres.hpp"
#include "rank/partition_handout.hpp"

#include "kd_walk.hpp"
#include "wire_format.hpp"

#include <map>
#include <stdexcept>
#include <string>

namespace gisim::designs {

namespace {

const TagBlock mpi_tag{design_facts::peer_to_peer()};

class PeerToPeer final : public Design {
 public:
  explicit PeerToPeer(const DesignContext& cell)
      : plan_(cell.plan),
        channel_(cell.channel),
        machines_(cell.machines),
        photons_(cell.photons),
        rank_(cell.rank),
        format_(cell.format) {
    if (rank_ == 0) {
      master_backend_ = cell.backend();
      scene_ = hand_out_partition(plan_, channel_, std::size_t(machines_), photons_);
      send_tree(channel_, scene_.partition, machines_, mpi_tag(kTagTree));
    } else {
      bouncer_ = std::make_unique<LeafBouncer>(plan_, receive_partition(channel_), cell.backend());
      slave_tree_ = receive_shared_tree(channel_, mpi_tag(kTagTree));
    }
    motion_ = std::make_unique<MovingObjects>(plan_, channel_, rank_ == 0 ? &scene_.scene : nullptr, &scene_.partition,
                                              bouncer_ ? &bouncer_->share() : nullptr);
  }

  void run_frame(int frame, FrameRecord& record) override {
    SlaveCounts mine;
    outbox_.clear();
    hits_.clear();
    motion_->begin_frame(frame, bouncer_.get(), &record, meter_);
    if (rank_ == 0) {
      emit_and_bin(frame, record, mine);
    } else {
      meter_.start();
      meter_.account(bouncer_->begin_frame(frame, counters_));
    }
    int rounds = 0;
    for (;;) {
      // Either way a round begins by learning whether any photon is in flight anywhere (none: the
      // frame is done) and what this rank will receive.
      std::vector<RoutedCount> incoming;
      if (routed_counts_) {
        pack_outbox();
        RoutedRound counts = route_counts(group_, messages_, !messages_.empty(), mpi_tag(kTagCounts));
        if (!counts.in_flight) break;
        incoming = std::move(counts.incoming);
      } else {
        std::uint64_t outgoing = 0;
        for (const auto& [peer, photons] : outbox_) outgoing += photons.size();
        if (channel_.all_reduce_sum(outgoing) == 0) break;
        pack_outbox();
        incoming = counts_by_alltoall(group_, messages_);
      }
      ++rounds;
      if (RankTrace* trace = channel_.trace()) trace->begin_round(rounds);
      exchange(incoming);
      if (rank_ > 0 && !inbox_.empty()) bounce_and_route(mine);
    }
    gather_counts(rounds, mine, record);
    if (plan_.physical.gather_map || !plan_.physical.photon_map_directory.empty()) gather_map(record);
  }

  std::size_t memory_bytes() const override {
    std::size_t b = (bouncer_ ? bouncer_->memory_bytes() : 0) + held_bytes(scene_.scene.triangles) +
                    held_bytes(scene_.scene.spheres) + held_bytes(tree().nodes) + held_bytes(tree().leaves) +
                    held_bytes(tree().leaf_primitives) + held_bytes(emitted_) + held_bytes(inbox_) +
                    held_bytes(batch_.left) + held_bytes(batch_.hits) + held_bytes(hits_) + held_bytes(photon_map_) +
                    held_bytes(send_bytes_) + held_bytes(receive_bytes_);
    for (const auto& [peer, photons] : outbox_) b += held_bytes(photons);
    return b + motion_->memory_bytes();
  }

  std::string conservation_failure(const FrameRecord& record) const override {
    return photon_budget_failure(record.budget);
  }

  const std::vector<Hit>* photon_map() const override { return &photon_map_; }

 private:
  void emit_and_bin(int frame, FrameRecord& record, SlaveCounts& mine) {
    const auto& dev = plan_.physical.master_device;
    meter_.start();
    const double emit_s =
        emit_frame(plan_, master_backend_, scene_.lights, frame, photons_, streams_, emitted_, counters_);
    record.budget.emitted = emitted_.size();
    const std::uint64_t nodes_before = counters_.kd_nodes_visited;
    for (const Photon& p : emitted_) route(p, true, mine);
    meter_.account(emit_s + dev.launch(counters_.kd_nodes_visited - nodes_before, dev.bin_kd_nodes_per_s));
    record.photons_sent = emitted_.size() - mine.escaped;
  }

  // Into the outbox of the slave owning the next leaf along the photon's ray, or escaped.
  void route(const Photon& p, bool fresh, SlaveCounts& mine) {
    const LeafEntry e = entered_leaf(tree(), p, fresh, format_, counters_);
    if (e.leaf == kNoLeaf) {
      mine.escaped += 1;
      return;
    }
    outbox_[int(tree().leaves[e.leaf].slave) + 1].push_back(p);
  }

  // The outbox packed per peer into send_bytes_, one message each.
  void pack_outbox() {
    meter_.start();
    std::size_t packed = 0;
    send_bytes_.clear();
    messages_.clear();
    for (const auto& [peer, photons] : outbox_) {
      const std::size_t offset = send_bytes_.size();
      pack_photons(photons.data(), photons.size(), format_, send_bytes_, counters_);
      messages_.push_back(PeerMessage{peer, offset, send_bytes_.size() - offset});
      packed += photons.size();
    }
    meter_.account((rank_ == 0 ? plan_.costs.master_element_s : plan_.costs.slave_element_s) * double(packed));
  }

  // One round's packed photons out, and in what `incoming` says comes.
  void exchange(const std::vector<RoutedCount>& incoming) {
    const std::vector<ReceivedPart> parts =
        exchange_round(group_, send_bytes_, messages_, incoming, receive_bytes_, mpi_tag(kTagPhotons));
    outbox_.clear();
    // Unpacked in rank order (the order the receives were posted), whatever order they arrived in.
    inbox_.clear();
    inbox_bytes_ = parts.empty() ? 0 : parts.back().offset + parts.back().bytes;
    unpack_photons(receive_bytes_.data(), inbox_bytes_, format_, inbox_, counters_);
  }

  void bounce_and_route(SlaveCounts& mine) {
    const auto& dev = plan_.physical.slave_device;
    meter_.start();
    bouncer_->bounce(inbox_, batch_, counters_);
    mine.take(batch_, hits_);
    const std::uint64_t nodes_before = counters_.kd_nodes_visited;
    const std::uint64_t escaped_before = mine.escaped;
    for (const Photon& p : batch_.left) route(p, false, mine);
    mine.handed += batch_.left.size() - (mine.escaped - escaped_before);
    meter_.account(dev.to_device(inbox_bytes_) + dev.launch(batch_.bvh_nodes, dev.bounce_bvh_nodes_per_s) +
                   dev.launch(counters_.kd_nodes_visited - nodes_before, dev.bin_kd_nodes_per_s) +
                   dev.to_host(batch_.left.size() * photon_bytes(format_)) +
                   plan_.costs.slave_element_s * double(inbox_.size() + batch_.stored));
  }

  void gather_counts(int rounds, const SlaveCounts& mine, FrameRecord& record) {
    gather_slave_counts(group_, machines_, mine, record);
    if (rank_ == 0) record.rounds = rounds;
  }

  // The distributed map to the master (gather_hits).
  void gather_map(FrameRecord& record) {
    gather_hits(group_, machines_, hits_, format_, plan_.costs.master_element_s, meter_, counters_, send_bytes_,
                receive_bytes_, photon_map_, mpi_tag(kTagHits));
    if (rank_ == 0) record.hits_returned = photon_map_.size();
  }

  const RunPlan& plan_;
  Channel& channel_;
  CollectiveGroup group_{channel_};
  int machines_;
  std::int64_t photons_;
  int rank_ = 0;
  WireFormat format_;
  WorkCounters counters_;
  kernels::Backend master_backend_ = kernels::Backend::CpuTwin;
  PartitionedScene scene_;                       // the master only
  std::shared_ptr<const Partition> slave_tree_;  // a slave: the tree, kept once per process
  const Partition& tree() const { return slave_tree_ ? *slave_tree_ : scene_.partition; }
  bool routed_counts_ = plan_.physical.peer_counts == "routed";
  std::unique_ptr<LeafBouncer> bouncer_;
  std::unique_ptr<MovingObjects> motion_;  // the scene's moving spheres
  kernels::PhotonStreams streams_;
  std::vector<Photon> emitted_, inbox_;
  std::size_t inbox_bytes_ = 0;
  std::map<int, std::vector<Photon>> outbox_;  // only the peers this round sends to
  std::vector<PeerMessage> messages_;          // the outbox packed, one per peer
  BounceBatch batch_;
  std::vector<Hit> hits_, photon_map_;
  std::vector<std::uint8_t> send_bytes_, receive_bytes_;
};

}  // namespace

std::unique_ptr<Design> peer_to_peer(const DesignContext& cell) { return std::make_unique<PeerToPeer>(cell); }

}  // namespace gisim::designs

#endif  // GISIM_DESIGN_FACTS_ONLY
