// The paper's worst-case traffic (section 5.1, Fig. 5) on the master design: no kernels; photons are
// divided evenly over the slaves, and every photon a slave receives comes back as one hit plus,
// below the bounce limit, one bounced photon, which the master sends back to the same slave.
//
// Who sends where: master -> slave s its share, then every bounced photon back to the slave that
// returned it. When the frame ends: after round D (the bounce limit), whose photon message carries
// mpi_tag(kTagPhotonsFinal); the slave returns hits only and stops. What each rank holds: one buffer of the
// largest message of its cell (payload contents are irrelevant here), reserved without being written
// (receive_buffer.hpp), so only what messages fill is held and setting up a cell writes nothing.
// Per slave and frame at bounce limit D: D+1 photon messages out, D bounced-photon messages and
// D+1 hit messages back (3D+2 messages), and 3D+2 elements per photon (11 at D = 3).
#include "common/design_catalogue.hpp"

namespace {
// Offsets in the design's block of MPI tags (common/design_catalogue.hpp).
enum WorstCaseTag : int {
  kTagPhotons,       // master -> slave: photons to bounce; more rounds follow
  kTagPhotonsFinal,  // master -> slave: photons to bounce; the slave returns hits only and ends the frame
  kTagBounced,       // slave -> master: photons that bounced or left the partition
  kTagHits,          // slave -> master: photon-map hits
  kWorstCaseTags,
};
}  // namespace

namespace gisim::design_facts {
DesignFacts worst_case() {
  DesignFacts f;
  f.design = "master_blocking";
  f.traffic = {"worst_case"};
  f.distribution = "master";
  f.variant = "blocking";
  f.results_name = "worst_case";
  f.source = "rank/designs/worst_case.cpp";
  f.sends =
      "the paper's Fig. 5 traffic: master -> slave its share; every photon comes back as one hit and, below "
      "the bounce limit, one bounced photon, sent back to the same slave";
  f.frame_ends = "after D+1 rounds (D the bounce limit)";
  f.holds = "one buffer of its largest message";
  f.tags = kWorstCaseTags;
  return f;
}
}  // namespace gisim::design_facts

#ifndef GISIM_DESIGN_FACTS_ONLY

#include "rank/design.hpp"

#include "common/worst_case_traffic.hpp"
#include "rank/receive_buffer.hpp"

#include <algorithm>
#include <string>

namespace gisim::designs {

namespace {

const TagBlock mpi_tag{design_facts::worst_case()};

class WorstCase final : public Design {
 public:
  explicit WorstCase(const DesignContext& cell)
      : cycle_(cell.plan.cycle),
        costs_(cell.plan.costs),
        channel_(cell.channel),
        machines_(cell.machines),
        photons_(cell.photons),
        rank_(cell.rank) {
    // The master's largest message is slave 1's share (the remainder goes to the first slaves).
    const std::int64_t share = photons_for_slave(photons_, machines_, std::max(rank_, 1));
    const std::int64_t element = std::max(cycle_.photon_bytes, cycle_.hit_bytes);
    buffer_.reserve(std::size_t(std::max<std::int64_t>(1, share * element)));
  }

  void run_frame(int, FrameRecord& record) override {
    if (rank_ == 0) {
      master_frame(record);
    } else if (photons_for_slave(photons_, machines_, rank_) > 0) {
      slave_frame();
    }
  }

  std::size_t memory_bytes() const override { return buffer_.held_bytes(); }

  std::string conservation_failure(const FrameRecord&) const override { return failure_; }

 private:
  void master_frame(FrameRecord& record) {
    const int limit = cycle_.bounce_limit;
    failure_.clear();
    std::vector<std::int64_t> pending(std::size_t(machines_) + 1, 0);
    for (int s = 1; s <= machines_; ++s) pending[std::size_t(s)] = photons_for_slave(photons_, machines_, s);
    for (int round = 0; round <= limit; ++round) {
      const bool final_round = round == limit;
      bool any = false;
      for (int s = 1; s <= machines_; ++s) {
        const std::int64_t n = pending[std::size_t(s)];
        if (n == 0) continue;
        any = true;
        charge(costs_.master_element_s * double(n));  // pack
        channel_.send(buffer_.data(), std::size_t(n) * std::size_t(cycle_.photon_bytes), s,
                      final_round ? mpi_tag(kTagPhotonsFinal) : mpi_tag(kTagPhotons));
        record.photons_sent += std::uint64_t(n);
      }
      if (!any) break;
      record.rounds = round + 1;
      for (int s = 1; s <= machines_; ++s) {
        const std::int64_t sent = pending[std::size_t(s)];
        if (sent == 0) continue;
        std::int64_t bounced = 0;
        if (!final_round) {
          const auto msg = receive(s, mpi_tag(kTagBounced));
          bounced = std::int64_t(msg.bytes) / cycle_.photon_bytes;
          charge(costs_.master_element_s * double(bounced));  // unpack and re-bin
          record.photons_returned += std::uint64_t(bounced);
        }
        const auto hits_msg = receive(s, mpi_tag(kTagHits));
        const std::int64_t hits = std::int64_t(hits_msg.bytes) / cycle_.hit_bytes;
        charge(costs_.master_element_s * double(hits));  // add to the photon map
        record.hits_returned += std::uint64_t(hits);
        // Conservation: every photon a slave got came back as one hit and, below the limit, one photon.
        if (failure_.empty() && (hits != sent || bounced != (final_round ? 0 : sent)))
          failure_ = "lost elements: slave " + std::to_string(s) + " got " + std::to_string(sent) +
                     " photons, returned " + std::to_string(bounced) + " bounced and " + std::to_string(hits) + " hits";
        pending[std::size_t(s)] = bounced;
      }
    }
  }

  void slave_frame() {
    for (;;) {
      const auto msg = receive(0, MPI_ANY_TAG);
      const std::int64_t n = std::int64_t(msg.bytes) / cycle_.photon_bytes;
      const bool final_round = msg.tag == mpi_tag(kTagPhotonsFinal);
      charge(costs_.slave_element_s * double(n));  // unpack
      if (!final_round) {
        charge(costs_.slave_element_s * double(n));  // pack the bounced photons
        channel_.send(buffer_.data(), std::size_t(n) * std::size_t(cycle_.photon_bytes), 0, mpi_tag(kTagBounced));
      }
      charge(costs_.slave_element_s * double(n));  // pack the hits
      channel_.send(buffer_.data(), std::size_t(n) * std::size_t(cycle_.hit_bytes), 0, mpi_tag(kTagHits));
      if (final_round) return;
    }
  }

  ReceivedMessage receive(int source, int tag) {
    const ReceivedMessage m = channel_.receive(buffer_.data(), buffer_.capacity(), source, tag);
    buffer_.note_received(m.bytes);
    return m;
  }

  // Costs here are modelled per element; the meter charges them (SMPI) or times them (MPICH).
  void charge(double modelled_s) {
    meter_.start();
    meter_.account(modelled_s);
  }

  CycleParameters cycle_;
  HostCosts costs_;
  Channel& channel_;
  int machines_;
  std::int64_t photons_;
  int rank_ = 0;
  ReceiveBuffer buffer_;
  std::string failure_;
};

}  // namespace

std::unique_ptr<Design> worst_case(const DesignContext& cell) { return std::make_unique<WorstCase>(cell); }

}  // namespace gisim::designs

#endif  // GISIM_DESIGN_FACTS_ONLY
