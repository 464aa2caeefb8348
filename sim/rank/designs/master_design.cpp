#include "rank/designs/master_design.hpp"

#include "rank/partition_handout.hpp"

#include <cstring>
#include <stdexcept>
#include <string>
#include <utility>

namespace gisim {

MasterDesign::MasterDesign(const DesignContext& cell, int first_tag)
    : channel_(cell.channel),
      slaves_(std::size_t(cell.machines)),
      plan_(cell.plan),
      photons_(cell.photons),
      first_tag_(first_tag),
      format_(cell.format) {
  rank_ = cell.rank;
  if (rank_ == 0) {
    master_backend_ = cell.backend();
    PartitionedScene handed = hand_out_partition(plan_, channel_, slaves_, photons_);
    scene_ = std::move(handed.scene);
    partition_ = std::move(handed.partition);
    lights_ = std::move(handed.lights);
    pending_.resize(slaves_ + 1);
    next_.resize(slaves_ + 1);
    send_buffers_.resize(slaves_ + 1);
    bounced_buffers_.resize(slaves_ + 1);
    hit_buffers_.resize(slaves_ + 1);
  } else {
    bouncer_ = std::make_unique<LeafBouncer>(plan_, receive_partition(channel_), cell.backend());
    // The master may send one slave every photon of a frame in one round; only what it sends is held.
    receive_buffer_.reserve(std::size_t(photons_) * photon_bytes(format_));
  }
  motion_ = std::make_unique<MovingObjects>(plan_, channel_, rank_ == 0 ? &scene_ : nullptr, &partition_,
                                            bouncer_ ? &bouncer_->share() : nullptr);
}

std::size_t MasterDesign::memory_bytes() const {
  std::size_t b = (bouncer_ ? bouncer_->memory_bytes() : 0) + receive_buffer_.held_bytes() + held_bytes(out_photons_) +
                  held_bytes(out_hits_) + held_bytes(in_photons_) + held_bytes(batch_.left) + held_bytes(batch_.hits);
  b += held_bytes(scene_.triangles) + held_bytes(scene_.spheres) + held_bytes(partition_.nodes) +
       held_bytes(partition_.leaves) + held_bytes(partition_.leaf_primitives) + held_bytes(emitted_) +
       held_bytes(emitted_streams_.floats) + held_bytes(photon_map_);
  b += motion_->memory_bytes();
  for (const auto& v : send_buffers_) b += held_bytes(v);
  // The bins are kept across rounds and frames (master_frame), so they are held memory too.
  for (const Bins* bins : {&pending_, &next_})
    for (const auto& v : *bins) b += held_bytes(v);
  for (const auto* buffers : {&bounced_buffers_, &hit_buffers_})
    for (const auto& v : *buffers) b += v.held_bytes();
  return b;
}

std::string MasterDesign::conservation_failure(const FrameRecord& record) const {
  return photon_budget_failure(record.budget);
}

void MasterDesign::run_frame(int frame, FrameRecord& record) {
  motion_->begin_frame(frame, bouncer_.get(), &record, meter_);
  if (rank_ == 0) {
    master_frame(frame, record);
  } else {
    slave_frame(frame);
  }
}

void MasterDesign::bin(const Photon& p, bool fresh, Bins& pending, PhotonBudget& budget) {
  // By the ray the slave will unpack: binned by the float ray, a compact photon whose decoded ray
  // meets the scene but whose float ray does not was counted escaped, never sent (hits lost), and
  // one whose decoded ray misses its leaf came back for another round.
  const LeafEntry e = leaf_entered_on_arrival(partition_.view(), p, fresh, format_, &counters_);
  if (e.leaf == kNoLeaf) {
    budget.escaped += 1;
    return;
  }
  pending[std::size_t(partition_.leaves[e.leaf].slave) + 1].push_back(p);
}

const std::vector<std::uint8_t>& MasterDesign::pack_for(std::size_t s, const Bins& pending, FrameRecord& record) {
  meter_.start();
  send_buffers_[s].clear();
  pack_photons(pending[s].data(), pending[s].size(), format_, send_buffers_[s], counters_);
  meter_.account(plan_.costs.master_element_s * double(pending[s].size()));
  record.photons_sent += pending[s].size();
  return send_buffers_[s];
}

std::pair<std::size_t, std::size_t> MasterDesign::ready_replies(std::size_t s, std::size_t sent) {
  const std::pair<std::size_t, std::size_t> bytes{sent * photon_bytes(format_), hits_capacity_bytes(plan_, sent)};
  bounced_buffers_[s].reserve(bytes.first);
  hit_buffers_[s].reserve(bytes.second);
  return bytes;
}

void MasterDesign::take_bounced(int slave, std::size_t bytes, Bins& next, FrameRecord& record) {
  meter_.start();
  bounced_buffers_[std::size_t(slave)].note_received(bytes);
  // Binned straight from the wire: a vector per reply paid its growth and the first touch of its
  // pages on every message under MPICH, many times the unpacking itself (results/fidelity/README.md).
  const std::uint64_t nodes_before = counters_.kd_nodes_visited;
  std::size_t returned = 0;
  for_each_photon(bounced_buffers_[std::size_t(slave)].data(), bytes, format_, counters_, [&](const Photon& p) {
    bin(p, false, next, record.budget);
    ++returned;
  });
  record.photons_returned += returned;
  record.photons_left_partition[std::size_t(slave) - 1] += returned;
  const auto& dev = plan_.physical.master_device;
  meter_.account(dev.launch(counters_.kd_nodes_visited - nodes_before, dev.bin_kd_nodes_per_s) +
                 plan_.costs.master_element_s * double(returned));
}

void MasterDesign::take_hits(int slave, std::size_t bytes, FrameRecord& record) {
  meter_.start();
  hit_buffers_[std::size_t(slave)].note_received(bytes);
  const std::uint8_t* data = hit_buffers_[std::size_t(slave)].data();
  SlaveRoundReport report;
  if (bytes < sizeof report) throw std::runtime_error("hit message without its round report");
  std::memcpy(&report, data, sizeof report);
  record.budget.absorbed += report.absorbed;
  record.budget.cut_at_limit += report.cut_at_limit;
  record.budget.numerical += report.numerical;
  // Straight into the map (unpack_hits appends): no vector of its own per message. Grown as a range
  // insert grows it, so the map holds no more than when the hits came through a vector of their own.
  const std::size_t before = photon_map_.size();
  const std::size_t arriving = (bytes - sizeof report) / hit_bytes(format_);
  if (before + arriving > photon_map_.capacity()) photon_map_.reserve(before + std::max(before, arriving));
  unpack_hits(data + sizeof report, bytes - sizeof report, format_, photon_map_, counters_);
  const std::size_t hits = photon_map_.size() - before;
  record.hits_returned += hits;
  record.budget.hits_stored += hits;
  meter_.account(plan_.costs.master_element_s * double(hits));
}

void MasterDesign::master_frame(int frame, FrameRecord& record) {
  const auto& dev = plan_.physical.master_device;
  record.photons_left_partition.assign(slaves_, 0);
  photon_map_.clear();

  meter_.start();
  kernels::emit_photons(master_backend_, lights_, plan_.physical.seed, std::uint32_t(frame), 0, std::uint32_t(photons_),
                        emitted_streams_, counters_);
  emitted_streams_.to_photons(emitted_);
  record.budget.emitted = emitted_.size();
  // The bins are kept across rounds and frames: fresh ones paid their growth and the first touch of
  // their pages every round under MPICH.
  for (auto& b : pending_) b.clear();
  const std::uint64_t nodes_before = counters_.kd_nodes_visited;
  for (const Photon& p : emitted_) bin(p, true, pending_, record.budget);
  meter_.account(dev.launch(emitted_.size(), dev.emit_photons_per_s) +
                 dev.launch(counters_.kd_nodes_visited - nodes_before, dev.bin_kd_nodes_per_s));
  // Termination: the master holds every photon in flight, so the frame ends when its bins are empty.
  for (;;) {
    bool any = false;
    for (const auto& p : pending_) any |= !p.empty();
    if (!any) break;
    record.rounds += 1;
    if (RankTrace* trace = channel_.trace()) trace->begin_round(record.rounds);
    for (auto& b : next_) b.clear();
    exchange_round(pending_, next_, record);
    pending_.swap(next_);
  }
  for (std::size_t s = 1; s <= slaves_; ++s) channel_.send(nullptr, 0, int(s), mpi_tag(kTagPhysicalEndFrame));
}

void MasterDesign::slave_frame(int frame) {
  const auto& dev = plan_.physical.slave_device;
  meter_.start();
  meter_.account(bouncer_->begin_frame(frame, counters_));
  for (;;) {
    const auto msg = channel_.receive(receive_buffer_.data(), receive_buffer_.capacity(), 0, MPI_ANY_TAG);
    receive_buffer_.note_received(msg.bytes);
    if (msg.tag == mpi_tag(kTagPhysicalEndFrame)) return;
    meter_.start();
    in_photons_.clear();
    unpack_photons(receive_buffer_.data(), msg.bytes, format_, in_photons_, counters_);
    bouncer_->bounce(in_photons_, batch_, counters_);
    out_photons_.clear();
    pack_photons(batch_.left.data(), batch_.left.size(), format_, out_photons_, counters_);
    // The report, then the packed hits behind it in the same message.
    out_hits_.resize(sizeof batch_.report);
    std::memcpy(out_hits_.data(), &batch_.report, sizeof batch_.report);
    pack_hits(batch_.hits.data(), batch_.stored, format_, out_hits_, counters_);
    meter_.account(dev.to_device(msg.bytes) + dev.launch(batch_.bvh_nodes, dev.bounce_bvh_nodes_per_s) +
                   dev.to_host(out_photons_.size() + out_hits_.size()) +
                   plan_.costs.slave_element_s * double(in_photons_.size() + batch_.left.size() + batch_.stored));
    channel_.send(out_photons_.data(), out_photons_.size(), 0, mpi_tag(kTagPhysicalBounced));
    channel_.send(out_hits_.data(), out_hits_.size(), 0, mpi_tag(kTagPhysicalHits));
  }
}

}  // namespace gisim
