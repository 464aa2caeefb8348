#pragma once
// A distribution design: one way of running a frame over the ranks of a cell (rank 0 the master,
// ranks 1..N the slaves). Each design lives in its own file under sim/rank/designs/ and answers three
// questions there: who sends a photon where, when a frame is finished (termination), and what each
// rank holds (memory). The rest is shared and written once in frame_cycle.cpp: the frame loop and
// its barriers, the clocks, the traffic counters copied into the record, the per-rank breakdown and
// the conservation check.
#include "common/design_catalogue.hpp"
#include "common/frame_record.hpp"
#include "common/run_plan.hpp"
#include "rank/channel.hpp"
#include "rank/compute_meter.hpp"
#include "rank/rank_group.hpp"

#include "dispatch.hpp"

#include "photon.hpp"
#include "wire_format.hpp"

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

namespace gisim {

// Bytes a vector holds (its capacity), for memory_bytes().
template <class T, class Allocator>
std::size_t held_bytes(const std::vector<T, Allocator>& v) {
  return v.capacity() * sizeof(T);
}

// A design's MPI tags: the first of its block (common/design_catalogue.hpp) plus an offset, as
// `const TagBlock mpi_tag{design_facts::NAME()};` then `mpi_tag(kTagPhotons)`.
class TagBlock {
 public:
  explicit TagBlock(const DesignFacts& facts) : first_(first_tag(facts)) {}
  int operator()(int offset) const { return first_ + offset; }

 private:
  int first_;
};

class Design {
 public:
  virtual ~Design() = default;

  // Runs frame `frame` on this rank; on the master it fills the design's counts in `record`
  // (rounds, elements moved, photon budget). Traffic and times are filled by the frame cycle.
  virtual void run_frame(int frame, FrameRecord& record) = 0;

  // What this rank holds now (geometry, trees, buffers), bytes.
  virtual std::size_t memory_bytes() const = 0;

  // Why the master's `record` does not account for every photon or element ("" when it does).
  virtual std::string conservation_failure(const FrameRecord& record) const = 0;

  // Master: the last frame's photon map, or nullptr for a design that keeps none (worst case).
  virtual const std::vector<Hit>* photon_map() const { return nullptr; }

  // The ranks the frame cycle synchronises and gathers over when the design keeps its own (a
  // StragglerGroup: the ranks still answering); nullptr: every rank, by MPI collectives.
  virtual RankGroup* rank_group() { return nullptr; }

  // Compute time this rank spent in the frame, on the run's clock.
  ComputeMeter& meter() { return meter_; }

 protected:
  ComputeMeter meter_;
};

// The back end a role's kernels run on, from the plan's "cpu" | "cuda" | "auto" (kernels/dispatch.hpp;
// "cuda" where CUDA is not usable throws, naming what is missing).
inline kernels::Backend role_backend(const std::string& choice) {
  return kernels::select_backend(kernels::parse_device(choice), nullptr);
}

// What every design is built from, made once per cell by make_design: the plan and the cell, this
// rank, the wire format, and where this rank's kernels run.
struct DesignContext {
  const RunPlan& plan;
  Channel& channel;
  int machines;          // slaves in the cell
  std::int64_t photons;  // per frame
  int rank;              // in the cell's communicator; 0 is the master
  WireFormat format;     // physical traffic's wire format
  // cycle.device.master on rank 0, cycle.device.slave elsewhere (role_backend).
  kernels::Backend backend() const {
    return role_backend(rank == 0 ? plan.physical.master_kernels : plan.physical.slave_kernels);
  }
};

// Each design file (GISIM_DESIGNS in sim/CMakeLists.txt) defines its factory, named after the file;
// each is collective over the cell's communicator.
namespace designs {
#define GISIM_DESIGN(stem) std::unique_ptr<Design> stem(const DesignContext& cell);
#include "design_list.inc"
#undef GISIM_DESIGN
}  // namespace designs

// The design the plan names (cycle.traffic, cycle.distribution, cycle.variant), built on every
// rank of `channel`'s communicator (collective: designs hand out the scene here).
std::unique_ptr<Design> make_design(const RunPlan& plan, Channel& channel, int machines, std::int64_t photons);

// The design the cycle keys select (throws std::invalid_argument where none runs their traffic).
const DesignFacts& selected_design(const CycleParameters& cycle);

// The design's name as results call it: worst_case, master_blocking, master_async, ...
std::string design_name(const CycleParameters& cycle);

}  // namespace gisim
