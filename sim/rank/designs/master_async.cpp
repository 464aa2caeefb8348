// master_async: the paper's proposed design (section 3.2.2). Per round the master posts every
// receive before any send, sends without waiting, and re-bins each slave's photons in the order
// the replies arrive, so a slow slave no longer holds up the others' re-binning. Everything else
// (emission, binning, termination, what each rank holds) is MasterDesign's (master_design.hpp).
#include "common/design_catalogue.hpp"
#include "rank/designs/master_tags.hpp"

namespace gisim::design_facts {
DesignFacts master_async() {
  DesignFacts f;
  f.design = "master_async";
  f.traffic = {"physical", "sampled"};
  f.distribution = "master";
  f.variant = "async";
  f.source = "rank/designs/master_async.cpp";
  f.sends =
      "as `master_blocking`, every receive posted before any send and replies re-binned as they arrive (paper 3.2.2)";
  f.frame_ends = "as `master_blocking`";
  f.holds = "its leaf's share";
  f.tags = kPhysicalTags;
  f.payload_tags = {kTagPhysicalPhotons, kTagPhysicalBounced, kTagPhysicalHits};
  return f;
}
}  // namespace gisim::design_facts

#ifndef GISIM_DESIGN_FACTS_ONLY

#include "rank/designs/master_design.hpp"

namespace gisim::designs {

namespace {

class MasterAsync final : public MasterDesign {
 public:
  using MasterDesign::MasterDesign;

 private:
  void exchange_round(Bins& pending, Bins& next, FrameRecord& record) override {
    std::vector<MPI_Request> receives, sends;
    std::vector<int> receive_slave;
    for (std::size_t s = 1; s <= slaves_; ++s) {
      if (pending[s].empty()) continue;
      const auto [bounced_bytes, hits_bytes] = ready_replies(s, pending[s].size());
      receives.push_back(
          channel_.post_receive(bounced_buffers_[s].data(), bounced_bytes, int(s), mpi_tag(kTagPhysicalBounced)));
      receive_slave.push_back(int(s));
      receives.push_back(channel_.post_receive(hit_buffers_[s].data(), hits_bytes, int(s), mpi_tag(kTagPhysicalHits)));
      receive_slave.push_back(int(s));
    }
    for (std::size_t s = 1; s <= slaves_; ++s) {
      if (pending[s].empty()) continue;
      const auto& buffer = pack_for(s, pending, record);
      sends.push_back(channel_.post_send(buffer.data(), buffer.size(), int(s), mpi_tag(kTagPhysicalPhotons)));
    }
    for (std::size_t done = 0; done < receives.size(); ++done) {
      int index = 0;
      const ReceivedMessage m = channel_.wait_any_receive(receives, &index);
      const int s = receive_slave[std::size_t(index)];
      if (m.tag == mpi_tag(kTagPhysicalBounced)) {
        take_bounced(s, m.bytes, next, record);
      } else {
        take_hits(s, m.bytes, record);
      }
    }
    channel_.wait_sends(sends);
  }
};

}  // namespace

std::unique_ptr<Design> master_async(const DesignContext& cell) {
  return std::make_unique<MasterAsync>(cell, first_tag(design_facts::master_async()));
}

}  // namespace gisim::designs

#endif  // GISIM_DESIGN_FACTS_ONLY
