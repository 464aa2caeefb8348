#include "launcher.hpp"

#include "json_reader.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <sys/wait.h>

namespace gisim {

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

namespace {

std::vector<FrameRecord> read_frame_records(const std::string& path) {
  std::ifstream in(path);
  // SMPI exits 0 even after MPI_Abort; the records, renamed into place only when complete, tell.
  if (!in) throw std::runtime_error("the frame-cycle program failed: it wrote no frame records to " + path +
                                    " (its messages are above)");
  std::vector<FrameRecord> out;
  std::string line;
  while (std::getline(in, line))
    if (!line.empty()) out.push_back(frame_record_from_json(nlohmann::json::parse(line)));
  return out;
}

}  // namespace

std::string program_path(const char* environment_variable, const std::string& built_path) {
  const char* env = std::getenv(environment_variable);
  return env && *env ? env : built_path;
}

std::string cycle_program_path(Backend backend) {
  return backend == Backend::Smpi ? program_path("GISIM_CYCLE_SMPI", GISIM_CYCLE_SMPI_PATH)
                                  : program_path("GISIM_CYCLE_MPICH", GISIM_CYCLE_MPICH_PATH);
}

std::string mpiexec_command(const MpichLaunch& mpich, int ranks) {
  std::string cmd = "mpiexec.mpich";
  if (!mpich.hostfile.empty()) cmd += " -f " + shell_quote(mpich.hostfile);
  for (const auto& a : mpich.arguments) cmd += " " + shell_quote(a);
  return cmd + " -n " + std::to_string(ranks);
}

std::string smpirun_command(const GeneratedPlatform& g, int ranks) {
  std::ostringstream cmd;
  // Modelled compute only (design principle 2): no measured CPU bursts, no wall-clock reads.
  cmd << "smpirun -platform " << shell_quote(g.xml_path) << " -hostfile " << shell_quote(g.hostfile_path)
      << " -np " << ranks << " -no-privatize --cfg=smpi/simulate-computation:no --cfg=smpi/wtime:0";
  for (const auto& c : g.smpirun_config) cmd << " --cfg=" << shell_quote(c);
  cmd << " --log=root.thres:warning";
  return cmd.str();
}

double run_command_line(const std::string& command) {
  const auto start = std::chrono::steady_clock::now();
  const int status = std::system(command.c_str());
  if (status == -1 || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw std::runtime_error("command failed (exit status " + std::to_string(status) + "): " + command);
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

LaunchResult launch_cycle(const RunPlan& plan, const PlatformModel& platform, const std::string& work_directory,
                          Backend backend, const ProgressCallback& progress, const MpichLaunch& mpich) {
  namespace fs = std::filesystem;
  fs::create_directories(work_directory);
  const std::string plan_path = work_directory + "/run_plan.json";
  const std::string frames_path = work_directory + "/frames.jsonl";
  fs::remove(frames_path);
  write_run_plan(plan, plan_path);
  const int ranks = plan.max_machines() + 1;
  const std::string program = cycle_program_path(backend);
  if (!fs::exists(program)) throw std::runtime_error(program + ": frame-cycle program not built (run tools/build.sh)");

  std::ostringstream cmd;
  if (backend == Backend::Smpi) {
    const GeneratedPlatform g = generate_simgrid_platform(platform, plan.max_machines(), work_directory);
    cmd << smpirun_command(g, ranks) << " " << shell_quote(program);
  } else {
    cmd << mpiexec_command(mpich, ranks) << " " << shell_quote(program);
  }
  cmd << " " << shell_quote(plan_path) << " " << shell_quote(frames_path);

  const auto start = std::chrono::steady_clock::now();
  FILE* pipe = popen(cmd.str().c_str(), "r");
  if (!pipe) throw std::runtime_error("cannot start: " + cmd.str());
  char line[4096];
  while (std::fgets(line, sizeof line, pipe)) {
    std::size_t done = 0, total = 0;
    if (std::sscanf(line, "gisim-progress %zu %zu", &done, &total) == 2) {
      if (progress) progress(done, total);
    } else {
      std::fputs(line, stdout);
    }
  }
  const int status = pclose(pipe);
  LaunchResult result;
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (status == -1 || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw std::runtime_error("the frame-cycle program failed (exit status " + std::to_string(status) + "): " + cmd.str());
  result.frames = read_frame_records(frames_path);
  return result;
}

}  // namespace gisim
