// The frame-cycle MPI program (Algorithm 1 of the paper): rank 0 is the master, ranks 1..N the
// slaves. Built twice from this file: as a shared object that smpirun loads (simulated clock) and
// as an MPICH executable (wall clock). The gisim front end writes the run plan and launches it.
//
// usage: gisim_cycle RUN_PLAN.json FRAMES_OUT.jsonl
// A cell with m machines uses ranks 0..m; the other ranks wait for the next cell.
#include "channel.hpp"
#include "compute_charge.hpp"
#include "frame_record.hpp"
#include "physical_cycle.hpp"
#include "run_plan.hpp"
#include "worst_case_cycle.hpp"

#include <mpi.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <exception>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

namespace {

std::int64_t largest_share(const gisim::RunPlan& plan) {
  std::int64_t largest = 1;
  for (const auto& c : plan.cells) largest = std::max(largest, gisim::photons_for_slave(c.photons, c.machines, 1));
  return largest;
}

// Per-rank time and memory of a physical frame, gathered at the master after the frame's end.
void gather_rank_reports(const gisim::Channel& channel, const gisim::PhysicalCycle& cycle, int ranks,
                         gisim::FrameRecord& record) {
  const auto& c = channel.counters();
  const double mine[4] = {cycle.compute_s(), c.send_s, c.receive_s, double(cycle.memory_bytes())};
  std::vector<double> all(std::size_t(ranks) * 4);
  MPI_Gather(mine, 4, MPI_DOUBLE, all.data(), 4, MPI_DOUBLE, 0, channel.comm());
  for (int r = 0; r < ranks; ++r) {
    const double* v = &all[std::size_t(r) * 4];
    gisim::RankTime t{v[0], v[1], v[2], 0.0};
    t.idle_s = std::max(0.0, record.frame_s - t.compute_s - t.send_s - t.receive_s);
    record.rank_times.push_back(t);
    record.rank_memory_bytes.push_back(std::uint64_t(v[3]));
  }
}

// Runs every frame of one cell on the ranks of `cell_comm`; the master returns its records.
std::vector<gisim::FrameRecord> run_cell(const gisim::RunPlan& plan, int cell_index, MPI_Comm cell_comm,
                                         gisim::WorstCaseCycle& worst_case) {
  int rank = 0, ranks = 0;
  MPI_Comm_rank(cell_comm, &rank);
  MPI_Comm_size(cell_comm, &ranks);
  const gisim::Cell& cell = plan.cells[std::size_t(cell_index)];
  const bool physical = plan.cycle.traffic == "physical";
  gisim::Channel channel(cell_comm, rank == 0 ? plan.costs.master_message_s : plan.costs.slave_message_s, physical);
  std::unique_ptr<gisim::PhysicalCycle> physical_cycle;
  if (physical) physical_cycle = std::make_unique<gisim::PhysicalCycle>(plan, channel, cell.machines, cell.photons);
  std::vector<gisim::FrameRecord> records;
  const bool slave_has_work = rank > 0 && gisim::photons_for_slave(cell.photons, cell.machines, rank) > 0;
  for (int frame = 0; frame < plan.cycle.frames; ++frame) {
    channel.reset_counters();
    if (physical_cycle) physical_cycle->reset_meter();
    channel.barrier();
    const double start = MPI_Wtime();
    const auto wall_start = std::chrono::steady_clock::now();
    gisim::FrameRecord record;
    if (physical_cycle) {
      if (rank == 0) {
        physical_cycle->master_frame(frame, record);
      } else {
        physical_cycle->slave_frame(frame);
      }
    } else if (rank == 0) {
      worst_case.master_frame(channel, cell.machines, cell.photons, record);
    } else if (slave_has_work) {
      worst_case.slave_frame(channel);
    }
    channel.barrier();  // the frame ends when every rank has finished (Algorithm 1's synchronisation)
    const double frame_s = MPI_Wtime() - start;
    const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    if (physical_cycle) {
      record.frame_s = frame_s;
      gather_rank_reports(channel, *physical_cycle, ranks, record);
    }
    if (rank == 0) {
      record.cell = cell_index;
      record.frame = frame;
      record.machines = cell.machines;
      record.photons = cell.photons;
      record.clock = gisim::clock_is_simulated() ? "simulated" : "wall";
      record.frame_s = frame_s;
      record.wall_s = wall_s;
      records.push_back(record);
    }
  }
  if (physical_cycle && rank == 0 && !plan.physical.photon_map_directory.empty())
    gisim::write_photon_map(physical_cycle->photon_map(),
                            plan.physical.photon_map_directory + "/cell" + std::to_string(cell_index) + ".hits");
  return records;
}

void write_records(const std::vector<gisim::FrameRecord>& records, const std::string& path) {
  // Written to a temporary name and renamed, so an interrupted run leaves no complete-looking file.
  const std::string partial = path + ".partial";
  {
    std::ofstream out(partial);
    for (const auto& r : records) out << gisim::to_json(r).dump() << "\n";
    if (!out) throw std::runtime_error(partial + ": cannot write frame records");
  }
  if (std::rename(partial.c_str(), path.c_str()) != 0) throw std::runtime_error(path + ": cannot rename into place");
}

}  // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int rank = 0, size = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  try {
    if (argc != 3) throw std::runtime_error("usage: gisim_cycle RUN_PLAN.json FRAMES_OUT.jsonl");
    const gisim::RunPlan plan = gisim::read_run_plan(argv[1]);
    if (plan.max_machines() + 1 > size)
      throw std::runtime_error("run plan needs " + std::to_string(plan.max_machines() + 1) + " ranks, got " +
                               std::to_string(size));
    gisim::WorstCaseCycle cycle(plan.cycle, plan.costs, plan.cycle.traffic == "worst_case" ? largest_share(plan) : 0);
    std::vector<gisim::FrameRecord> records;
    for (std::size_t c = 0; c < plan.cells.size(); ++c) {
      MPI_Comm cell_comm = MPI_COMM_NULL;
      const bool active = rank <= plan.cells[c].machines;
      MPI_Comm_split(MPI_COMM_WORLD, active ? 0 : MPI_UNDEFINED, rank, &cell_comm);
      if (!active) continue;
      auto cell_records = run_cell(plan, int(c), cell_comm, cycle);
      records.insert(records.end(), cell_records.begin(), cell_records.end());
      MPI_Comm_free(&cell_comm);
      if (rank == 0) {
        // Each completed cell's records, appended as it ends: what an interrupted run keeps.
        std::ofstream done(std::string(argv[2]) + ".cells", std::ios::app);
        for (const auto& r : cell_records) done << gisim::to_json(r).dump() << "\n";
        done.flush();
        // Read by the gisim front end for its progress display.
        std::printf("gisim-progress %zu %zu\n", c + 1, plan.cells.size());
        std::fflush(stdout);
      }
    }
    if (rank == 0) write_records(records, argv[2]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gisim_cycle (rank %d): %s\n", rank, e.what());
    MPI_Abort(MPI_COMM_WORLD, 2);
  }
  MPI_Finalize();
  return 0;
}
