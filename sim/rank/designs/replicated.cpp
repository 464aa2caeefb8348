// replicated: the scene is cut into P = slaves / r partitions, each held by r slaves (its replicas,
// cycle.replication.replicas); a partition is a run of neighbouring k-d leaves
// (leaves_per_partition of them at the start). Photons move peer to peer as in peer_to_peer (the
// master emits and bins once; slaves hand leaving photons on; hits stay where they fall, gathered
// only when asked), but a photon goes to one replica of its leaf's partition.
//
// Who sends a photon where: to the partition owning the leaf its ray enters next; among that
// partition's live replicas, spread by smooth weighted round-robin in proportion to each replica's
// measured relative speed (the time its bounce kernels should have taken on its device model over
// the time they took, last frame: a speed that does not depend on how many photons it got, where
// nodes per second would, through the fixed launch latency), so a slower one gets fewer. A photon entering another leaf of the sender's own partition stays
// with the sender (no message). Each message carries the leaf of every photon (4 bytes each).
// Load balancing: every rebalance_every frames the partition boundaries are re-chosen from the
// measured per-leaf cost (BVH nodes visited in that leaf last frame, all replicas together): the
// contiguous leaf runs that minimise the largest cost / capacity (the partition's live replicas'
// relative speeds summed). A slave gaining a leaf gets its primitives from the master; those bytes are
// charged in the frame and recorded (partition_bytes_moved). A move that would break the memory
// limit per rank is not made.
// Straggler and stop (cycle.replication.straggler / stop): a straggler's modelled compute takes
// `slowdown` times as long from a frame on (SMPI clock only; under MPICH the slave runs at its real
// speed); a stopped slave takes its first photons of its stop frame and never answers: the next
// round's allreduce carries its flag (failure detection is modelled as free), every sender re-sends
// what it sent it last round, and re-routes what it was about to send, to its replicas
// (photons_resent). After that it takes part in collectives only (an MPI rank cannot leave).
// A real stop or straggler (cycle.replication.reply_deadline_s, MPICH only): every call goes through
// a StragglerGroup (rank/straggler_group.hpp), the master's deadline on each reply; a slave that
// does not answer is dropped, the frame is abandoned on every rank and runs again over the ranks
// left, the photons emitted again as they were, so the map is whole and conserved.
// When a frame ends: as peer_to_peer, one allreduce per round (here of the photons about to be sent
// and of the stop flags); the frame ends in the round where nothing is in flight and nobody stopped.
// One more allreduce at the frame's end shares the measured costs (leaves + 2 per rank, 8 bytes each).
// What each rank holds: the master the scene, the tree and the frame's photons; a slave the tree,
// the shares and BVHs of its partition's leaves (r copies of the scene in all), its round buffers,
// what it sent last round (kept for a replica's stop) and its part of the map.
// Moving spheres (leaf_motion.hpp): at a frame's start, before boundaries are re-chosen, the master
// sends every live replica the spheres entering or leaving its leaves; a leaf changing hands carries
// its spheres as they are then.
#include "common/design_catalogue.hpp"

namespace {
// Offsets in the design's block of MPI tags (common/design_catalogue.hpp).
enum ReplicaTag : int {
  kTagTree,     // master -> slave, once
  kTagShare,    // master -> slave: a leaf's primitives, at the start and when boundaries move
  kTagPhotons,  // any rank -> slave: photons with the leaf each enters
  kTagHits,     // slave -> master, only when the map is gathered
  kReplicaTags,
};
}  // namespace

namespace gisim::design_facts {
DesignFacts replicated() {
  DesignFacts f;
  f.design = "replicated";
  f.traffic = {"physical", "sampled"};
  f.distribution = "replicated";
  f.source = "rank/designs/replicated.cpp";
  f.sends =
      "as `peer_to_peer`, to one of the `cycle.replication.replicas` slaves holding the next leaf's partition, "
      "spread by their measured speed; boundaries re-chosen from measured per-leaf cost every "
      "`rebalance_every` frames; a modelled stop is survived on both back ends, a real stopped or slow slave "
      "with `reply_deadline_s` on MPICH";
  f.frame_ends =
      "as `peer_to_peer`, the allreduce also carrying stop flags; one more allreduce per frame of measured "
      "costs (with `reply_deadline_s` on MPICH: every call through the master, with a deadline)";
  f.holds = "its partition's leaves (r copies of the scene in all) and the k-d tree";
  f.own_keys = {"gather_map", "replication"};
  f.tags = kReplicaTags;
  f.payload_tags = {kTagPhotons, kTagHits};
  return f;
}
}  // namespace gisim::design_facts

#ifndef GISIM_DESIGN_FACTS_ONLY

#include "rank/design.hpp"

#include "common/slave_memory.hpp"
#include "rank/designs/leaf_motion.hpp"
#include "rank/designs/peer_exchange.hpp"
#include "rank/leaf_bouncer.hpp"
#include "rank/partition_handout.hpp"
#include "rank/straggler_group.hpp"

#include "kd_walk.hpp"
#include "scene_loader.hpp"
#include "wire_format.hpp"

#include <algorithm>
#include <cstring>
#include <map>
#include <numeric>
#include <stdexcept>
#include <string>

namespace gisim::designs {

namespace {

const TagBlock mpi_tag{design_facts::replicated()};

// Photons bound for one rank, with the leaf each enters (a replica holds several leaves).
struct Parcel {
  std::vector<Photon> photons;
  std::vector<std::uint32_t> leaves;
  void add(const Photon& p, std::uint32_t leaf) {
    photons.push_back(p);
    leaves.push_back(leaf);
  }
  std::size_t bytes() const { return held_bytes(photons) + held_bytes(leaves); }
};

// Contiguous runs of leaves (in the tree's depth-first order) for `capacity.size()` partitions, each
// at least one leaf, minimising the largest cost / capacity: bisection on that bound, each partition
// taking as many leaves as the bound allows while leaving one for each partition after it.
std::vector<std::uint32_t> balance_leaves(const std::vector<double>& cost, const std::vector<double>& capacity) {
  const std::size_t leaves = cost.size(), parts = capacity.size();
  const auto assign = [&](double bound, std::vector<std::uint32_t>* out) {
    std::size_t leaf = 0;
    for (std::size_t g = 0; g < parts; ++g) {
      double load = 0;
      const std::size_t last = leaves - (parts - 1 - g);  // leaves [leaf, last) are open to partition g
      do {
        load += cost[leaf];
        if (out) (*out)[leaf] = std::uint32_t(g);
        ++leaf;
      } while (leaf < last && (g + 1 == parts || load + cost[leaf] <= bound * capacity[g]));
      if (load > bound * capacity[g]) return false;
    }
    return true;
  };
  double lo = 0,
         hi = std::accumulate(cost.begin(), cost.end(), 0.0) / *std::min_element(capacity.begin(), capacity.end());
  for (int i = 0; i < 64; ++i) {
    const double mid = 0.5 * (lo + hi);
    (assign(mid, nullptr) ? hi : lo) = mid;
  }
  std::vector<std::uint32_t> out(leaves, 0);
  assign(hi, &out);
  return out;
}

class Replicated final : public Design {
 public:
  explicit Replicated(const DesignContext& cell)
      : plan_(cell.plan),
        rep_(cell.plan.physical.replication),
        channel_(cell.channel),
        machines_(cell.machines),
        photons_(cell.photons),
        partitions_(cell.machines / rep_.replicas),
        rank_(cell.rank),
        format_(cell.format) {
    if (machines_ % rep_.replicas != 0)
      throw std::invalid_argument("replicated: " + std::to_string(machines_) + " slaves are not a multiple of " +
                                  std::to_string(rep_.replicas) + " replicas (cycle.replication.replicas)");
    alive_.assign(std::size_t(machines_) + 1, 1);
    speed_.assign(std::size_t(machines_) + 1, 0.0);
    turn_.assign(std::size_t(machines_) + 1, 0.0);
    if (rank_ == 0) {
      master_backend_ = cell.backend();
      scene_ = load_scene(plan_.physical.scene_file);
      PartitionOptions options;
      options.leaf_count = std::uint32_t(partitions_ * rep_.leaves_per_partition);
      tree_ = build_partition(scene_, options);  // one "slave" per leaf: a leaf's share is extracted alone
      lights_ = build_light_table(scene_.lights, std::uint32_t(photons_));
      materials_ = flatten_materials(scene_.materials);
      send_tree(channel_, tree_, machines_, mpi_tag(kTagTree));
    } else {
      slave_backend_ = cell.backend();
      receive_tree(channel_, tree_, mpi_tag(kTagTree));
    }
    motion_ = std::make_unique<LeafMotion>(plan_, rank_ == 0 ? &scene_ : nullptr, tree_);
    make_group();
    leaf_work_.assign(tree_.leaves.size(), 0);
    std::vector<double> references(tree_.leaves.size());
    for (std::size_t l = 0; l < references.size(); ++l) references[l] = 1.0 + tree_.leaves[l].primitive_count;
    // Every rank computes the same assignment from the same tree.
    const std::vector<std::uint32_t> first =
        balance_leaves(references, std::vector<double>(std::size_t(partitions_), 1.0));
    if (!straggler_) {
      move_shares(first, nullptr);
      return;
    }
    try {
      StragglerGroup::InFrame hand_out(*straggler_);
      move_shares(first, nullptr);
    } catch (const FrameAbandoned&) {
      throw std::runtime_error(
          "replicated: a slave stopped answering while the scene was handed out, before the "
          "first frame (cycle.replication.reply_deadline_s)");
    }
  }

  // With a reply deadline on the wall clock, a frame abandoned for a slave that stopped answering
  // runs again over the ranks left; the photons are emitted again as they were, so the map is the
  // one a run without the fault gives.
  void run_frame(int frame, FrameRecord& record) override {
    if (!straggler_) {
      run_attempt(frame, record);
      return;
    }
    if (!straggler_->takes_part(rank_)) return;  // dropped: this slave sits out the cell
    const FrameRecord blank = record;
    for (std::uint64_t abandoned = 0;; ++abandoned) {
      try {
        StragglerGroup::InFrame in_frame(*straggler_);
        run_attempt(frame, record);
      } catch (const FrameAbandoned&) {
        if (!straggler_->takes_part(rank_)) return;
        record = blank;
        continue;
      }
      if (rank_ == 0) {
        record.attempts_abandoned = abandoned + straggler_->take_abandoned_between_frames();
        record.slaves_dropped = straggler_->take_dropped_count();
      }
      return;
    }
  }

  RankGroup* rank_group() override { return straggler_; }

  void run_attempt(int frame, FrameRecord& record) {
    // Spheres first (to the leaves' holders as they are), then boundaries (a leaf changing hands
    // carries its spheres as they are now).
    motion_->begin_frame(
        channel_, frame, [&](int r) { return alive_[std::size_t(r)] != 0; },
        [&](int r, std::uint32_t leaf) { return int(leaf_group_[leaf]) == partition_of_rank(r); }, record, meter_);
    if (frame > 0 && rep_.rebalance_every > 0 && frame % rep_.rebalance_every == 0) rebalance(record);
    slowdown_ = rank_ > 0 && rank_ == rep_.slow_slave && frame >= rep_.slow_from_frame ? rep_.slowdown : 1.0;
    stopping_ = stopping_ ||
                (rank_ > 0 && rank_ == rep_.stop_slave && frame >= rep_.stop_at_frame && alive_[std::size_t(rank_)]);
    SlaveCounts mine;
    outbox_.clear();
    last_sent_.clear();
    hits_.clear();
    std::fill(leaf_work_.begin(), leaf_work_.end(), 0);
    nominal_s_ = taken_s_ = 0;
    std::fill(turn_.begin(), turn_.end(), 0.0);
    if (rank_ == 0) {
      emit_and_bin(frame, record, mine);
    } else if (alive_[std::size_t(rank_)]) {
      meter_.start();
      double build_s = 0;
      for (auto& [leaf, bouncer] : held_) {
        if (motion_->animated()) bouncer->set_spheres(motion_->spheres_at(leaf, frame));
        build_s += bouncer->begin_frame(frame, counters_);
      }
      meter_.account(build_s * slowdown_);
    }
    int rounds = 0;
    for (;;) {
      // [photons about to be sent, then one stop flag per rank]
      std::vector<std::uint64_t> flags(std::size_t(machines_) + 2, 0);
      for (const auto& [peer, parcel] : outbox_) flags[0] += parcel.photons.size();
      if (just_stopped_) flags[std::size_t(rank_) + 1] = 1;
      just_stopped_ = false;
      group_->all_reduce_sum(flags);
      bool stop_seen = false;
      for (int r = 1; r <= machines_; ++r)
        if (flags[std::size_t(r) + 1] != 0) {
          alive_[std::size_t(r)] = 0;
          stop_seen = true;
        }
      if (stop_seen) {
        reroute_from_stopped(record);
        continue;  // what was re-routed is counted by the next allreduce
      }
      if (flags[0] == 0) break;  // nothing in flight anywhere: the frame is done
      ++rounds;
      if (RankTrace* trace = channel_.trace()) trace->begin_round(rounds);
      exchange();
      if (rank_ > 0 && alive_[std::size_t(rank_)] && !inbox_.photons.empty()) {
        if (stopping_) {  // the stop: these photons are dropped unanswered; the senders still hold them
          stopping_ = false;
          just_stopped_ = true;
          held_.clear();
          motion_->drop_all();
          continue;
        }
        bounce_and_route(mine);
      }
    }
    gather_slave_counts(*group_, machines_, mine, record);
    if (rank_ == 0) record.rounds = rounds;
    if (plan_.physical.gather_map || !plan_.physical.photon_map_directory.empty()) {
      gather_hits(*group_, machines_, hits_, format_, plan_.costs.master_element_s, meter_, counters_, send_bytes_,
                  receive_bytes_, photon_map_, group_->tag(mpi_tag(kTagHits)));
      if (rank_ == 0) record.hits_returned = photon_map_.size();
    }
    share_measurements();
  }

  std::size_t memory_bytes() const override {
    std::size_t b = held_bytes(scene_.triangles) + held_bytes(scene_.spheres) + held_bytes(tree_.nodes) +
                    held_bytes(tree_.leaves) + held_bytes(tree_.leaf_primitives) + held_bytes(emitted_) +
                    held_bytes(inbox_.photons) + held_bytes(inbox_.leaves) + held_bytes(batch_.left) +
                    held_bytes(batch_.hits) + held_bytes(hits_) + held_bytes(photon_map_) + held_bytes(send_bytes_) +
                    held_bytes(receive_bytes_) + held_bytes(leaf_group_) + held_bytes(leaf_work_);
    for (const auto& [leaf, bouncer] : held_) b += bouncer->memory_bytes();
    b += motion_->memory_bytes();
    for (const auto* box : {&outbox_, &last_sent_})
      for (const auto& [peer, parcel] : *box) b += parcel.bytes();
    return b;
  }

  std::string conservation_failure(const FrameRecord& record) const override {
    return photon_budget_failure(record.budget);
  }

  const std::vector<Hit>* photon_map() const override { return &photon_map_; }

 private:
  int partition_of_rank(int rank) const { return (rank - 1) % partitions_; }
  // Neither stopped (the modelled stop) nor dropped (a real one, StragglerGroup).
  bool taking_part(int rank) const { return alive_[std::size_t(rank)] && group_->takes_part(rank); }

  void make_group() {
    if (rep_.reply_deadline_s <= 0 || clock_is_simulated()) {
      group_ = std::make_unique<CollectiveGroup>(channel_);
      return;
    }
    if (motion_->animated())
      throw std::invalid_argument(
          "replicated: cycle.replication.reply_deadline_s is not supported with moving spheres");
    // The largest answer: share_measurements' vector, or an all-to-all's column.
    const std::size_t words = tree_.leaves.size() + 2 * (std::size_t(machines_) + 1);
    auto group = std::make_unique<StragglerGroup>(channel_, rep_.reply_deadline_s, words * sizeof(std::uint64_t));
    straggler_ = group.get();
    group_ = std::move(group);
  }
  int replica_rank(int partition, int replica) const { return 1 + partition + replica * partitions_; }

  // A replica's measured relative speed; 1 (its device model) until it has bounced a photon.
  double throughput(int rank) const { return speed_[std::size_t(rank)] > 0 ? speed_[std::size_t(rank)] : 1.0; }

  // The live replica of `partition` whose turn it is (smooth weighted round-robin by throughput).
  int pick_replica(int partition) {
    int best = 0;
    double total = 0;
    for (int j = 0; j < rep_.replicas; ++j) {
      const int r = replica_rank(partition, j);
      if (!taking_part(r)) continue;
      const double w = throughput(r);
      turn_[std::size_t(r)] += w;
      total += w;
      if (best == 0 || turn_[std::size_t(r)] > turn_[std::size_t(best)]) best = r;
    }
    if (best == 0)
      throw std::logic_error("replicated: partition " + std::to_string(partition) + " has no live replica");
    turn_[std::size_t(best)] -= total;
    return best;
  }

  // Into the parcel of the slave that takes the leaf the ray enters next, or kept (own partition),
  // or escaped.
  // A photon kept goes on with its own float ray; one handed on is routed by the ray its receiver
  // unpacks (entered_leaf), so it never reaches a leaf that ray does not enter.
  void route(const Photon& p, bool fresh, SlaveCounts& mine, Parcel* keep) {
    if (keep && format_ != WireFormat::Float) {
      const LeafEntry own = entered_leaf(tree_, p, fresh, WireFormat::Float, counters_);
      if (own.leaf != kNoLeaf && int(leaf_group_[own.leaf]) == partition_of_rank(rank_)) {
        keep->add(p, own.leaf);
        return;
      }
    }
    const LeafEntry e = entered_leaf(tree_, p, fresh, format_, counters_);
    if (e.leaf == kNoLeaf) {
      mine.escaped += 1;
      return;
    }
    const int partition = int(leaf_group_[e.leaf]);
    if (keep && partition == partition_of_rank(rank_)) {
      // Compact: the sent ray comes back into this partition; keep that ray, the one e is on.
      keep->add(as_received(p, format_), e.leaf);
      return;
    }
    outbox_[pick_replica(partition)].add(p, e.leaf);
    if (rank_ > 0) mine.handed += 1;
  }

  void emit_and_bin(int frame, FrameRecord& record, SlaveCounts& mine) {
    const auto& dev = plan_.physical.master_device;
    meter_.start();
    const double emit_s = emit_frame(plan_, master_backend_, lights_, frame, photons_, streams_, emitted_, counters_);
    record.budget.emitted = emitted_.size();
    const std::uint64_t nodes_before = counters_.kd_nodes_visited;
    for (const Photon& p : emitted_) route(p, true, mine, nullptr);
    meter_.account(emit_s + dev.launch(counters_.kd_nodes_visited - nodes_before, dev.bin_kd_nodes_per_s));
    record.photons_sent = emitted_.size() - mine.escaped;
  }

  // One round: every parcel packed as its photons then their leaves, exchanged, unpacked in rank order.
  void exchange() {
    meter_.start();
    std::size_t packed = 0;
    send_bytes_.clear();
    std::vector<PeerMessage> messages;
    for (const auto& [peer, parcel] : outbox_) {
      const std::size_t offset = send_bytes_.size();
      pack_photons(parcel.photons.data(), parcel.photons.size(), format_, send_bytes_, counters_);
      const std::size_t at = send_bytes_.size();
      send_bytes_.resize(at + parcel.leaves.size() * sizeof(std::uint32_t));
      std::memcpy(send_bytes_.data() + at, parcel.leaves.data(), parcel.leaves.size() * sizeof(std::uint32_t));
      messages.push_back(PeerMessage{peer, offset, send_bytes_.size() - offset});
      packed += parcel.photons.size();
    }
    meter_.account((rank_ == 0 ? plan_.costs.master_element_s : plan_.costs.slave_element_s) * double(packed) *
                   slowdown_);
    const std::vector<ReceivedPart> parts =
        exchange_round(*group_, send_bytes_, messages, counts_by_alltoall(*group_, messages), receive_bytes_,
                       group_->tag(mpi_tag(kTagPhotons)));
    last_sent_.swap(outbox_);  // kept until the next round shows no replica stopped
    outbox_.clear();
    inbox_.photons.clear();
    inbox_.leaves.clear();
    inbox_bytes_ = 0;
    const std::size_t per_photon = photon_bytes(format_) + sizeof(std::uint32_t);
    for (const ReceivedPart& part : parts) {
      const std::size_t n = part.bytes / per_photon;
      unpack_photons(receive_bytes_.data() + part.offset, n * photon_bytes(format_), format_, inbox_.photons,
                     counters_);
      const std::size_t at = inbox_.leaves.size();
      inbox_.leaves.resize(at + n);
      std::memcpy(inbox_.leaves.data() + at, receive_bytes_.data() + part.offset + n * photon_bytes(format_),
                  n * sizeof(std::uint32_t));
      inbox_bytes_ += part.bytes;
    }
  }

  // Bounces the inbox leaf by leaf (and what enters another leaf of this partition, until none is
  // left), handing every photon that leaves the partition on.
  void bounce_and_route(SlaveCounts& mine) {
    const auto& dev = plan_.physical.slave_device;
    meter_.start();
    double seconds = dev.to_device(inbox_bytes_) + plan_.costs.slave_element_s * double(inbox_.photons.size());
    Parcel work;
    work.photons.swap(inbox_.photons);
    work.leaves.swap(inbox_.leaves);
    while (!work.photons.empty()) {
      std::map<std::uint32_t, std::vector<Photon>> by_leaf;
      for (std::size_t i = 0; i < work.photons.size(); ++i) by_leaf[work.leaves[i]].push_back(work.photons[i]);
      Parcel kept;
      const std::uint64_t nodes_before = counters_.kd_nodes_visited;
      std::size_t handed_on = 0;
      for (auto& [leaf, photons] : by_leaf) {
        const auto held = held_.find(leaf);
        if (held == held_.end())
          throw std::logic_error("replicated: slave " + std::to_string(rank_) + " got a photon for leaf " +
                                 std::to_string(leaf) + " it does not hold");
        held->second->bounce(photons, batch_, counters_);
        mine.take(batch_, hits_);
        leaf_work_[leaf] += batch_.bvh_nodes;
        const std::size_t kept_before = kept.photons.size();
        for (const Photon& p : batch_.left) route(p, false, mine, &kept);
        handed_on += batch_.left.size() - (kept.photons.size() - kept_before);
        const double bounce_s = dev.launch(batch_.bvh_nodes, dev.bounce_bvh_nodes_per_s);
        nominal_s_ += bounce_s;
        taken_s_ += bounce_s * slowdown_;
        seconds += bounce_s + plan_.costs.slave_element_s * double(batch_.stored);
      }
      seconds += dev.launch(counters_.kd_nodes_visited - nodes_before, dev.bin_kd_nodes_per_s) +
                 dev.to_host(handed_on * photon_bytes(format_));
      work.photons.swap(kept.photons);
      work.leaves.swap(kept.leaves);
    }
    meter_.account(seconds * slowdown_);
  }

  // A replica stopped: what was sent it last round, and what was about to go to it, goes to its
  // partition's live replicas instead.
  void reroute_from_stopped(FrameRecord& record) {
    std::uint64_t resent = 0;
    std::vector<Parcel> again;
    for (auto* box : {&last_sent_, &outbox_})
      for (auto it = box->begin(); it != box->end();) {
        if (alive_[std::size_t(it->first)]) {
          ++it;
          continue;
        }
        if (box == &last_sent_) resent += it->second.photons.size();
        again.push_back(std::move(it->second));
        it = box->erase(it);
      }
    for (const Parcel& parcel : again)
      for (std::size_t i = 0; i < parcel.photons.size(); ++i)
        outbox_[pick_replica(int(leaf_group_[parcel.leaves[i]]))].add(parcel.photons[i], parcel.leaves[i]);
    std::vector<std::uint64_t> total{resent};
    group_->all_reduce_sum(total);
    if (rank_ == 0) record.photons_resent += total[0];
  }

  // The frame's measured per-leaf costs and every slave's work and bounce time, to every rank.
  void share_measurements() {
    const std::size_t leaves = leaf_work_.size(), ranks = std::size_t(machines_) + 1;
    std::vector<std::uint64_t> v(leaves + 2 * ranks, 0);
    std::copy(leaf_work_.begin(), leaf_work_.end(), v.begin());
    if (rank_ > 0 && alive_[std::size_t(rank_)]) {
      v[leaves + std::size_t(rank_)] = std::uint64_t(nominal_s_ * 1e9);
      v[leaves + ranks + std::size_t(rank_)] = std::uint64_t(taken_s_ * 1e9);
    }
    group_->all_reduce_sum(v);
    measured_leaf_work_.assign(v.begin(), v.begin() + std::ptrdiff_t(leaves));
    for (std::size_t r = 1; r < ranks; ++r) {
      const std::uint64_t nominal_ns = v[leaves + r], taken_ns = v[leaves + ranks + r];
      if (nominal_ns > 0 && taken_ns > 0) speed_[r] = double(nominal_ns) / double(taken_ns);
    }
  }

  // Re-chooses the partition boundaries from the last frame's per-leaf costs.
  void rebalance(FrameRecord& record) {
    if (measured_leaf_work_.empty()) return;
    std::vector<double> cost(measured_leaf_work_.size()), capacity(std::size_t(partitions_), 0.0);
    for (std::size_t l = 0; l < cost.size(); ++l) cost[l] = 1.0 + double(measured_leaf_work_[l]);
    for (int g = 0; g < partitions_; ++g)
      for (int j = 0; j < rep_.replicas; ++j)
        if (taking_part(replica_rank(g, j))) capacity[std::size_t(g)] += throughput(replica_rank(g, j));
    const std::vector<std::uint32_t> target = balance_leaves(cost, capacity);
    if (target != leaf_group_ && fits(target)) move_shares(target, &record);
  }

  // Whether every partition of `target` fits the memory limit per rank (from the leaves' reference
  // counts, triangles being the larger primitive; the master checks each share exactly as it sends).
  bool fits(const std::vector<std::uint32_t>& target) const {
    if (plan_.physical.memory_limit_bytes <= 0) return true;
    std::vector<std::size_t> prims(std::size_t(partitions_), 0);
    for (std::size_t l = 0; l < target.size(); ++l) prims[target[l]] += tree_.leaves[l].primitive_count;
    for (std::size_t g = 0; g < prims.size(); ++g)
      if (partitioned_slave_bytes(plan_, prims[g], 0, 0, photons_) > plan_.physical.memory_limit_bytes) return false;
    return true;
  }

  // Makes every live slave hold exactly the leaves of its partition under `target`: the master sends
  // each slave the shares it lacks (size first, then the share), the slave drops the leaves it no
  // longer holds. Collective; every rank knows `target`, so each knows what it will get. Nothing is
  // applied until every share has arrived (and, with a reply deadline, every rank has said so), so a
  // frame abandoned part-way leaves every rank as it was.
  void move_shares(const std::vector<std::uint32_t>& target, FrameRecord* record) {
    const std::vector<std::uint32_t>& before = leaf_group_;
    std::map<std::uint32_t, SlavePartition> gained_shares;
    for (int s = 1; s <= machines_; ++s) {
      if (!taking_part(s) || (rank_ != 0 && rank_ != s)) continue;
      const std::uint32_t partition = std::uint32_t(partition_of_rank(s));
      std::vector<std::uint32_t> gained;
      std::size_t triangles = 0, spheres = 0;
      for (std::uint32_t l = 0; l < target.size(); ++l) {
        if (target[l] != partition) continue;
        if (before.empty() || before[l] != partition) gained.push_back(l);
      }
      if (rank_ == 0) {
        std::vector<SlavePartition> shares;
        for (std::uint32_t l = 0; l < target.size(); ++l)
          if (target[l] == partition) {
            shares.push_back(leaf_share(l));
            triangles += shares.back().triangles.size();
            spheres += shares.back().spheres.size();
          }
        check_share_fits(plan_, std::uint32_t(s), triangles, spheres, materials_.size(), photons_);
        std::size_t k = 0;
        for (std::uint32_t l = 0; l < target.size(); ++l) {
          if (target[l] != partition) continue;
          const SlavePartition& share = shares[k++];
          if (!before.empty() && before[l] == partition) continue;
          const std::vector<std::uint8_t> message = encode_partition(share);
          const std::uint64_t size = message.size();
          group_->send(&size, sizeof size, s, group_->tag(mpi_tag(kTagShare)));
          group_->send(message.data(), message.size(), s, group_->tag(mpi_tag(kTagShare)));
          const std::size_t motion_bytes = motion_->send_leaf(channel_, l, s);
          if (record) {
            record->partition_bytes_moved += sizeof size + message.size();
            record->reallocation_bytes += motion_bytes;
          }
        }
      } else {
        for (std::uint32_t l : gained) {
          std::uint64_t size = 0;
          group_->receive(&size, sizeof size, 0, group_->tag(mpi_tag(kTagShare)));
          std::vector<std::uint8_t> message(size);
          group_->receive(message.data(), message.size(), 0, group_->tag(mpi_tag(kTagShare)));
          SlavePartition share = decode_partition(message);
          motion_->receive_leaf(channel_, l, share.spheres);  // in step with the master's sends
          gained_shares.emplace(l, std::move(share));
        }
      }
    }
    if (straggler_) straggler_->barrier();
    leaf_group_ = target;
    if (rank_ == 0 || !taking_part(rank_)) return;
    const std::uint32_t partition = std::uint32_t(partition_of_rank(rank_));
    for (auto it = held_.begin(); it != held_.end();) {
      if (target[it->first] == partition) {
        ++it;
        continue;
      }
      motion_->drop(it->first);
      it = held_.erase(it);
    }
    for (auto& [l, share] : gained_shares)
      held_[l] = std::make_unique<LeafBouncer>(plan_, std::move(share), slave_backend_);
  }

  // Leaf `leaf`'s primitives, box and the materials (the master's side).
  SlavePartition leaf_share(std::uint32_t leaf) const {
    const SlaveScene one = extract_slave_scene(scene_, tree_, leaf);
    SlavePartition share;
    share.leaf_box = tree_.leaves[leaf].box;
    share.triangles = one.scene.triangles;
    share.spheres = one.scene.spheres;
    share.materials = materials_;
    return share;
  }

  const RunPlan& plan_;
  const ReplicationParameters& rep_;
  Channel& channel_;
  int machines_;
  std::int64_t photons_;
  int partitions_;
  int rank_ = 0;
  WireFormat format_;
  WorkCounters counters_;
  kernels::Backend master_backend_ = kernels::Backend::CpuTwin, slave_backend_ = kernels::Backend::CpuTwin;
  Partition tree_;                         // every rank: the k-d tree (the master's also its leaf lists)
  std::vector<std::uint32_t> leaf_group_;  // every rank: leaf -> partition, the same everywhere
  std::vector<char> alive_;                // every rank, per rank: not stopped
  std::vector<double> speed_;              // every rank, per rank: measured relative speed (1 = its device model)
  std::vector<double> turn_;               // this sender's weighted round-robin state, per rank
  std::vector<std::uint64_t> leaf_work_, measured_leaf_work_;
  double nominal_s_ = 0;  // this frame's bounce kernels on the slave's device model ...
  double taken_s_ = 0;    // ... and the time they took on it (its slowdown included)
  double slowdown_ = 1.0;
  bool stopping_ = false, just_stopped_ = false;
  // Master.
  Scene scene_;
  LightTable lights_;
  std::vector<SurfaceMaterial> materials_;
  kernels::PhotonStreams streams_;
  std::vector<Photon> emitted_;
  // Slave.
  std::map<std::uint32_t, std::unique_ptr<LeafBouncer>> held_;
  Parcel inbox_;
  std::size_t inbox_bytes_ = 0;
  BounceBatch batch_;
  // Both.
  std::unique_ptr<LeafMotion> motion_;   // the scene's moving spheres, per leaf
  std::unique_ptr<RankGroup> group_;     // the ranks the frame runs over ...
  StragglerGroup* straggler_ = nullptr;  // ... when it is a StragglerGroup (reply_deadline_s on MPICH)
  std::map<int, Parcel> outbox_, last_sent_;
  std::vector<Hit> hits_, photon_map_;
  std::vector<std::uint8_t> send_bytes_, receive_bytes_;
};

}  // namespace

std::unique_ptr<Design> replicated(const DesignContext& cell) { return std::make_unique<Replicated>(cell); }

}  // namespace gisim::designs

#endif  // GISIM_DESIGN_FACTS_ONLY
