// Issue 14's faults: an interrupted run keeps its completed cells as <out>.partial, a stalled run
// (a hung program, a SIGSTOPped MPICH rank) fails after --stall-timeout, a failed run leaves no
// <out>.work unless --keep-work, and a space in a path does not break the SMPI backend.
#include <catch2/catch.hpp>

#include "common/frame_record.hpp"
#include "frontend/launch/launcher.hpp"
#include "sim_test_support.hpp"

#include <nlohmann/json.hpp>

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

using namespace gisim;
namespace fs = std::filesystem;

namespace {

std::string worst_case_scenario(const std::string& photons, int frames) {
  return R"({"name": "fault_case", "platform": ")" + test::source_path("platforms/vm_alpha.json") + R"(",
    "cycle": {"traffic": "worst_case", "bounce_limit": 3, "frames": )" +
         std::to_string(frames) + R"(},
    "sweep": {"machines": {"from": 1, "to": 8}, "photons": )" +
         photons + R"(}, "output": "out"})";
}

// Processes whose current folder is `dir` or below it, as "pid (name) state parent-pid": none may
// outlive gisim.
std::string processes_in(const std::string& dir) {
  std::string found;
  for (const auto& e : fs::directory_iterator("/proc")) {
    std::error_code ec;
    const std::string cwd = fs::read_symlink(e.path() / "cwd", ec).string();
    if (ec || cwd.rfind(dir, 0) != 0) continue;
    std::ifstream stat(e.path() / "stat");
    std::string pid, name, state, parent;
    stat >> pid >> name >> state >> parent;
    found += pid + " " + name + " " + state + " " + parent + "; ";
  }
  return found;
}

// Runs the 8-cell scenario in a fresh `case_name` folder with `program` (a shell script) standing in
// for the MPICH frame-cycle program, under a 1.5 s stall watchdog.
struct StalledRun {
  std::string dir;
  test::CommandResult result;
};
StalledRun run_stalling_program(const std::string& case_name, const std::string& program) {
  const std::string dir = test::scratch_directory(case_name);
  test::write_file(dir + "/scenario.json", worst_case_scenario("[1000]", 1));
  test::write_file(dir + "/hang.sh", "#!/bin/sh\n" + program);
  fs::permissions(dir + "/hang.sh", fs::perms::owner_all);
  // 1.5 s, not less: with 0.5 s a case failed once in a fresh-clone fast suite (ctest -j2; which
  // check, the log did not keep); mpiexec may still be starting the ranks that early.
  return {dir, test::run_command("cd " + dir + " && GISIM_CYCLE_MPICH=" + dir + "/hang.sh timeout 120 " +
                                 test::gisim_binary() + " run scenario.json --backend mpich --stall-timeout 1.5")};
}

}  // namespace

TEST_CASE("SIGINT mid-sweep stops the ranks and keeps the completed cells in out.partial, marked partial") {
  const std::string dir = test::scratch_directory("fault_sigint");
  test::write_file(dir + "/scenario.json", worst_case_scenario(R"({"from": 1000, "to": 20000, "step": 1000})", 50));
  // Interrupt once the first cells are recorded; gisim alone gets the signal, as with `kill -INT`.
  const auto r =
      test::run_command("cd " + dir + " && { " + test::gisim_binary() +
                        " run scenario.json & p=$!; for i in $(seq 1 600); do [ -s out.work/frames.jsonl.cells ] "
                        "&& break; sleep 0.1; done; kill -INT $p; wait $p; echo \"exit=$?\"; }");
  INFO(r.output);
  CHECK(r.output.find("exit=130") != std::string::npos);
  CHECK(r.output.find("interrupted by Interrupt") != std::string::npos);
  CHECK(r.output.find("cells completed; they are kept in out.partial") != std::string::npos);
  CHECK(fs::exists(dir + "/out.partial/.gisim-result"));
  CHECK(fs::exists(dir + "/out.partial/PARTIAL.md"));
  const std::string summary = test::read_file(dir + "/out.partial/summary.json");
  CHECK(summary.find("\"partial\": true") != std::string::npos);
  CHECK(summary.find("\"cells_planned\": 160") != std::string::npos);
  const std::string cells = test::read_file(dir + "/out.partial/cells.csv");
  const auto rows = std::count(cells.begin(), cells.end(), '\n') - 1;
  CHECK(rows >= 1);
  CHECK(rows < 160);
  // Each kept cell has all its frames: the records are those of completed cells only.
  const std::string frames = test::read_file(dir + "/out.partial/frames.jsonl");
  CHECK(std::count(frames.begin(), frames.end(), '\n') == rows * 50);
  CHECK_FALSE(fs::exists(dir + "/out"));
  CHECK_FALSE(fs::exists(dir + "/out.work"));
  CHECK(processes_in(dir) == "");  // the expansion names any left
}

TEST_CASE("a run whose output pipe closes goes on to its complete results") {
  const std::string dir = test::scratch_directory("fault_closed_pipe");
  test::write_file(dir + "/scenario.json", worst_case_scenario(R"({"from": 1000, "to": 20000, "step": 1000})", 20));
  // head reads one byte and leaves: every line gisim writes after that meets a closed pipe.
  const auto r = test::run_command("cd " + dir + " && { " + test::gisim_binary() +
                                   " run scenario.json 2>&1; echo \"exit=$?\" > status; } | head -c 1 > /dev/null; "
                                   "cat status");
  INFO(r.output);
  CHECK(r.output.find("exit=0") != std::string::npos);
  const std::string cells = test::read_file(dir + "/out/cells.csv");
  CHECK(std::count(cells.begin(), cells.end(), '\n') - 1 == 160);
  CHECK(test::read_file(dir + "/out/summary.json").find("\"partial\"") == std::string::npos);
  CHECK_FALSE(fs::exists(dir + "/out.work"));
  CHECK_FALSE(fs::exists(dir + "/out.lock"));
}

TEST_CASE("a run whose program says nothing for the stall timeout fails clearly instead of waiting forever") {
  // A program that waits without a word stands in for any hung launch.
  const auto [dir, r] = run_stalling_program("fault_stall", "sleep 300\n");
  INFO(r.output);
  CHECK(r.exit_code == 1);
  CHECK(r.output.find("made no progress for 1.5 s of wall clock") != std::string::npos);
  CHECK(r.output.find("stopped after 0 of 8 cells") != std::string::npos);
  CHECK_FALSE(fs::exists(dir + "/out.work"));
  CHECK_FALSE(fs::exists(dir + "/out"));
  CHECK(processes_in(dir) == "");  // the expansion names any left
}

TEST_CASE("a stalled run ends a process the program starts as it is being stopped, in a session of its own") {
  // Told to end, this program starts a process out of its group and its tree's first snapshot
  // (setsid), as a launcher's cleanup might: gisim must end it too, not leave it to init.
  const auto [dir, r] = run_stalling_program("fault_late_process",
                                             "trap 'setsid sleep 300 &' TERM\nwhile :; do sleep 300 & wait $!; done\n");
  INFO(r.output);
  CHECK(r.exit_code == 1);
  CHECK(r.output.find("made no progress for 1.5 s of wall clock") != std::string::npos);
  CHECK(processes_in(dir) == "");  // the expansion names any left
}

// Slow (5 s of wall clock, most of it waiting out the timeout): the hung-program case above checks
// the watchdog in the fast suite; this one checks it against real MPICH ranks.
TEST_CASE("a SIGSTOPped MPICH rank is caught by the stall watchdog and every rank is ended", "[slow]") {
  const std::string dir = test::scratch_directory("fault_sigstop");
  // Two slaves, many short frames: the run is well under way when one rank is stopped.
  test::write_file(dir + "/scenario.json",
                   R"({"name": "sigstop", "platform": ")" + test::source_path("platforms/vm_alpha.json") + R"(",
    "cycle": {"traffic": "worst_case", "bounce_limit": 3, "frames": 100000},
    "sweep": {"machines": [2], "photons": [1000]}, "output": "out"})");
  // Stop one slave rank (a gisim_cycle_mpich process below this folder) once frames are running.
  const std::string stop_one_rank =
      "for i in $(seq 1 600); do grep -q 'frame .* done' log 2>/dev/null && break; sleep 0.1; done; "
      "for q in /proc/[0-9]*; do case $(readlink $q/cwd) in " +
      dir +
      "*) ;; *) continue;; esac; "
      "case $(readlink $q/exe) in *gisim_cycle_mpich) kill -STOP ${q#/proc/}; echo \"stopped rank ${q#/proc/}\"; "
      "break;; esac; done";
  const auto r = test::run_command("cd " + dir + " && { timeout 300 " + test::gisim_binary() +
                                   " run scenario.json --backend mpich --stall-timeout 3 > log 2>&1 & p=$!; " +
                                   stop_one_rank + "; wait $p; echo \"exit=$?\"; cat log; }");
  INFO(r.output);
  CHECK(r.output.find("stopped rank") != std::string::npos);
  CHECK(r.output.find("exit=1") != std::string::npos);
  CHECK(r.output.find("made no progress for 3 s of wall clock") != std::string::npos);
  CHECK_FALSE(fs::exists(dir + "/out"));
  CHECK_FALSE(fs::exists(dir + "/out.work"));
  CHECK(processes_in(dir) == "");  // the expansion names any left
}

TEST_CASE("a failed frame-cycle program is described by rank and cause, never by a raw wait status") {
  const int exited_9 = 9 << 8;  // what sh reports when mpiexec exits with status 9
  // mpiexec -print-all-exitcodes gives each rank's raw wait status: 9 is SIGKILL, 768 exit(3).
  CHECK(describe_program_end(exited_9, "[vm] 0,0,9\n", true) == "rank 2 (slave) killed by signal 9 (Killed)");
  CHECK(describe_program_end(exited_9, "[vm] 0,768,9\n", true) == "rank 1 (slave) exited with status 3");
  CHECK(describe_program_end(exited_9, "[vm] 11,9,0\n", true) ==
        "rank 0 (master) killed by signal 11 (Segmentation fault)");
  // Two SIGKILLs: one may be mpiexec's own cleanup, so both are named and the doubt said.
  CHECK(describe_program_end(exited_9, "[vm] 9,0,9\n", true) ==
        "rank 0 (master) killed by signal 9 (Killed) and rank 2 (slave) killed by signal 9 (Killed) (mpiexec kills "
        "every other rank with SIGKILL once one ends and does not say which ended first)");
  // Several hosts: hydra's placement decides which rank a process is, so it is named by host.
  CHECK(describe_program_end(exited_9, "[a] 0,0 [b] 0,9\n", true) == "process 1 on b killed by signal 9 (Killed)");
  // No per-rank statuses: the launcher's own end, decoded.
  CHECK(describe_program_end(exited_9, "", true) == "mpiexec exited with status 9");
  CHECK(describe_program_end((128 + SIGKILL) << 8, "", true) == "mpiexec killed by signal 9 (Killed)");
  CHECK(describe_program_end(SIGTERM, "", false) == "smpirun killed by signal 15 (Terminated)");
  CHECK(describe_program_end(1 << 8, "", false) == "smpirun exited with status 1");
}

// Slow (a few seconds of wall clock: MPICH start-up and frames before the kill).
TEST_CASE("a SIGKILLed MPICH slave rank fails the run with exit 1, named by rank and signal", "[slow]") {
  const std::string dir = test::scratch_directory("fault_sigkill");
  test::write_file(dir + "/scenario.json",
                   R"({"name": "sigkill", "platform": ")" + test::source_path("platforms/vm_alpha.json") + R"(",
    "cycle": {"traffic": "worst_case", "bounce_limit": 3, "frames": 100000},
    "sweep": {"machines": [2], "photons": [1000]}, "output": "out"})");
  // Kill rank 2 (hydra's PMI_RANK in its environment) once frames are running.
  const std::string kill_rank_2 =
      "for i in $(seq 1 600); do grep -q 'frame .* done' log 2>/dev/null && break; sleep 0.1; done; "
      "for q in /proc/[0-9]*; do case $(readlink $q/cwd) in " +
      dir +
      "*) ;; *) continue;; esac; "
      "case $(readlink $q/exe) in *gisim_cycle_mpich) ;; *) continue;; esac; "
      "tr '\\0' '\\n' < $q/environ | grep -qx PMI_RANK=2 || continue; "
      "kill -KILL ${q#/proc/}; echo \"killed rank 2\"; break; done";
  const auto r = test::run_command("cd " + dir + " && { timeout 300 " + test::gisim_binary() +
                                   " run scenario.json --backend mpich --stall-timeout 60 > log 2>&1 & p=$!; " +
                                   kill_rank_2 + "; wait $p; echo \"exit=$?\"; cat log; }");
  INFO(r.output);
  CHECK(r.output.find("killed rank 2") != std::string::npos);
  CHECK(r.output.find("exit=1") != std::string::npos);
  // Alone, or beside a rank that mpiexec's cleanup killed first (then both are named).
  CHECK(r.output.find("the frame-cycle program failed: ") != std::string::npos);
  CHECK(r.output.find("rank 2 (slave) killed by signal 9 (Killed)") != std::string::npos);
  CHECK(r.output.find("exit status") == std::string::npos);
  CHECK_FALSE(fs::exists(dir + "/out"));
  CHECK(processes_in(dir) == "");  // the expansion names any left
}

// Slow (over 10 s: the grace the ranks get to leave MPI_Finalize).
TEST_CASE("MPICH ranks that hang in MPI_Finalize after writing every record are stopped and the run completes",
          "[slow]") {
  const std::string dir = test::scratch_directory("fault_finalize_hang");
  const std::string scenario = R"({"name": "finalize_hang", "platform": ")" +
                               test::source_path("platforms/vm_alpha.json") +
                               R"(", "cycle": {"traffic": "worst_case", "bounce_limit": 3, "frames": 2},
    "sweep": {"machines": [1], "photons": [1000]}, "output": "out"})";
  test::write_file(dir + "/scenario.json", scenario);
  // Real records, from a simulated run of the same scenario.
  auto r = test::run_command("cd " + dir + " && " + test::gisim_binary() + " run scenario.json --output simulated");
  REQUIRE(r.exit_code == 0);
  // A program that writes them as the frame-cycle program does, then never leaves (the UCX hang).
  test::write_file(dir + "/hangs_in_finalize.sh", "#!/bin/sh\ncp " + dir +
                                                      "/simulated/frames.jsonl \"$2.partial\" && "
                                                      "mv \"$2.partial\" \"$2\" 2>/dev/null; sleep 300\n");
  fs::permissions(dir + "/hangs_in_finalize.sh", fs::perms::owner_all);
  r = test::run_command("cd " + dir + " && GISIM_CYCLE_MPICH=" + dir + "/hangs_in_finalize.sh timeout 120 " +
                        test::gisim_binary() + " run scenario.json --backend mpich");
  INFO(r.output);
  CHECK(r.exit_code == 0);
  CHECK(r.output.find("a hang in MPI_Finalize") != std::string::npos);
  CHECK(test::read_file(dir + "/out/cells.csv") == test::read_file(dir + "/simulated/cells.csv"));
  CHECK(processes_in(dir) == "");  // the expansion names any left
}

TEST_CASE("a failed run removes out.work unless --keep-work, which says where it is") {
  const std::string dir = test::scratch_directory("fault_keep_work");
  test::write_file(dir + "/scenario.json", worst_case_scenario("[1000]", 1));
  // A frame-cycle program that fails at once stands in for any failing run.
  test::write_file(dir + "/fail.sh", "#!/bin/sh\necho 'rank failure for the test' >&2\nexit 3\n");
  fs::permissions(dir + "/fail.sh", fs::perms::owner_all);
  const std::string env = "cd " + dir + " && GISIM_CYCLE_MPICH=" + dir + "/fail.sh ";
  auto r = test::run_command(env + test::gisim_binary() + " run scenario.json --backend mpich");
  INFO(r.output);
  CHECK(r.exit_code == 1);
  CHECK_FALSE(fs::exists(dir + "/out.work"));
  r = test::run_command(env + test::gisim_binary() + " run scenario.json --backend mpich --keep-work");
  INFO(r.output);
  CHECK(r.exit_code == 1);
  CHECK(fs::exists(dir + "/out.work/run_plan.json"));
  CHECK(r.output.find("scratch folder is kept (--keep-work): out.work") != std::string::npos);
  CHECK_FALSE(fs::exists(dir + "/out"));
}

TEST_CASE("a space in the scenario and output paths does not break the SMPI backend") {
  const std::string dir = test::scratch_directory("fault_space") + "/with space";
  fs::create_directories(dir);
  std::string text = worst_case_scenario("[1000]", 1);
  text.replace(text.find("\"out\""), 5, "\"out folder\"");
  test::write_file(dir + "/a scenario.json", text);
  const auto r = test::run_command("cd '" + dir + "' && " + test::gisim_binary() + " run 'a scenario.json'");
  INFO(r.output);
  CHECK(r.exit_code == 0);
  CHECK(fs::exists(dir + "/out folder/cells.csv"));
}

namespace {

// A tmpfs of `size` mounted on `dir` for the test's life (root only; mounted() says whether it is).
class SmallDisk {
 public:
  SmallDisk(const std::string& dir, const std::string& size) : dir_(dir) {
    fs::create_directories(dir);
    mounted_ =
        geteuid() == 0 && test::run_command("mount -t tmpfs -o size=" + size + " tmpfs '" + dir + "'").exit_code == 0;
  }
  ~SmallDisk() {
    if (mounted_) test::run_command("umount -l '" + dir_ + "'");
  }
  bool mounted() const { return mounted_; }

 private:
  std::string dir_;
  bool mounted_ = false;
};

}  // namespace

TEST_CASE("a run that fills its disk names the path and the reason, and keeps its completed cells in out.partial") {
  const std::string dir = test::scratch_directory("fault_disk_full");
  const SmallDisk disk(dir + "/disk", "1m");
  if (!disk.mounted()) {
    WARN("not run: mounting a 1 MiB tmpfs needs root");
    return;
  }
  // 16 cells whose photon maps (~90-130 KB each) outgrow 1 MiB after about half of them.
  test::write_file(dir + "/s.json",
                   R"({"name": "disk_full", "platform": ")" + test::source_path("platforms/gigabit_beowulf.json") +
                       R"(", "scene": ")" + test::source_path("scenarios/scenes/analytic_point_plane.json") +
                       R"(", "devices": {"master": ")" + test::source_path("platforms/devices/cpu_core.json") +
                       R"(", "slave": ")" + test::source_path("platforms/devices/gtx680.json") + R"("},
    "cycle": {"traffic": "physical", "bounce_limit": 2, "frames": 1},
    "sweep": {"machines": {"from": 1, "to": 8}, "photons": [4000, 6000]},
    "outputs": {"photon_maps": true}, "output": "disk/out"})");
  const auto r = test::run_command("cd '" + dir + "' && timeout 120 " + test::gisim_binary() + " run s.json");
  INFO(r.output);
  CHECK(r.exit_code == 1);
  CHECK(r.output.find("disk/out.work/maps/") != std::string::npos);
  CHECK(r.output.find("No space left on device") != std::string::npos);
  CHECK(r.output.find("cells completed; they are kept in disk/out.partial") != std::string::npos);
  REQUIRE(fs::exists(dir + "/disk/out.partial/PARTIAL.md"));
  CHECK(test::read_file(dir + "/disk/out.partial/PARTIAL.md").find("the run failed") != std::string::npos);
  const auto summary = nlohmann::json::parse(test::read_file(dir + "/disk/out.partial/summary.json"));
  CHECK(summary.at("partial") == true);
  CHECK(summary.at("cells_completed").get<int>() >= 1);
  CHECK(summary.at("cells_completed").get<int>() < 16);
  CHECK_FALSE(fs::exists(dir + "/disk/out"));
  CHECK_FALSE(fs::exists(dir + "/disk/out.work"));
}

namespace {

// replicated on 4 slaves (2 partitions x 2 replicas), 300 short frames with a reply deadline on
// the wall clock, its photon map written: long enough on MPICH for a slave to be stopped mid-run.
std::string straggler_scenario(double deadline_s, const std::string& output) {
  return R"({"name": "straggler", "platform": ")" + test::source_path("platforms/gigabit_beowulf.json") +
         R"(", "scene": ")" + test::source_path("scenarios/scenes/cornell_mirror_glass.json") +
         R"(", "devices": {"master": ")" + test::source_path("platforms/devices/cpu_core.json") + R"(", "slave": ")" +
         test::source_path("platforms/devices/gtx680.json") + R"("},
    "cycle": {"traffic": "physical", "distribution": "replicated", "bounce_limit": 5, "frames": 300,
              "replication": {"replicas": 2, "leaves_per_partition": 2, "rebalance_every": 2,
                              "reply_deadline_s": )" +
         std::to_string(deadline_s) + R"(}},
    "sweep": {"machines": [4], "photons": [4000]}, "outputs": {"photon_maps": true}, "output": ")" +
         output + "\"}";
}

std::vector<FrameRecord> read_frame_records(const std::string& path) {
  std::vector<FrameRecord> records;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);)
    records.push_back(frame_record_from_json(nlohmann::json::parse(line)));
  return records;
}

struct StragglerRun {
  test::CommandResult result;
  std::vector<FrameRecord> frames;
  std::uint64_t abandoned = 0, dropped = 0;
};

// Runs the scenario on MPICH in `dir`; once frames are running, stops slave rank 2 with SIGSTOP and,
// when `stopped_s` >= 0, lets it go on (SIGCONT) after that many seconds.
StragglerRun run_with_stopped_slave(const std::string& dir, double stopped_s) {
  const std::string stop_rank_2 =
      "for i in $(seq 1 600); do grep -q 'frame [0-9]*/300 done' log 2>/dev/null && break; sleep 0.1; done; "
      "sleep 0.5; for q in /proc/[0-9]*; do case $(readlink $q/cwd) in " +
      dir +
      "*) ;; *) continue;; esac; "
      "case $(readlink $q/exe) in *gisim_cycle_mpich) ;; *) continue;; esac; "
      "tr '\\0' '\\n' < $q/environ | grep -qx PMI_RANK=2 || continue; "
      "kill -STOP ${q#/proc/}; echo \"stopped rank 2\"; " +
      (stopped_s >= 0 ? "sleep " + std::to_string(stopped_s) + "; kill -CONT ${q#/proc/}; echo \"continued rank 2\"; "
                      : std::string()) +
      "break; done";
  StragglerRun run;
  run.result = test::run_command("cd " + dir + " && { timeout 300 " + test::gisim_binary() +
                                 " run scenario.json --backend mpich --stall-timeout 60 > log 2>&1 & p=$!; " +
                                 stop_rank_2 + "; wait $p; echo \"exit=$?\"; cat log; }");
  if (fs::exists(dir + "/out/frames.jsonl")) {
    run.frames = read_frame_records(dir + "/out/frames.jsonl");
    for (const auto& f : run.frames) {
      run.abandoned += f.attempts_abandoned;
      run.dropped += f.slaves_dropped;
    }
  }
  return run;
}

// The same scenario on SMPI (where the deadline is not used): the map and budgets a run without
// the fault gives.
std::vector<FrameRecord> reference_run(const std::string& dir) {
  const auto r = test::run_command("cd " + dir + " && " + test::gisim_binary() + " run scenario.json --output smpi");
  REQUIRE(r.exit_code == 0);
  return read_frame_records(dir + "/smpi/frames.jsonl");
}

void check_whole_and_conserved(const StragglerRun& run, const std::vector<FrameRecord>& reference,
                               const std::string& dir) {
  REQUIRE(run.frames.size() == 300);
  for (std::size_t f = 0; f < run.frames.size(); ++f) {
    INFO("frame " << f);
    CHECK(run.frames[f].budget.terminated() == 4000);
    CHECK(run.frames[f].budget.hits_stored == reference[f].budget.hits_stored);
    CHECK(run.frames[f].budget.escaped == reference[f].budget.escaped);
  }
  CHECK(test::same_hits(test::sorted_photon_map(dir + "/smpi/photon_maps/cell0.hits"),
                        test::sorted_photon_map(dir + "/out/photon_maps/cell0.hits")));
}

}  // namespace

// Slow (about 25 s: 300 frames on MPICH, then the grace the ranks get to leave MPI_Finalize).
TEST_CASE(
    "replicated on MPICH goes on past a slave stopped for good: it is dropped and its frame runs again with the map "
    "whole",
    "[slow]") {
  const std::string dir = test::scratch_directory("fault_replicated_stopped");
  test::write_file(dir + "/scenario.json", straggler_scenario(1.0, "out"));
  const auto reference = reference_run(dir);
  const StragglerRun run = run_with_stopped_slave(dir, -1);
  INFO(run.result.output);
  CHECK(run.result.output.find("stopped rank 2") != std::string::npos);
  CHECK(run.result.output.find("exit=0") != std::string::npos);
  CHECK(run.result.output.find("slave rank 2 gave no answer within 1 s of wall clock") != std::string::npos);
  CHECK(run.dropped == 1);
  CHECK(run.abandoned >= 1);
  check_whole_and_conserved(run, reference, dir);
  CHECK(processes_in(dir) == "");  // the stopped rank too
}

// Slow (about 10 s of MPICH frames).
TEST_CASE("a replicated slave that runs again after being dropped sits out the cell and its late answers are discarded",
          "[slow]") {
  const std::string dir = test::scratch_directory("fault_replicated_straggler");
  test::write_file(dir + "/scenario.json", straggler_scenario(1.0, "out"));
  const auto reference = reference_run(dir);
  const StragglerRun run = run_with_stopped_slave(dir, 4.0);
  INFO(run.result.output);
  CHECK(run.result.output.find("continued rank 2") != std::string::npos);
  CHECK(run.result.output.find("exit=0") != std::string::npos);
  CHECK(run.dropped == 1);
  // It settled what it had in flight: no rank was left hanging in MPI_Finalize.
  CHECK(run.result.output.find("a hang in MPI_Finalize") == std::string::npos);
  check_whole_and_conserved(run, reference, dir);
}

// Slow (about 10 s of MPICH frames). Stopped for longer than the deadline but less than twice it:
// it answers when asked, so it is kept and the deadline doubles.
TEST_CASE("a replicated slave slower than the deadline that answers when asked is kept and the deadline doubles",
          "[slow]") {
  const std::string dir = test::scratch_directory("fault_replicated_slow");
  test::write_file(dir + "/scenario.json", straggler_scenario(2.0, "out"));
  const auto reference = reference_run(dir);
  const StragglerRun run = run_with_stopped_slave(dir, 3.0);
  INFO(run.result.output);
  CHECK(run.result.output.find("exit=0") != std::string::npos);
  CHECK(run.result.output.find("the deadline is now 4 s of wall clock") != std::string::npos);
  CHECK(run.abandoned >= 1);
  CHECK(run.dropped == 0);
  check_whole_and_conserved(run, reference, dir);
}
