#include "rank/traffic/sampled_blocking_master.hpp"

#include "rank/partition_handout.hpp"
#include "rank/traffic/sampled_traffic.hpp"

#include "wire_format.hpp"

#include <cstring>
#include <string>

namespace gisim {

namespace {

enum SampledTag : int {
  kTagSampledSetup = 21,     // master -> slave, before the first frame: the slave's BVH build seconds
  kTagSampledPhotons = 22,   // master -> slave: a photon message of the full count's size
  kTagSampledEndFrame = 23,  // master -> slave, no payload
  kTagSampledBounced = 24,   // slave -> master
  kTagSampledHits = 25,      // slave -> master
};

// What a photon message tells its slave (its first bytes; the rest is padding of the right size).
struct StepOrder {
  double compute_s = 0;
  std::uint64_t bounced_bytes = 0;
  std::uint64_t hits_bytes = 0;
};
static_assert(sizeof(StepOrder) <= kCompactPhotonBytes, "a one-photon message must hold the order");

// Grown, never shrunk (the round sizes go up and down every frame).
void reserve(std::vector<std::uint8_t>& buffer, std::size_t bytes) {
  if (buffer.size() < bytes) buffer.resize(bytes);
}

class SampledCycle final : public Design {
 public:
  SampledCycle(const RunPlan& plan, Channel& channel, int machines, std::int64_t photons)
      : plan_(plan), channel_(channel), slaves_(std::size_t(machines)), format_(wire_format_of(plan)) {
    MPI_Comm_rank(channel.comm(), &rank_);
    if (rank_ == 0) {
      model_ = std::make_unique<SampledTrafficModel>(plan, partition_scene(plan, slaves_, photons), slaves_, photons);
      for (std::size_t s = 1; s <= slaves_; ++s) {
        const double build_s = model_->slave_build_s(s);
        channel.send(&build_s, sizeof build_s, int(s), kTagSampledSetup);
      }
    } else {
      channel.receive(&build_s_, sizeof build_s_, 0, kTagSampledSetup);
      buffer_.resize(std::max(sizeof(StepOrder), std::size_t(photons) * photon_bytes(format_)));
    }
  }

  void run_frame(int frame, FrameRecord& record) override {
    if (rank_ == 0) {
      master_frame(frame, record);
    } else {
      slave_frame();
    }
  }

  std::size_t memory_bytes() const override {
    return (model_ ? model_->memory_bytes() : 0) + held_bytes(buffer_) + held_bytes(replies_);
  }

  std::string conservation_failure(const FrameRecord& record) const override {
    return failure_.empty() ? photon_budget_failure(record.budget) : failure_;
  }

 private:
  void master_frame(int frame, FrameRecord& record) {
    const SampledFrame sample = model_->measure(frame);
    failure_ = sample.failure;
    const auto& dev = plan_.physical.master_device;
    const double element_s = plan_.costs.master_element_s;
    record.budget = sample.budget;
    record.photons_left_partition.assign(slaves_, 0);
    // The physical master's charges (master_design.cpp), in its order: emit and bin, then per
    // round pack each slave's photons, then per slave unpack and re-bin, then take the hits.
    meter_.start();
    meter_.account(dev.launch(sample.budget.emitted, dev.emit_photons_per_s) +
                   dev.launch(sample.emit_kd_nodes, dev.bin_kd_nodes_per_s));
    for (const auto& round : sample.rounds) {
      record.rounds += 1;
      for (std::size_t s = 1; s <= slaves_; ++s) {
        const SampledStep& step = round[s - 1];
        if (step.photons_in == 0) continue;
        meter_.start();
        meter_.account(element_s * double(step.photons_in));
        record.photons_sent += step.photons_in;
        const std::size_t bytes = step.photons_in * photon_bytes(format_);
        const StepOrder order{step.slave_compute_s, step.photons_out * photon_bytes(format_),
                              sizeof(SlaveRoundReport) + step.hits * hit_bytes(format_)};
        reserve(buffer_, bytes);
        std::memcpy(buffer_.data(), &order, sizeof order);
        channel_.send(buffer_.data(), bytes, int(s), kTagSampledPhotons);
      }
      for (std::size_t s = 1; s <= slaves_; ++s) {
        const SampledStep& step = round[s - 1];
        if (step.photons_in == 0) continue;
        const std::size_t bounced = step.photons_out * photon_bytes(format_);
        const std::size_t hits = sizeof(SlaveRoundReport) + step.hits * hit_bytes(format_);
        reserve(replies_, std::max(bounced, hits));
        const auto b = channel_.receive(replies_.data(), bounced, int(s), kTagSampledBounced);
        meter_.start();
        meter_.account(dev.launch(step.rebin_kd_nodes, dev.bin_kd_nodes_per_s) + element_s * double(step.photons_out));
        record.photons_returned += step.photons_out;
        record.photons_left_partition[s - 1] += step.photons_out;
        const auto h = channel_.receive(replies_.data(), hits, int(s), kTagSampledHits);
        meter_.start();
        meter_.account(element_s * double(step.hits));
        record.hits_returned += step.hits;
        if ((b.bytes != bounced || h.bytes != hits) && failure_.empty())
          failure_ = "slave " + std::to_string(s) + " replied " + std::to_string(b.bytes) + " and " +
                     std::to_string(h.bytes) + " bytes where " + std::to_string(bounced) + " and " +
                     std::to_string(hits) + " were ordered";
      }
    }
    for (std::size_t s = 1; s <= slaves_; ++s) channel_.send(nullptr, 0, int(s), kTagSampledEndFrame);
  }

  void slave_frame() {
    meter_.start();
    meter_.account(build_s_);
    for (;;) {
      const auto msg = channel_.receive(buffer_.data(), buffer_.size(), 0, MPI_ANY_TAG);
      if (msg.tag == kTagSampledEndFrame) return;
      StepOrder order;
      std::memcpy(&order, buffer_.data(), sizeof order);
      meter_.start();
      meter_.account(order.compute_s);
      reserve(replies_, std::max(order.bounced_bytes, order.hits_bytes));
      channel_.send(replies_.data(), order.bounced_bytes, 0, kTagSampledBounced);
      channel_.send(replies_.data(), order.hits_bytes, 0, kTagSampledHits);
    }
  }

  const RunPlan& plan_;
  Channel& channel_;
  std::size_t slaves_;
  WireFormat format_;
  int rank_ = 0;
  std::unique_ptr<SampledTrafficModel> model_;  // master only
  double build_s_ = 0;                          // slave: its BVH build per frame, seconds
  std::vector<std::uint8_t> buffer_, replies_;
  std::string failure_;
};

}  // namespace

std::unique_ptr<Design> sampled_cycle(const RunPlan& plan, Channel& channel, int machines, std::int64_t photons) {
  return std::make_unique<SampledCycle>(plan, channel, machines, photons);
}

}  // namespace gisim
