#include "physical_cycle.hpp"

#include "scene_loader.hpp"

#include <algorithm>
#include <cfloat>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>

namespace gisim {

namespace {

WireFormat wire_format_of(const std::string& name) { return name == "compact" ? WireFormat::Compact : WireFormat::Float; }

template <class T, class Allocator>
std::size_t vector_bytes(const std::vector<T, Allocator>& v) {
  return v.capacity() * sizeof(T);
}

// Makes a receive buffer hold at least `bytes`. Grown, never shrunk: growing a byte vector writes
// zeros over the new part, and the round sizes go up and down every frame.
void reserve_receive(std::vector<std::uint8_t>& buffer, std::size_t bytes) {
  if (buffer.size() < bytes) buffer.resize(bytes);
}

std::string mib(double bytes) { return std::to_string(bytes / (1024.0 * 1024.0)) + " MiB"; }

}  // namespace

PhysicalCycle::PhysicalCycle(const RunPlan& plan, Channel& channel, int machines, std::int64_t photons)
    : plan_(plan), channel_(channel), machines_(machines), photons_(photons),
      format_(wire_format_of(plan.physical.wire_format)) {
  int rank = 0;
  MPI_Comm_rank(channel.comm(), &rank);
  if (rank == 0) {
    distribute_partition();
  } else {
    receive_partition();
  }
}

void PhysicalCycle::distribute_partition() {
  scene_ = load_scene(plan_.physical.scene_file);
  PartitionOptions options;
  options.leaf_count = std::uint32_t(machines_);
  options.slave_count = std::uint32_t(machines_);
  partition_ = build_partition(scene_, options);
  lights_ = build_light_table(scene_.lights, std::uint32_t(photons_));
  const auto materials = flatten_materials(scene_.materials);
  for (int s = 0; s < machines_; ++s) {
    const SlaveScene slave = extract_slave_scene(scene_, partition_, std::uint32_t(s));
    SlavePartition share;
    share.leaf_box = partition_.leaves[partition_.leaves_of_slave(std::uint32_t(s)).at(0)].box;
    share.triangles = slave.scene.triangles;
    share.spheres = slave.scene.spheres;
    share.materials = materials;
    const std::vector<std::uint8_t> message = encode_partition(share);
    // The limit is checked here, before anything is sent, against what the slave will hold: its
    // share, a BVH of at most one node (every node has two children or more) and one packed copy per
    // primitive, and its photon buffers.
    const double needed = double(share.bytes()) +
                          double(share.triangles.size() + share.spheres.size()) *
                              (sizeof(BvhNode) + sizeof(PackedPrim) + sizeof(std::uint32_t)) +
                          double(photons_) * double(photon_bytes(format_) * 2 + sizeof(Photon) * 2) +
                          double(hits_capacity_bytes(std::size_t(photons_)));
    if (plan_.physical.memory_limit_bytes > 0 && needed > plan_.physical.memory_limit_bytes)
      throw std::runtime_error(plan_.physical.memory_limit_source + ": slave " + std::to_string(s + 1) + " needs " +
                               mib(needed) + " (its " + std::to_string(share.triangles.size()) + " triangles and " +
                               std::to_string(share.spheres.size()) +
                               " spheres, their BVH and photon buffers), more than the limit of " +
                               mib(plan_.physical.memory_limit_bytes) + " per rank");
    const std::uint64_t size = message.size();
    channel_.send(&size, sizeof size, s + 1, kTagPartition);
    channel_.send(message.data(), message.size(), s + 1, kTagPartition);
  }
  send_buffers_.resize(std::size_t(machines_) + 1);
  bounced_buffers_.resize(std::size_t(machines_) + 1);
  hit_buffers_.resize(std::size_t(machines_) + 1);
}

void PhysicalCycle::receive_partition() {
  // Size first, then the share: no probing (see channel.hpp).
  std::uint64_t size = 0;
  channel_.receive(&size, sizeof size, 0, kTagPartition);
  std::vector<std::uint8_t> message(size);
  channel_.receive(message.data(), message.size(), 0, kTagPartition);
  share_ = decode_partition(message);
  receive_buffer_.resize(std::size_t(photons_) * photon_bytes(format_));
}

std::size_t PhysicalCycle::hits_capacity_bytes(std::size_t photons) const {
  return sizeof(SlaveRoundReport) + photons * std::size_t(plan_.cycle.bounce_limit) * hit_bytes(format_);
}

std::size_t PhysicalCycle::memory_bytes() const {
  std::size_t b = share_.bytes() + vector_bytes(bvh_.nodes) + vector_bytes(bvh_.prim_ids) + vector_bytes(bvh_.prims) +
                  vector_bytes(receive_buffer_) + vector_bytes(out_photons_) + vector_bytes(out_hits_) +
                  vector_bytes(in_photons_) + vector_bytes(returned_) + vector_bytes(hits_);
  b += vector_bytes(scene_.triangles) + vector_bytes(scene_.spheres) + vector_bytes(partition_.nodes) +
       vector_bytes(partition_.leaves) + vector_bytes(partition_.leaf_primitives) + vector_bytes(emitted_) +
       vector_bytes(photon_map_);
  for (const auto* buffers : {&send_buffers_, &bounced_buffers_, &hit_buffers_})
    for (const auto& v : *buffers) b += vector_bytes(v);
  return b;
}

void PhysicalCycle::bin(const Photon& p, bool fresh, std::vector<std::vector<Photon>>& pending, PhotonBudget& budget) {
  const KdTreeView tree = partition_.view();
  const Ray ray{p.origin, p.direction};
  const LeafEntry e = fresh ? first_leaf(tree, ray, &counters_) : next_leaf(tree, ray, p.t_min, &counters_);
  if (e.leaf == kNoLeaf) {
    budget.escaped += 1;
    return;
  }
  pending[std::size_t(partition_.leaves[e.leaf].slave) + 1].push_back(p);
}

void PhysicalCycle::process_bounced(int slave, const std::uint8_t* data, std::size_t bytes,
                                    std::vector<std::vector<Photon>>& next, FrameRecord& record) {
  meter_.start();
  std::vector<Photon> back;  // unpack_* and pack_* append
  unpack_photons(data, bytes, format_, back, counters_);
  const std::uint64_t nodes_before = counters_.kd_nodes_visited;
  for (const Photon& p : back) bin(p, false, next, record.budget);
  record.photons_returned += back.size();
  record.photons_left_partition[std::size_t(slave) - 1] += back.size();
  const auto& dev = plan_.physical.master_device;
  meter_.account(dev.launch(counters_.kd_nodes_visited - nodes_before, dev.bin_node_rate) +
                 plan_.costs.master_element_s * double(back.size()));
}

void PhysicalCycle::process_hits(const std::uint8_t* data, std::size_t bytes, FrameRecord& record) {
  meter_.start();
  SlaveRoundReport report;
  if (bytes < sizeof report) throw std::runtime_error("hit message without its round report");
  std::memcpy(&report, data, sizeof report);
  record.budget.absorbed += report.absorbed;
  record.budget.cut_at_limit += report.cut_at_limit;
  record.budget.numerical += report.numerical;
  std::vector<Hit> hits;
  unpack_hits(data + sizeof report, bytes - sizeof report, format_, hits, counters_);
  photon_map_.insert(photon_map_.end(), hits.begin(), hits.end());
  record.hits_returned += hits.size();
  record.budget.hits_stored += hits.size();
  meter_.account(plan_.costs.master_element_s * double(hits.size()));
}

void PhysicalCycle::master_frame(int frame, FrameRecord& record) {
  const auto& dev = plan_.physical.master_device;
  const std::size_t slaves = std::size_t(machines_);
  record.photons_left_partition.assign(slaves, 0);
  photon_map_.clear();

  meter_.start();
  emitted_.clear();
  emit_photons(lights_, plan_.physical.seed, std::uint32_t(frame), 0, std::uint32_t(photons_), emitted_, counters_);
  record.budget.emitted = emitted_.size();
  std::vector<std::vector<Photon>> pending(slaves + 1);
  const std::uint64_t nodes_before = counters_.kd_nodes_visited;
  for (const Photon& p : emitted_) bin(p, true, pending, record.budget);
  meter_.account(dev.launch(emitted_.size(), dev.emit_rate) +
                 dev.launch(counters_.kd_nodes_visited - nodes_before, dev.bin_node_rate));

  const std::size_t pb = photon_bytes(format_);
  const bool async = plan_.cycle.variant == "async";
  // The largest replies slave s can send for `sent` photons (bounced photons, then the hit report),
  // with its receive buffers made that large.
  auto ready_replies = [&](std::size_t s, std::size_t sent) {
    const std::pair<std::size_t, std::size_t> bytes{sent * pb, hits_capacity_bytes(sent)};
    reserve_receive(bounced_buffers_[s], bytes.first);
    reserve_receive(hit_buffers_[s], bytes.second);
    return bytes;
  };
  for (;;) {
    bool any = false;
    for (const auto& p : pending) any |= !p.empty();
    if (!any) break;
    record.rounds += 1;
    std::vector<std::vector<Photon>> next(slaves + 1);
    std::vector<MPI_Request> receives, sends;
    std::vector<int> receive_slave;
    if (async) {
      // Every receive is posted before any send, so replies are taken in the order they arrive.
      for (std::size_t s = 1; s <= slaves; ++s) {
        if (pending[s].empty()) continue;
        const auto [bounced_bytes, hits_bytes] = ready_replies(s, pending[s].size());
        receives.push_back(
            channel_.post_receive(bounced_buffers_[s].data(), bounced_bytes, int(s), kTagPhysicalBounced));
        receive_slave.push_back(int(s));
        receives.push_back(channel_.post_receive(hit_buffers_[s].data(), hits_bytes, int(s), kTagPhysicalHits));
        receive_slave.push_back(int(s));
      }
    }
    for (std::size_t s = 1; s <= slaves; ++s) {
      if (pending[s].empty()) continue;
      meter_.start();
      send_buffers_[s].clear();
      pack_photons(pending[s].data(), pending[s].size(), format_, send_buffers_[s], counters_);
      meter_.account(plan_.costs.master_element_s * double(pending[s].size()));
      record.photons_sent += pending[s].size();
      if (async) {
        sends.push_back(channel_.post_send(send_buffers_[s].data(), send_buffers_[s].size(), int(s), kTagPhysicalPhotons));
      } else {
        channel_.send(send_buffers_[s].data(), send_buffers_[s].size(), int(s), kTagPhysicalPhotons);
      }
    }
    if (async) {
      for (std::size_t done = 0; done < receives.size(); ++done) {
        int index = 0;
        const ReceivedMessage m = channel_.wait_any_receive(receives, &index);
        const int s = receive_slave[std::size_t(index)];
        if (m.tag == kTagPhysicalBounced) {
          process_bounced(s, bounced_buffers_[std::size_t(s)].data(), m.bytes, next, record);
        } else {
          process_hits(hit_buffers_[std::size_t(s)].data(), m.bytes, record);
        }
      }
      channel_.wait_sends(sends);
    } else {
      for (std::size_t s = 1; s <= slaves; ++s) {
        if (pending[s].empty()) continue;
        const auto [bounced_bytes, hits_bytes] = ready_replies(s, pending[s].size());
        const auto b = channel_.receive(bounced_buffers_[s].data(), bounced_bytes, int(s), kTagPhysicalBounced);
        process_bounced(int(s), bounced_buffers_[s].data(), b.bytes, next, record);
        const auto h = channel_.receive(hit_buffers_[s].data(), hits_bytes, int(s), kTagPhysicalHits);
        process_hits(hit_buffers_[s].data(), h.bytes, record);
      }
    }
    pending.swap(next);
  }
  for (std::size_t s = 1; s <= slaves; ++s) channel_.send(nullptr, 0, int(s), kTagPhysicalEndFrame);

  // Nothing is lost (design principle 6): every emitted photon reached exactly one terminal state.
  const PhotonBudget& b = record.budget;
  if (b.terminated() != b.emitted)
    throw std::runtime_error("frame " + std::to_string(frame) + " lost photons: emitted " + std::to_string(b.emitted) +
                             " but escaped " + std::to_string(b.escaped) + " + absorbed " + std::to_string(b.absorbed) +
                             " + cut at the bounce limit " + std::to_string(b.cut_at_limit) + " + numerical " +
                             std::to_string(b.numerical) + " = " + std::to_string(b.terminated()));
  const auto& c = channel_.counters();
  record.master_messages_sent = c.messages_sent;
  record.master_messages_received = c.messages_received;
  record.master_bytes_sent = c.bytes_sent;
  record.master_bytes_received = c.bytes_received;
  record.link_bytes.assign(c.bytes_with_peer.begin() + 1, c.bytes_with_peer.end());
}

void PhysicalCycle::slave_frame(int frame) {
  const auto& dev = plan_.physical.slave_device;
  const GeometryView geometry{share_.triangles.data(), std::uint32_t(share_.triangles.size()), share_.spheres.data(),
                              std::uint32_t(share_.spheres.size())};
  // The paper rebuilds the BVH every frame (section 3.2.2, HLBVH), so the build is charged per frame.
  meter_.start();
  bvh_ = build_lbvh_all(geometry, counters_);
  meter_.account(dev.launch(share_.triangles.size() + share_.spheres.size(), dev.bvh_build_rate));
  const LeafView leaf{share_.leaf_box, bvh_.view()};
  const SceneView scene{geometry, share_.materials.data(), std::uint32_t(share_.materials.size())};
  const BounceParams params{plan_.physical.seed, std::uint32_t(frame), std::uint32_t(plan_.cycle.bounce_limit)};
  for (;;) {
    const auto msg = channel_.receive(receive_buffer_.data(), receive_buffer_.size(), 0, MPI_ANY_TAG);
    if (msg.tag == kTagPhysicalEndFrame) return;
    meter_.start();
    in_photons_.clear();
    unpack_photons(receive_buffer_.data(), msg.bytes, format_, in_photons_, counters_);
    const std::uint64_t nodes_before = counters_.bvh_nodes_visited;
    returned_.clear();
    // Grown, never shrunk: re-initialising the slots every round costs more than bouncing.
    const std::size_t slots = in_photons_.size() * std::size_t(plan_.cycle.bounce_limit);
    if (hits_.size() < slots) hits_.resize(slots);
    std::size_t stored = 0;
    SlaveRoundReport report;
    for (Photon& p : in_photons_) {
      const std::uint32_t room = std::uint32_t(hits_.size() - stored);
      const BounceResult r = bounce_photon(p, leaf, scene, params, hits_.data() + stored, room, counters_);
      stored += r.hits_written;
      switch (r.outcome) {
        case BounceOutcome::LeftLeaf:
          // Test hook: a lossy slave, so that the master's conservation check is seen to fail.
          if (plan_.physical.test_drop_every > 0 && ++returned_count_ % std::uint64_t(plan_.physical.test_drop_every) == 0)
            break;
          returned_.push_back(p);
          break;
        case BounceOutcome::Absorbed:
          (p.flags & kPhotonFlagNumericalError) ? report.numerical++ : report.absorbed++;
          break;
        case BounceOutcome::CutAtLimit:
          report.cut_at_limit++;
          break;
        case BounceOutcome::Escaped:
        case BounceOutcome::HitBufferFull:
          throw std::logic_error("bounce: outcome impossible inside a leaf with a full hit budget");
      }
    }
    out_photons_.clear();
    pack_photons(returned_.data(), returned_.size(), format_, out_photons_, counters_);
    // The report, then the packed hits behind it in the same message.
    out_hits_.resize(sizeof report);
    std::memcpy(out_hits_.data(), &report, sizeof report);
    pack_hits(hits_.data(), stored, format_, out_hits_, counters_);
    const std::uint64_t nodes = counters_.bvh_nodes_visited - nodes_before;
    meter_.account(dev.to_device(msg.bytes) + dev.launch(nodes, dev.bounce_node_rate) +
                   dev.to_host(out_photons_.size() + out_hits_.size()) +
                   plan_.costs.slave_element_s * double(in_photons_.size() + returned_.size() + stored));
    channel_.send(out_photons_.data(), out_photons_.size(), 0, kTagPhysicalBounced);
    channel_.send(out_hits_.data(), out_hits_.size(), 0, kTagPhysicalHits);
  }
}

}  // namespace gisim
