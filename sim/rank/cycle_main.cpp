// The frame-cycle MPI program (Algorithm 1 of the paper): rank 0 is the master, ranks 1..N the
// slaves. Built twice from this file: as a shared object that smpirun loads (simulated clock) and
// as an MPICH executable (wall clock). The gisim front end writes the run plan and launches it;
// each cell runs the plan's design (design.hpp) through the shared frame loop (frame_cycle.hpp).
//
// usage: gisim_cycle RUN_PLAN.json FRAMES_OUT.jsonl
// A cell with m machines uses ranks 0..m; the other ranks wait for the next cell.
#include "common/frame_record.hpp"
#include "common/run_plan.hpp"
#include "common/write_failure.hpp"
#include "rank/frame_cycle.hpp"
#include "rank/shared_run_plan.hpp"

#include <mpi.h>

#include <cstdio>
#include <exception>
#include <fstream>
#include <string>
#include <vector>

namespace {

void write_records(const std::vector<gisim::FrameRecord>& records, const std::string& path) {
  // Written to a temporary name and renamed, so an interrupted run leaves no complete-looking file.
  const std::string partial = path + ".partial";
  {
    std::ofstream out(partial);
    for (const auto& r : records) out << gisim::to_json(r).dump() << "\n";
    out.flush();
    if (!out) gisim::throw_write_failure(partial, "frame records");
  }
  if (std::rename(partial.c_str(), path.c_str()) != 0) throw std::runtime_error(path + ": cannot rename into place");
}

// Each completed cell's records, appended as the cell ends to FRAMES_OUT.cells: what the front end
// keeps of a run that is interrupted before the whole sweep is written.
void append_completed_cell(const std::vector<gisim::FrameRecord>& cell_records, const std::string& frames_path) {
  std::ofstream done(gisim::completed_cells_path(frames_path), std::ios::app);
  for (const auto& r : cell_records) done << gisim::to_json(r).dump() << "\n";
  if (!done.flush()) gisim::throw_write_failure(gisim::completed_cells_path(frames_path), "completed cells' records");
}

}  // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int rank = 0, size = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  try {
    if (argc != 3) throw std::runtime_error("usage: gisim_cycle RUN_PLAN.json FRAMES_OUT.jsonl");
    const gisim::RunPlan& plan = gisim::shared_run_plan(argv[1]);
    if (plan.max_machines() + 1 > size)
      throw std::runtime_error("run plan needs " + std::to_string(plan.max_machines() + 1) + " ranks, got " +
                               std::to_string(size));
    std::vector<gisim::FrameRecord> records;
    // One communicator per run of cells with the same machine count (cells are machines-major), not
    // one per cell: MPI_Comm_split is collective over every rank of the run.
    MPI_Comm cell_comm = MPI_COMM_NULL;
    int comm_machines = -1;
    for (std::size_t c = 0; c < plan.cells.size(); ++c) {
      const int machines = plan.cells[c].machines;
      if (machines != comm_machines) {
        if (cell_comm != MPI_COMM_NULL && cell_comm != MPI_COMM_WORLD) MPI_Comm_free(&cell_comm);
        // A cell on every rank runs on the world itself: a split costs seconds at thousands of ranks.
        if (machines + 1 == size) {
          cell_comm = MPI_COMM_WORLD;
        } else {
          MPI_Comm_split(MPI_COMM_WORLD, rank <= machines ? 0 : MPI_UNDEFINED, rank, &cell_comm);
        }
        comm_machines = machines;
      }
      if (cell_comm == MPI_COMM_NULL) continue;
      auto cell_records = gisim::run_cell(plan, int(c), cell_comm);
      records.insert(records.end(), cell_records.begin(), cell_records.end());
      if (rank == 0) {
        append_completed_cell(cell_records, argv[2]);
        // Read by the gisim front end for its progress display.
        std::printf("gisim-progress %zu %zu\n", c + 1, plan.cells.size());
        std::fflush(stdout);
      }
    }
    if (cell_comm != MPI_COMM_NULL && cell_comm != MPI_COMM_WORLD) MPI_Comm_free(&cell_comm);
    if (rank == 0) write_records(records, argv[2]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gisim_cycle (rank %d): %s\n", rank, e.what());
    MPI_Abort(MPI_COMM_WORLD, 2);
  }
  MPI_Finalize();
  return 0;
}
