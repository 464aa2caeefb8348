// cycle.traffic "sampled": the blocking master cycle's traffic at the full photon count, from a
// sample bounced for real (sampled_traffic.hpp), for scenes whose physical cycle costs too much wall
// time. The master measures the frame's sample, then runs the physical cycle's rounds with messages
// of the full counts' sizes and the modelled compute of the full counts; the slaves hold no geometry.
//
// Who sends where: as master_blocking (sim/rank/designs/master_blocking.cpp): in each round the master
// sends every slave with photons its photon message, then takes slave 1's bounced photons and hits,
// then slave 2's, and so on. The payloads carry no photons; the first 24 bytes of a photon message
// (the smallest holds one 24-byte compact photon) tell the slave its modelled compute and the sizes
// of its two replies. When the frame ends: after the last round the master sends every slave an
// end-of-frame message. What each rank holds: the master the scene, the k-d tree, every slave's share
// and BVH (for the sample); a slave one buffer of a frame's photons and one of its replies.
#include "common/design_catalogue.hpp"

namespace {
// Offsets in the design's block of MPI tags (common/design_catalogue.hpp).
enum SampledTag : int {
  kTagSampledSetup,     // master -> slave, before the first frame: the slave's BVH build seconds
  kTagSampledPhotons,   // master -> slave: a photon message of the full count's size
  kTagSampledEndFrame,  // master -> slave, no payload
  kTagSampledBounced,   // slave -> master
  kTagSampledHits,      // slave -> master
  kSampledTags,
};
}  // namespace

namespace gisim::design_facts {
DesignFacts sampled_blocking_master() {
  DesignFacts f;
  f.design = "master_blocking";
  f.traffic = "sampled";
  f.distribution = "master";
  f.variant = "blocking";
  f.results_name = "sampled";
  f.source = "rank/traffic/sampled_blocking_master.cpp";
  f.sends = "as `master_blocking`, messages of the full counts' sizes from a sample bounced for real on the master";
  f.frame_ends = "as `master_blocking`";
  f.holds = "one buffer of a frame's photons and one of its replies (no geometry)";
  f.tags = kSampledTags;
  return f;
}
}  // namespace gisim::design_facts

#ifndef GISIM_DESIGN_FACTS_ONLY

#include "rank/design.hpp"

#include "rank/partition_handout.hpp"
#include "rank/traffic/sampled_traffic.hpp"

#include "wire_format.hpp"

#include <cstring>
#include <string>

namespace gisim {

namespace {

const TagBlock mpi_tag{design_facts::sampled_blocking_master()};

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
  explicit SampledCycle(const DesignContext& cell)
      : plan_(cell.plan),
        channel_(cell.channel),
        slaves_(std::size_t(cell.machines)),
        format_(cell.format),
        rank_(cell.rank) {
    if (rank_ == 0) {
      model_ = std::make_unique<SampledTrafficModel>(plan_, partition_scene(plan_, slaves_, cell.photons), slaves_,
                                                     cell.photons);
      for (std::size_t s = 1; s <= slaves_; ++s) {
        const double build_s = model_->slave_build_s(s);
        channel_.send(&build_s, sizeof build_s, int(s), mpi_tag(kTagSampledSetup));
      }
    } else {
      channel_.receive(&build_s_, sizeof build_s_, 0, mpi_tag(kTagSampledSetup));
      buffer_.resize(std::max(sizeof(StepOrder), std::size_t(cell.photons) * photon_bytes(format_)));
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
        channel_.send(buffer_.data(), bytes, int(s), mpi_tag(kTagSampledPhotons));
      }
      for (std::size_t s = 1; s <= slaves_; ++s) {
        const SampledStep& step = round[s - 1];
        if (step.photons_in == 0) continue;
        const std::size_t bounced = step.photons_out * photon_bytes(format_);
        const std::size_t hits = sizeof(SlaveRoundReport) + step.hits * hit_bytes(format_);
        reserve(replies_, std::max(bounced, hits));
        const auto b = channel_.receive(replies_.data(), bounced, int(s), mpi_tag(kTagSampledBounced));
        meter_.start();
        meter_.account(dev.launch(step.rebin_kd_nodes, dev.bin_kd_nodes_per_s) + element_s * double(step.photons_out));
        record.photons_returned += step.photons_out;
        record.photons_left_partition[s - 1] += step.photons_out;
        const auto h = channel_.receive(replies_.data(), hits, int(s), mpi_tag(kTagSampledHits));
        meter_.start();
        meter_.account(element_s * double(step.hits));
        record.hits_returned += step.hits;
        if ((b.bytes != bounced || h.bytes != hits) && failure_.empty())
          failure_ = "slave " + std::to_string(s) + " replied " + std::to_string(b.bytes) + " and " +
                     std::to_string(h.bytes) + " bytes where " + std::to_string(bounced) + " and " +
                     std::to_string(hits) + " were ordered";
      }
    }
    for (std::size_t s = 1; s <= slaves_; ++s) channel_.send(nullptr, 0, int(s), mpi_tag(kTagSampledEndFrame));
  }

  void slave_frame() {
    meter_.start();
    meter_.account(build_s_);
    for (;;) {
      const auto msg = channel_.receive(buffer_.data(), buffer_.size(), 0, MPI_ANY_TAG);
      if (msg.tag == mpi_tag(kTagSampledEndFrame)) return;
      StepOrder order;
      std::memcpy(&order, buffer_.data(), sizeof order);
      meter_.start();
      meter_.account(order.compute_s);
      reserve(replies_, std::max(order.bounced_bytes, order.hits_bytes));
      channel_.send(replies_.data(), order.bounced_bytes, 0, mpi_tag(kTagSampledBounced));
      channel_.send(replies_.data(), order.hits_bytes, 0, mpi_tag(kTagSampledHits));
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

namespace designs {
std::unique_ptr<Design> sampled_blocking_master(const DesignContext& cell) {
  return std::make_unique<SampledCycle>(cell);
}
}  // namespace designs

}  // namespace gisim

#endif  // GISIM_DESIGN_FACTS_ONLY
