// hierarchical: a tree of sub-masters, the classic answer to the single master's link bound. The
// slaves are cut into G groups (cycle.hierarchy.groups, default round(sqrt(slaves))), each a run of
// neighbouring slaves in the k-d tree's depth-first leaf order, so a group's leaves are one subtree
// or a few adjacent ones and most photons that leave a leaf stay in their group. The first slave of
// each group is also its group master; no rank is added, so `machines` counts the slaves that
// bounce, as for every other design.
//
// Who sends a photon where: rank 0 (the top master) emits, bins each photon to the slave of the
// first leaf along its ray and sends each group master, in one message, its group's photons sorted
// by slave. A group master forwards each slave its photons and bounces its own; it re-bins what
// comes back: a photon whose next leaf is in the group stays there for the group's next round; one
// whose next leaf is in another group goes up to the top master; one that leaves the scene has
// escaped. Then it replies to the top master with one message: the group's terminal counts, how
// many photons it keeps for its next round, the photons for other groups (already binned to their
// slaves, so the top master routes bytes and walks no tree) and the hits its slaves stored. The top
// master routes the photons that came up into its bins and starts the next round.
//
// Rounds are in step: each round of the top master is one round in every group that has photons,
// brought to it or kept in it (a group that has only its own gets a message with no photons, its
// cue). So a photon moves one leaf a round, whether it stays in its group or crosses: as many
// rounds as the master designs, while the top master exchanges two messages a round with each group
// master instead of three with each slave, and its link carries only the photons that cross groups
// and the hits. A group that ran on by itself until it held nothing would make a photon that
// leaves it wait for all the group's other photons; one that replied after each of its own rounds
// would make the top master answer a trickle of small messages.
//
// When a frame ends: between rounds every photon in flight is in the top master's bins or kept by
// a group, whose reply counted it; the frame ends when there is none. Then an end-of-frame message
// goes to every group master and from each to its slaves.
//
// What each rank holds: the top master the scene, the k-d tree, the frame's photons and map and one
// bin per slave and one send / reply buffer per group; a slave its share, its BVH and its batch
// buffers; a group master besides the k-d tree (every slave is sent it; the others drop it), its
// group's bins, one reply buffer per slave of its group and the group's hits of a round. Receive
// buffers reserve their bound as address space and hold what arrives (receive_buffer.hpp).
#include "common/design_catalogue.hpp"

namespace {
// Offsets in the design's block of MPI tags (common/design_catalogue.hpp).
enum HierarchicalTag : int {
  kTagTree,      // top master -> every slave, once: the k-d tree (a group master keeps it)
  kTagDown,      // top master -> group master: the group's photons, by slave
  kTagUp,        // group master -> top master: counts, photons for other groups, hits
  kTagEndFrame,  // top master -> group master, group master -> its slaves (no payload)
  kTagPhotons,   // group master -> slave: photons entering its leaf
  kTagBounced,   // slave -> group master: photons that left its leaf
  kTagHits,      // slave -> group master: its round report, then its hits
  kHierarchicalTags,
};
}  // namespace

namespace gisim::design_facts {
DesignFacts hierarchical() {
  DesignFacts f;
  f.design = "hierarchical";
  f.traffic = {"physical", "sampled"};
  f.distribution = "hierarchical";
  f.source = "rank/designs/hierarchical.cpp";
  f.sends =
      "master -> group master (the first slave of each of `hierarchy.groups` runs of neighbouring k-d leaves) -> the "
      "slave of the leaf a photon enters -> group master; photons crossing groups go up to the master, which routes "
      "them to their group";
  f.frame_ends =
      "rounds in step: each master round is one round in every group with photons, each group master replying once "
      "with its counts and the photons it keeps; the frame ends when neither the master's bins nor a group hold one; "
      "then an end-of-frame message to every group master and from it to its slaves";
  f.holds = "its leaf's share; a group master also the k-d tree and its group's bins";
  f.own_keys = {"hierarchy"};
  f.tags = kHierarchicalTags;
  f.payload_tags = {kTagDown, kTagUp, kTagPhotons, kTagBounced, kTagHits};
  return f;
}
}  // namespace gisim::design_facts

#ifndef GISIM_DESIGN_FACTS_ONLY

#include "rank/design.hpp"

#include "common/hierarchy_groups.hpp"
#include "common/slave_memory.hpp"
#include "rank/designs/peer_exchange.hpp"
#include "rank/leaf_bouncer.hpp"
#include "rank/moving_spheres.hpp"
#include "rank/partition_handout.hpp"
#include "rank/receive_buffer.hpp"

#include "wire_format.hpp"

#include <algorithm>
#include <cstring>
#include <map>
#include <stdexcept>
#include <string>

namespace gisim::designs {

namespace {

const TagBlock mpi_tag{design_facts::hierarchical()};

// What a group's photons became in one round of the top master, at the head of its reply. The
// reply goes on with the photons that left each of the group's slaves (size() counts), then the
// (slave, photons) runs of the photons for other groups, those photons, and the group's hits.
struct UpHeader {
  std::uint64_t escaped = 0, absorbed = 0, cut_at_limit = 0, numerical = 0;
  std::uint64_t handed = 0;   // photons re-binned inside the group, never sent up
  std::uint64_t waiting = 0;  // of those, the photons binned for the group's next round
  std::uint64_t runs = 0, photons = 0, hits = 0;
};
struct SlaveRun {
  std::uint32_t slave = 0, photons = 0;
};

void append_bytes(std::vector<std::uint8_t>& out, const void* data, std::size_t bytes) {
  const auto* p = static_cast<const std::uint8_t*>(data);
  out.insert(out.end(), p, p + bytes);
}

class Hierarchical final : public Design {
 public:
  explicit Hierarchical(const DesignContext& cell)
      : cell_(cell), groups_(cell.machines, hierarchy_groups_for(cell.plan, cell.machines)) {
    if (cell_.rank == 0) {
      master_backend_ = cell.backend();
      scene_ = hand_out_partition(cell_.plan, cell_.channel, std::size_t(cell_.machines), cell_.photons);
      send_tree(cell_.channel, scene_.partition, cell_.machines, mpi_tag(kTagTree));
      slave_bins_.resize(std::size_t(cell_.machines) + 1);
      down_buffers_.resize(std::size_t(groups_.count()));
      up_buffers_.resize(std::size_t(groups_.count()));
      waiting_.resize(std::size_t(groups_.count()));
    } else {
      bouncer_ = std::make_unique<LeafBouncer>(cell_.plan, receive_partition(cell_.channel), cell.backend());
      receive_tree(cell_.channel, scene_.partition, mpi_tag(kTagTree));
      group_ = groups_.of(cell_.rank);
      group_master_ = groups_.first(group_);
      if (cell_.rank == group_master_) {
        const auto size = std::size_t(groups_.size(group_));
        bins_.resize(size);
        current_.resize(size);
        left_.resize(size);
        bounced_buffers_.resize(size);
        hit_buffers_.resize(size);
        // The top master may send a group every photon of a frame in one round.
        down_buffer_.reserve(size * sizeof(std::uint32_t) + std::size_t(cell_.photons) * photon_bytes(cell_.format));
      } else {
        scene_.partition = Partition{};  // only a group master bins
        receive_buffer_.reserve(std::size_t(cell_.photons) * photon_bytes(cell_.format));
      }
    }
    motion_ = std::make_unique<MovingObjects>(cell_.plan, cell_.channel, cell_.rank == 0 ? &scene_.scene : nullptr,
                                              &scene_.partition, bouncer_ ? &bouncer_->share() : nullptr);
  }

  void run_frame(int frame, FrameRecord& record) override {
    motion_->begin_frame(frame, bouncer_.get(), &record, meter_);
    if (cell_.rank == 0) {
      master_frame(frame, record);
      return;
    }
    meter_.start();
    meter_.account(bouncer_->begin_frame(frame, counters_));
    if (cell_.rank == group_master_) {
      if (RankTrace* trace = cell_.channel.trace()) trace->set_role("group master " + std::to_string(group_ + 1));
      group_master_frame();
    } else {
      slave_frame();
    }
  }

  std::size_t memory_bytes() const override {
    std::size_t b = (bouncer_ ? bouncer_->memory_bytes() : 0) + held_bytes(scene_.scene.triangles) +
                    held_bytes(scene_.scene.spheres) + held_bytes(scene_.partition.nodes) +
                    held_bytes(scene_.partition.leaves) + held_bytes(scene_.partition.leaf_primitives) +
                    held_bytes(emitted_) + held_bytes(streams_.floats) + held_bytes(photon_map_) +
                    held_bytes(in_photons_) + held_bytes(batch_.left) + held_bytes(batch_.hits) +
                    held_bytes(out_photons_) + held_bytes(out_hits_) + held_bytes(up_message_) + held_bytes(left_) +
                    receive_buffer_.held_bytes() + down_buffer_.held_bytes();
    for (const auto* bins : {&slave_bins_, &down_buffers_, &bins_, &current_})
      for (const auto& v : *bins) b += held_bytes(v);
    for (const auto& [slave, bytes] : up_bins_) b += held_bytes(bytes);
    for (const auto* buffers : {&up_buffers_, &bounced_buffers_, &hit_buffers_})
      for (const auto& v : *buffers) b += v.held_bytes();
    return b + motion_->memory_bytes();
  }

  std::string conservation_failure(const FrameRecord& record) const override {
    return photon_budget_failure(record.budget);
  }

  const std::vector<Hit>* photon_map() const override { return &photon_map_; }

 private:
  // ---- top master ----

  void master_frame(int frame, FrameRecord& record) {
    const auto& dev = cell_.plan.physical.master_device;
    record.photons_left_partition.assign(std::size_t(cell_.machines), 0);
    photon_map_.clear();
    meter_.start();
    const double emit_s =
        emit_frame(cell_.plan, master_backend_, scene_.lights, frame, cell_.photons, streams_, emitted_, counters_);
    record.budget.emitted = emitted_.size();
    const std::uint64_t nodes_before = counters_.kd_nodes_visited;
    for (const Photon& p : emitted_) {
      const LeafEntry e = entered_leaf(scene_.partition, p, true, cell_.format, counters_);
      if (e.leaf == kNoLeaf) {
        record.budget.escaped += 1;
        continue;
      }
      pack_photons(&p, 1, cell_.format, slave_bins_[scene_.partition.leaves[e.leaf].slave + 1], counters_);
    }
    meter_.account(emit_s + dev.launch(counters_.kd_nodes_visited - nodes_before, dev.bin_kd_nodes_per_s));
    // Termination: between rounds every photon in flight is in the master's bins or binned for a
    // group's next round, which the group's last reply counted.
    std::fill(waiting_.begin(), waiting_.end(), 0);
    while (std::any_of(slave_bins_.begin(), slave_bins_.end(), [](const auto& b) { return !b.empty(); }) ||
           std::any_of(waiting_.begin(), waiting_.end(), [](std::uint64_t w) { return w > 0; })) {
      record.rounds += 1;
      if (RankTrace* trace = cell_.channel.trace()) trace->begin_round(record.rounds);
      master_round(record);
    }
    for (int g = 0; g < groups_.count(); ++g) cell_.channel.send(nullptr, 0, groups_.first(g), mpi_tag(kTagEndFrame));
  }

  // One round, the same for every group: each group with photons, binned here or in it, gets those
  // binned here in one message (counts per slave, then the photons in slave order; none at all for
  // a group that has only its own) and answers with one after one round inside it; the photons that
  // came up are routed into the bins.
  void master_round(FrameRecord& record) {
    const std::size_t pb = photon_bytes(cell_.format);
    std::vector<MPI_Request> receives, sends;
    std::vector<int> receive_group;
    for (int g = 0; g < groups_.count(); ++g) {
      std::size_t photons = 0;
      for (int s = groups_.first(g); s < groups_.first(g) + groups_.size(g); ++s)
        photons += slave_bins_[std::size_t(s)].size() / pb;
      photons += waiting_[std::size_t(g)];
      if (photons == 0) continue;
      const auto size = std::size_t(groups_.size(g));
      // A group's round bounces each of its photons once: each leaves at most once and stores at most
      // one hit a bounce.
      const std::size_t bound = sizeof(UpHeader) + size * sizeof(std::uint64_t) +
                                std::min(photons, std::size_t(cell_.machines)) * sizeof(SlaveRun) + photons * pb +
                                hits_capacity_bytes(cell_.plan, photons);
      up_buffers_[std::size_t(g)].reserve(bound);
      receives.push_back(
          cell_.channel.post_receive(up_buffers_[std::size_t(g)].data(), bound, groups_.first(g), mpi_tag(kTagUp)));
      receive_group.push_back(g);
    }
    for (int g : receive_group) {
      meter_.start();
      auto& message = down_buffers_[std::size_t(g)];
      message.clear();
      std::size_t photons = 0;
      for (int s = groups_.first(g); s < groups_.first(g) + groups_.size(g); ++s) {
        const auto count = std::uint32_t(slave_bins_[std::size_t(s)].size() / pb);
        append_bytes(message, &count, sizeof count);
        photons += count;
      }
      for (int s = groups_.first(g); s < groups_.first(g) + groups_.size(g); ++s) {
        auto& bin = slave_bins_[std::size_t(s)];
        message.insert(message.end(), bin.begin(), bin.end());
        bin.clear();
      }
      meter_.account(cell_.plan.costs.master_element_s * double(photons));
      record.photons_sent += photons;
      sends.push_back(cell_.channel.post_send(message.data(), message.size(), groups_.first(g), mpi_tag(kTagDown)));
    }
    for (std::size_t done = 0; done < receives.size(); ++done) {
      int index = 0;
      const ReceivedMessage m = cell_.channel.wait_any_receive(receives, &index);
      take_up(receive_group[std::size_t(index)], m.bytes, record);
    }
    cell_.channel.wait_sends(sends);
  }

  // A group's reply: its counts into the budget, its photons for other groups into their slaves'
  // bins (bytes as they came: the group master binned them by the ray their slave will unpack), its
  // hits into the map.
  void take_up(int g, std::size_t bytes, FrameRecord& record) {
    meter_.start();
    ReceiveBuffer& buffer = up_buffers_[std::size_t(g)];
    buffer.note_received(bytes);
    const std::uint8_t* at = buffer.data();
    UpHeader h;
    const auto size = std::size_t(groups_.size(g));
    if (bytes < sizeof h + size * sizeof(std::uint64_t)) throw std::runtime_error("group reply without its counts");
    std::memcpy(&h, at, sizeof h);
    at += sizeof h;
    record.budget.escaped += h.escaped;
    record.budget.absorbed += h.absorbed;
    record.budget.cut_at_limit += h.cut_at_limit;
    record.budget.numerical += h.numerical;
    record.photons_handed_between_slaves += h.handed;
    waiting_[std::size_t(g)] = h.waiting;
    for (std::size_t i = 0; i < size; ++i) {
      std::uint64_t left = 0;
      std::memcpy(&left, at + i * sizeof left, sizeof left);
      record.photons_left_partition[std::size_t(groups_.first(g)) - 1 + i] += left;
    }
    at += size * sizeof(std::uint64_t);
    const std::uint8_t* photons = at + h.runs * sizeof(SlaveRun);
    const std::size_t pb = photon_bytes(cell_.format);
    for (std::uint64_t r = 0; r < h.runs; ++r) {
      SlaveRun run;
      std::memcpy(&run, at + r * sizeof run, sizeof run);
      auto& bin = slave_bins_.at(run.slave);
      bin.insert(bin.end(), photons, photons + std::size_t(run.photons) * pb);
      photons += std::size_t(run.photons) * pb;
    }
    record.photons_returned += h.photons;
    const std::size_t hit_bytes_in = bytes - std::size_t(photons - buffer.data());
    const std::size_t before = photon_map_.size();
    const std::size_t arriving = hit_bytes_in / hit_bytes(cell_.format);
    if (before + arriving > photon_map_.capacity()) photon_map_.reserve(before + std::max(before, arriving));
    unpack_hits(photons, hit_bytes_in, cell_.format, photon_map_, counters_);
    const std::size_t hits = photon_map_.size() - before;
    record.hits_returned += hits;
    record.budget.hits_stored += hits;
    meter_.account(cell_.plan.costs.master_element_s * double(h.photons + hits));
  }

  // ---- group master ----

  // Serves the top master's rounds until the end of the frame: one round inside the group each.
  void group_master_frame() {
    for (;;) {
      const auto msg = cell_.channel.receive(down_buffer_.data(), down_buffer_.capacity(), 0, MPI_ANY_TAG);
      down_buffer_.note_received(msg.bytes);
      if (msg.tag == mpi_tag(kTagEndFrame)) break;
      take_down(msg.bytes);
      group_round();
      reply_up();
    }
    for (int i = 1; i < groups_.size(group_); ++i)
      cell_.channel.send(nullptr, 0, group_master_ + i, mpi_tag(kTagEndFrame));
  }

  void take_down(std::size_t bytes) {
    meter_.start();
    const std::size_t pb = photon_bytes(cell_.format), size = bins_.size();
    if (bytes < size * sizeof(std::uint32_t)) throw std::runtime_error("group photons without their counts");
    const std::uint8_t* photons = down_buffer_.data() + size * sizeof(std::uint32_t);
    std::size_t total = 0;
    for (std::size_t i = 0; i < size; ++i) {
      std::uint32_t count = 0;
      std::memcpy(&count, down_buffer_.data() + i * sizeof count, sizeof count);
      bins_[i].insert(bins_[i].end(), photons, photons + std::size_t(count) * pb);
      photons += std::size_t(count) * pb;
      total += count;
    }
    meter_.account(cell_.plan.costs.slave_element_s * double(total));
  }

  // One round inside the group: every slave with photons gets them; the group master bounces its
  // own meanwhile, then re-bins every slave's returns as they arrive.
  void group_round() {
    const std::size_t pb = photon_bytes(cell_.format);
    current_.swap(bins_);
    for (auto& b : bins_) b.clear();
    std::vector<MPI_Request> receives, sends;
    std::vector<std::size_t> receive_slave;
    for (std::size_t i = 1; i < current_.size(); ++i) {
      const std::size_t sent = current_[i].size() / pb;
      if (sent == 0) continue;
      bounced_buffers_[i].reserve(sent * pb);
      hit_buffers_[i].reserve(hits_capacity_bytes(cell_.plan, sent));
      receives.push_back(cell_.channel.post_receive(bounced_buffers_[i].data(), sent * pb, group_master_ + int(i),
                                                    mpi_tag(kTagBounced)));
      receive_slave.push_back(i);
      receives.push_back(cell_.channel.post_receive(hit_buffers_[i].data(), hits_capacity_bytes(cell_.plan, sent),
                                                    group_master_ + int(i), mpi_tag(kTagHits)));
      receive_slave.push_back(i);
    }
    for (std::size_t i = 1; i < current_.size(); ++i)
      if (!current_[i].empty())
        sends.push_back(cell_.channel.post_send(current_[i].data(), current_[i].size(), group_master_ + int(i),
                                                mpi_tag(kTagPhotons)));
    if (!current_[0].empty()) bounce_own();
    for (std::size_t done = 0; done < receives.size(); ++done) {
      int index = 0;
      const ReceivedMessage m = cell_.channel.wait_any_receive(receives, &index);
      const std::size_t i = receive_slave[std::size_t(index)];
      if (m.tag == mpi_tag(kTagBounced)) {
        take_bounced(i, m.bytes);
      } else {
        take_hits(i, m.bytes);
      }
    }
    cell_.channel.wait_sends(sends);
  }

  // The group master's own photons, bounced where they are: the photons that leave its leaf are
  // re-binned without a trip over the network, its hits join the group's.
  void bounce_own() {
    const auto& dev = cell_.plan.physical.slave_device;
    meter_.start();
    const double bounce_s = bounce(current_[0].data(), current_[0].size());
    left_[0] += batch_.left.size();
    const std::uint64_t nodes_before = counters_.kd_nodes_visited;
    for (const Photon& p : batch_.left) route(p);
    add_report(batch_.report);
    pack_hits(batch_.hits.data(), batch_.stored, cell_.format, group_hits_, counters_);
    meter_.account(
        bounce_s + dev.to_device(current_[0].size()) +
        dev.to_host(batch_.left.size() * photon_bytes(cell_.format) + batch_.stored * hit_bytes(cell_.format)) +
        dev.launch(counters_.kd_nodes_visited - nodes_before, dev.bin_kd_nodes_per_s) +
        cell_.plan.costs.slave_element_s * double(batch_.left.size()));
  }

  void take_bounced(std::size_t i, std::size_t bytes) {
    const auto& dev = cell_.plan.physical.slave_device;
    meter_.start();
    bounced_buffers_[i].note_received(bytes);
    const std::uint64_t nodes_before = counters_.kd_nodes_visited;
    std::size_t returned = 0;
    for_each_photon(bounced_buffers_[i].data(), bytes, cell_.format, counters_, [&](const Photon& p) {
      route(p);
      ++returned;
    });
    left_[i] += returned;
    meter_.account(dev.launch(counters_.kd_nodes_visited - nodes_before, dev.bin_kd_nodes_per_s) +
                   cell_.plan.costs.slave_element_s * double(returned));
  }

  void add_report(const SlaveRoundReport& report) {
    up_.absorbed += report.absorbed;
    up_.cut_at_limit += report.cut_at_limit;
    up_.numerical += report.numerical;
  }

  // A slave's round report and the hits behind it, into the group's counts and hits.
  void take_hits(std::size_t i, std::size_t bytes) {
    meter_.start();
    hit_buffers_[i].note_received(bytes);
    SlaveRoundReport report;
    if (bytes < sizeof report) throw std::runtime_error("hit message without its round report");
    std::memcpy(&report, hit_buffers_[i].data(), sizeof report);
    add_report(report);
    append_bytes(group_hits_, hit_buffers_[i].data() + sizeof report, bytes - sizeof report);
    meter_.account(cell_.plan.costs.slave_element_s * double((bytes - sizeof report) / hit_bytes(cell_.format)));
  }

  // Into the bin of the slave owning the next leaf along the photon's ray when it is in the group,
  // else up to the top master; or escaped.
  void route(const Photon& p) {
    const LeafEntry e = entered_leaf(scene_.partition, p, false, cell_.format, counters_);
    if (e.leaf == kNoLeaf) {
      up_.escaped += 1;
      return;
    }
    const int slave = int(scene_.partition.leaves[e.leaf].slave) + 1;
    if (groups_.of(slave) == group_) {
      pack_photons(&p, 1, cell_.format, bins_[std::size_t(slave - group_master_)], counters_);
      up_.handed += 1;
    } else {
      pack_photons(&p, 1, cell_.format, up_bins_[slave], counters_);
    }
  }

  void reply_up() {
    meter_.start();
    const std::size_t pb = photon_bytes(cell_.format);
    up_.runs = up_bins_.size();
    up_.photons = 0;
    for (const auto& [slave, bytes] : up_bins_) up_.photons += bytes.size() / pb;
    up_.hits = group_hits_.size() / hit_bytes(cell_.format);
    up_.waiting = 0;
    for (const auto& b : bins_) up_.waiting += b.size() / pb;
    up_message_.clear();
    append_bytes(up_message_, &up_, sizeof up_);
    append_bytes(up_message_, left_.data(), left_.size() * sizeof(std::uint64_t));
    for (const auto& [slave, bytes] : up_bins_) {
      const SlaveRun run{std::uint32_t(slave), std::uint32_t(bytes.size() / pb)};
      append_bytes(up_message_, &run, sizeof run);
    }
    for (const auto& [slave, bytes] : up_bins_) up_message_.insert(up_message_.end(), bytes.begin(), bytes.end());
    up_message_.insert(up_message_.end(), group_hits_.begin(), group_hits_.end());
    meter_.account(cell_.plan.costs.slave_element_s * double(up_.photons + up_.hits));
    cell_.channel.send(up_message_.data(), up_message_.size(), 0, mpi_tag(kTagUp));
    up_ = UpHeader{};
    up_bins_.clear();
    group_hits_.clear();
    std::fill(left_.begin(), left_.end(), 0);
  }

  // ---- slave (and the group master's own leaf) ----

  // Unpacks and bounces `bytes` of packed photons against this rank's share into batch_; returns
  // the modelled seconds of the bounce.
  double bounce(const std::uint8_t* data, std::size_t bytes) {
    const auto& dev = cell_.plan.physical.slave_device;
    in_photons_.clear();
    unpack_photons(data, bytes, cell_.format, in_photons_, counters_);
    bouncer_->bounce(in_photons_, batch_, counters_);
    return dev.launch(batch_.bvh_nodes, dev.bounce_bvh_nodes_per_s) +
           cell_.plan.costs.slave_element_s * double(in_photons_.size() + batch_.stored);
  }

  void slave_frame() {
    const auto& dev = cell_.plan.physical.slave_device;
    for (;;) {
      const auto msg =
          cell_.channel.receive(receive_buffer_.data(), receive_buffer_.capacity(), group_master_, MPI_ANY_TAG);
      receive_buffer_.note_received(msg.bytes);
      if (msg.tag == mpi_tag(kTagEndFrame)) return;
      meter_.start();
      const double bounce_s = bounce(receive_buffer_.data(), msg.bytes);
      out_photons_.clear();
      pack_photons(batch_.left.data(), batch_.left.size(), cell_.format, out_photons_, counters_);
      out_hits_.resize(sizeof batch_.report);
      std::memcpy(out_hits_.data(), &batch_.report, sizeof batch_.report);
      pack_hits(batch_.hits.data(), batch_.stored, cell_.format, out_hits_, counters_);
      meter_.account(bounce_s + dev.to_device(msg.bytes) + dev.to_host(out_photons_.size() + out_hits_.size()) +
                     cell_.plan.costs.slave_element_s * double(batch_.left.size()));
      cell_.channel.send(out_photons_.data(), out_photons_.size(), group_master_, mpi_tag(kTagBounced));
      cell_.channel.send(out_hits_.data(), out_hits_.size(), group_master_, mpi_tag(kTagHits));
    }
  }

  const DesignContext cell_;
  HierarchyGroups groups_;
  WorkCounters counters_;
  std::unique_ptr<MovingObjects> motion_;  // the scene's moving spheres

  // Top master.
  kernels::Backend master_backend_ = kernels::Backend::CpuTwin;
  PartitionedScene scene_;  // the top master: all of it; a group master: the k-d tree only
  kernels::PhotonStreams streams_;
  std::vector<Photon> emitted_;
  std::vector<Hit> photon_map_;
  std::vector<std::vector<std::uint8_t>> slave_bins_;    // per slave (index 0 unused): packed photons
  std::vector<std::vector<std::uint8_t>> down_buffers_;  // per group
  std::vector<ReceiveBuffer> up_buffers_;                // per group
  std::vector<std::uint64_t> waiting_;                   // per group: photons binned for its next round

  // Group master (index i: the group's slave group_master_ + i, 0 the group master itself).
  int group_ = 0, group_master_ = 0;
  ReceiveBuffer down_buffer_;
  std::vector<std::vector<std::uint8_t>> bins_, current_;  // packed photons: the next round's, this round's
  std::vector<ReceiveBuffer> bounced_buffers_, hit_buffers_;
  std::map<int, std::vector<std::uint8_t>> up_bins_;  // photons for other groups, by slave
  std::vector<std::uint8_t> group_hits_, up_message_;
  std::vector<std::uint64_t> left_;  // photons that left each slave's leaf this round
  UpHeader up_;

  // Slave.
  std::unique_ptr<LeafBouncer> bouncer_;
  ReceiveBuffer receive_buffer_;
  std::vector<Photon> in_photons_;
  BounceBatch batch_;
  std::vector<std::uint8_t> out_photons_, out_hits_;
};

}  // namespace

std::unique_ptr<Design> hierarchical(const DesignContext& cell) { return std::make_unique<Hierarchical>(cell); }

}  // namespace gisim::designs

#endif  // GISIM_DESIGN_FACTS_ONLY
