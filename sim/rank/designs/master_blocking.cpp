// master_blocking: the paper's design as it implemented it (section 4.2). The master serves the
// slaves in turn: it sends every slave its photons, then receives slave 1's bounced photons and
// hits, then slave 2's, and so on, re-binning each slave's photons before taking the next one's.
// Everything else (emission, binning, termination, what each rank holds) is MasterDesign's
// (master_design.hpp).
#include "common/design_catalogue.hpp"
#include "rank/designs/master_tags.hpp"

namespace gisim::design_facts {
DesignFacts master_blocking() {
  DesignFacts f;
  f.design = "master_blocking";
  f.traffic = {"physical", "sampled"};
  f.distribution = "master";
  f.variant = "blocking";
  f.source = "rank/designs/master_blocking.cpp";
  f.sends = "master -> the slave of the leaf a photon enters -> master, slaves served in turn (the paper, section 4.2)";
  f.frame_ends = "when the master's bins are empty after a round; then an end-of-frame message to every slave";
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

class MasterBlocking final : public MasterDesign {
 public:
  using MasterDesign::MasterDesign;

 private:
  void exchange_round(Bins& pending, Bins& next, FrameRecord& record) override {
    for (std::size_t s = 1; s <= slaves_; ++s) {
      if (pending[s].empty()) continue;
      const auto& buffer = pack_for(s, pending, record);
      channel_.send(buffer.data(), buffer.size(), int(s), mpi_tag(kTagPhysicalPhotons));
    }
    for (std::size_t s = 1; s <= slaves_; ++s) {
      if (pending[s].empty()) continue;
      const auto [bounced_bytes, hits_bytes] = ready_replies(s, pending[s].size());
      const auto b = channel_.receive(bounced_buffers_[s].data(), bounced_bytes, int(s), mpi_tag(kTagPhysicalBounced));
      take_bounced(int(s), b.bytes, next, record);
      const auto h = channel_.receive(hit_buffers_[s].data(), hits_bytes, int(s), mpi_tag(kTagPhysicalHits));
      take_hits(int(s), h.bytes, record);
    }
  }
};

}  // namespace

std::unique_ptr<Design> master_blocking(const DesignContext& cell) {
  return std::make_unique<MasterBlocking>(cell, first_tag(design_facts::master_blocking()));
}

}  // namespace gisim::designs

#endif  // GISIM_DESIGN_FACTS_ONLY
