#include "rank/frame_cycle.hpp"

#include "common/photon_map_file.hpp"
#include "rank/channel.hpp"
#include "rank/compute_charge.hpp"
#include "rank/design.hpp"
#include "rank/host_sharing.hpp"
#include "rank/rank_clock.hpp"
#include "rank/rank_trace.hpp"
#include "rank/report_gather.hpp"
#include "rank/traffic/photon_sample.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <optional>
#include <stdexcept>
#include <string>

namespace gisim {

namespace {

// Per-rank time and memory of one frame, gathered at the master after the frame's end (over the
// design's own group where it keeps one, zeros for a rank no longer taking part; else by a tree,
// report_gather.hpp).
void gather_rank_reports(const Channel& channel, Design& design, int ranks, FrameRecord& record) {
  const auto& c = channel.counters();
  constexpr int kFields = 5;
  const double mine[kFields] = {design.meter().total_s(), c.send_s, c.receive_s, double(design.memory_bytes()),
                                double(c.bytes_sent)};
  std::vector<double> all;
  if (RankGroup* group = design.rank_group()) {
    all.resize(std::size_t(ranks) * kFields);
    group->gather_bytes(mine, sizeof mine, all.data());
  } else {
    gather_by_tree(channel.comm(), mine, kFields, all);
  }
  if (all.size() < std::size_t(ranks) * kFields) return;  // a slave: the reports are the master's
  for (int r = 0; r < ranks; ++r) {
    const double* v = &all[std::size_t(r) * kFields];
    RankTime t{v[0], v[1], v[2], 0.0};
    t.idle_s = std::max(0.0, record.frame_s - t.compute_s - t.send_s - t.receive_s);
    record.rank_times.push_back(t);
    record.rank_memory_bytes.push_back(std::uint64_t(v[3]));
    record.rank_bytes_sent.push_back(std::uint64_t(v[4]));
  }
}

// The master's traffic of the frame, from its channel's counters.
void record_master_traffic(const Channel& channel, int machines, FrameRecord& record) {
  const auto& c = channel.counters();
  record.master_messages_sent = c.messages_sent;
  record.master_messages_received = c.messages_received;
  record.master_bytes_sent = c.bytes_sent;
  record.master_bytes_received = c.bytes_received;
  record.link_bytes.assign(std::size_t(machines), 0);
  for (int s = 1; s <= machines; ++s) record.link_bytes[std::size_t(s) - 1] = channel.bytes_with(s);
}

}  // namespace

std::vector<FrameRecord> run_cell(const RunPlan& plan, int cell_index, MPI_Comm cell_comm) {
  int rank = 0, ranks = 0;
  MPI_Comm_rank(cell_comm, &rank);
  MPI_Comm_size(cell_comm, &ranks);
  const Cell& cell = plan.cells[std::size_t(cell_index)];
  // The breakdown reads the clock around every call and gathers every rank's report after each
  // frame; the worst-case sweep (thousands of cells, no breakdown reported) leaves it off.
  const bool breakdown = traffic_uses_scene(plan.cycle.traffic);
  Channel channel(cell_comm, rank == 0 ? plan.costs.master_message_s : plan.costs.slave_message_s, breakdown);
  channel.set_poll_slice(cell_poll_slice(cell_comm, plan.costs.poll_slice_s));
  channel.set_tick_schedule(cell_tick_schedule(cell_comm, plan.costs.scheduler_tick_s));
  channel.set_train_gaps(plan.costs.train_gaps);
  channel.set_token_bucket(plan.costs.token_bucket);
  const PhotonSample sample(plan, cell.photons);  // the whole frame unless the traffic is sampled
  sample.scale_payloads(channel, selected_design(plan.cycle));
  const std::unique_ptr<Design> design = make_design(sample.plan(), channel, cell.machines, sample.photons());
  design->meter().charge_through(&channel.pending_compute());  // back-to-back charges as one (compute_charge.hpp)
  CollectiveGroup every_rank(channel);
  RankGroup& group = design->rank_group() ? *design->rank_group() : every_rank;
  std::vector<FrameRecord> records;
  // The trace records what the breakdown measures, so it needs the breakdown (the front end refuses
  // --trace for worst-case traffic).
  std::optional<RankTrace> trace;
  if (plan.trace.traces(cell_index, 0) && breakdown) trace.emplace(rank);
  auto attach_trace = [&](RankTrace* t) {
    channel.set_trace(t);
    design->meter().set_trace(t);
  };
  if (rank == 0) {  // for the front end's status line (sim/frontend/launch/run_status.hpp)
    std::printf("gisim-cell-start %d\n", cell_index);
    std::fflush(stdout);
  }
  for (int frame = 0; frame < plan.cycle.frames; ++frame) {
    const bool traced = trace && plan.trace.traces(cell_index, frame);
    channel.reset_counters();
    design->meter().reset();
    if (traced) {
      trace->begin_frame(frame);
      attach_trace(&*trace);
    }
    group.barrier();
    const double start = rank_clock_s();
    const auto wall_start = std::chrono::steady_clock::now();
    const std::size_t memory_at_start = traced ? design->memory_bytes() : 0;
    FrameRecord record;
    design->run_frame(frame, record);
    group.barrier();  // the frame ends when every rank has finished (Algorithm 1's synchronisation)
    record.frame_s = rank_clock_s() - start;
    record.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    if (traced) {  // before the gather: the per-rank reports are taken there, past the frame
      attach_trace(nullptr);
      trace->end_frame({frame, start, start + record.frame_s, memory_at_start, design->memory_bytes()});
    }
    if (breakdown) gather_rank_reports(channel, *design, ranks, record);
    if (rank != 0) continue;
    const std::string failure = design->conservation_failure(record);
    if (!failure.empty()) throw std::runtime_error("frame " + std::to_string(frame) + " " + failure);
    sample.to_full_frame(record);
    record_master_traffic(channel, cell.machines, record);
    record.cell = cell_index;
    record.frame = frame;
    record.machines = cell.machines;
    record.photons = cell.photons;
    record.clock = clock_is_simulated() ? "simulated" : "wall";
    records.push_back(record);
    std::printf("gisim-frame %d %d %.9g\n", cell_index, frame, rank_clock_s());  // clock reached, for the status line
    std::fflush(stdout);
  }
  group.finish();
  if (trace) write_trace_fragment(trace->fragment(), trace_fragment_path(plan.trace.directory, rank));
  const std::vector<Hit>* map = design->photon_map();
  if (rank == 0 && map && !plan.physical.photon_map_directory.empty())
    write_photon_map(*map, plan.physical.photon_map_directory + "/cell" + std::to_string(cell_index) + ".hits");
  return records;
}

}  // namespace gisim
