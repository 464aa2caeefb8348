// Issue 11: progress inside a cell with an ETA that excludes setup, and an interrupted run that
// ends its simulation and says what it kept.
#include <catch2/catch.hpp>

#include "frontend/launch/run_status.hpp"
#include "sim_test_support.hpp"

#include <filesystem>

using namespace gisim;

TEST_CASE("the ETA counts only the wall time since setup ended") {
  LaunchStatus s;
  s.cells_total = 2;
  s.frames_total = 10;
  s.wall_s = 100;
  CHECK(eta_wall_s(s) < 0);  // still in setup
  s.setup_wall_s = 90;       // 90 s of setup, then 4 frames in 10 s
  s.cell = 0;
  s.frames_done = 4;
  CHECK(eta_wall_s(s) == Approx(6 * 10.0 / 4));
  s.cell_machines = 4096;
  s.cell_photons = 20000;
  s.cell_frames_done = 4;
  s.simulated_s = 1.5;
  s.memory_bytes = 3ULL << 30;
  const std::string line = status_line(s);
  INFO(line);
  CHECK(line.find("cell 1/2 (4096 slaves x 20000 photons)") != std::string::npos);
  CHECK(line.find("simulated clock at 1.500000 s") != std::string::npos);
  CHECK(line.find("100.0 s wall") != std::string::npos);
  CHECK(line.find("3.00 GiB resident") != std::string::npos);
  CHECK(line.find("about 15 s wall left (setup excluded)") != std::string::npos);
}

TEST_CASE("an interrupted run ends its simulation and says where its partial result is") {
  namespace fs = std::filesystem;
  const std::string dir = test::scratch_directory("interrupted_run");
  test::write_file(dir + "/s.json",
                   test::worst_case_scenario("interrupted", test::source_path("platforms/gigabit_cluster.json"),
                                             "[512]", "[20000]", 2000, 3, "interrupted_out"));
  // Start it, wait for its first frame's status line, interrupt it, collect the exit status. A frame
  // of 512 slaves takes long enough that a simulation left running would still be found below.
  const std::string script = "cd " + dir + " && (" + test::gisim_binary() +
                             " run s.json > log 2>&1 & echo $! > pid; wait) & "
                             "for i in $(seq 600); do grep -q 'frame 1/2000 done' " +
                             dir + "/log 2>/dev/null && break; sleep 0.1; done; kill -INT $(cat " + dir +
                             "/pid); for i in $(seq 300); do kill -0 $(cat " + dir +
                             "/pid) 2>/dev/null || break; sleep 0.1; done; cat " + dir + "/log";
  const auto r = test::run_command(script);
  INFO(r.output);
  CHECK(r.output.find("frame 1/2000 done") != std::string::npos);
  CHECK(r.output.find("interrupted by Interrupt") != std::string::npos);
  CHECK(r.output.find("0 of 1 cells completed; they are kept in interrupted_out.partial") != std::string::npos);
  CHECK(fs::exists(dir + "/interrupted_out.partial/PARTIAL.md"));
  CHECK_FALSE(fs::exists(dir + "/interrupted_out.work"));
  CHECK_FALSE(fs::exists(dir + "/interrupted_out"));
  // Nothing of the simulation is left running ("[s]" keeps pgrep's own shell from matching).
  const auto ps = test::run_command("pgrep -f '[s]mpimain.*interrupted_out.work/run_plan.json' || true");
  CHECK(ps.output.empty());
}
