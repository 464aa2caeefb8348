#include "frontend/launch/launcher.hpp"

#include "frontend/input/install_paths.hpp"
#include "frontend/launch/process_tree.hpp"
#include "frontend/launch/smpi_allocator.hpp"
#include "json_reader.hpp"

#include <poll.h>
#include <spawn.h>
#include <sys/signalfd.h>
#include <sys/wait.h>
#include <unistd.h>
#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <regex>
#include <sstream>
#include <stdexcept>

namespace gisim {

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

namespace {

// The completed cells' records an interrupted program left (none when it completed no cell). The
// program was ended at an arbitrary point, so a last line it was still writing is dropped.
std::vector<FrameRecord> read_completed_cells(const std::string& frames_path) {
  std::ifstream in(completed_cells_path(frames_path));
  std::vector<FrameRecord> out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
    if (j.is_discarded()) break;
    out.push_back(frame_record_from_json(j));
  }
  return out;
}

std::vector<FrameRecord> read_frame_records(const std::string& path, std::size_t cells_planned) {
  std::ifstream in(path);
  // SMPI exits 0 even after MPI_Abort; the records, renamed into place only when complete, tell.
  if (!in)
    throw LaunchFailed("the frame-cycle program failed before it wrote the sweep's frame records to " + path +
                           " (its messages are above)",
                       read_completed_cells(path), cells_planned);
  std::vector<FrameRecord> out;
  std::string line;
  while (std::getline(in, line))
    if (!line.empty()) out.push_back(frame_record_from_json(nlohmann::json::parse(line)));
  return out;
}

}  // namespace

std::string cycle_program_path(Backend backend) {
  const char* env = std::getenv(backend == Backend::Smpi ? "GISIM_CYCLE_SMPI" : "GISIM_CYCLE_MPICH");
  if (env && *env) return env;
  return program_beside_executable(backend == Backend::Smpi ? "gisim_cycle_smpi.so" : "gisim_cycle_mpich");
}

std::string program_path(const char* environment_variable, const std::string& program_name) {
  const char* env = std::getenv(environment_variable);
  return env && *env ? env : program_beside_executable(program_name);
}

std::string mpiexec_command(const MpichLaunch& mpich, int ranks) {
  std::string cmd = "mpiexec.mpich";
  if (!mpich.hostfile.empty()) cmd += " -f " + shell_quote(std::filesystem::absolute(mpich.hostfile));
  for (const auto& a : mpich.arguments) cmd += " " + shell_quote(a);
  return cmd + " -n " + std::to_string(ranks);
}

namespace {

// A raw wait status in words: "killed by signal 9 (Killed)" or "exited with status 3".
std::string wait_status_words(int status) {
  if (WIFSIGNALED(status))
    return "killed by signal " + std::to_string(WTERMSIG(status)) + " (" + strsignal(WTERMSIG(status)) + ")";
  if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
  return "ended (wait status " + std::to_string(status) + ")";
}

struct ProcessEnd {
  std::string who;  // "rank 2 (slave)", or "process 1 on HOST" when the ranks span several hosts
  int status = 0;   // raw wait status
};

}  // namespace

std::string describe_program_end(int wait_status, const std::string& exit_codes, bool mpich) {
  const std::regex group(R"(\[([^\]]+)\]\s+(-?[0-9]+(,-?[0-9]+)*))");
  std::vector<std::pair<std::string, std::vector<int>>> hosts;
  for (auto it = std::sregex_iterator(exit_codes.begin(), exit_codes.end(), group); it != std::sregex_iterator();
       ++it) {
    std::vector<int> statuses;
    std::stringstream list((*it)[2].str());
    for (std::string item; std::getline(list, item, ',');) statuses.push_back(std::stoi(item));
    hosts.emplace_back((*it)[1].str(), std::move(statuses));
  }
  std::vector<ProcessEnd> bad;
  for (const auto& [host, statuses] : hosts)
    for (std::size_t i = 0; i < statuses.size(); ++i) {
      if (statuses[i] == 0) continue;
      // One host: its processes are the ranks in order. Several: hydra's placement decides which
      // rank each is, so the host and local index are named instead.
      const std::string who = hosts.size() == 1 ? "rank " + std::to_string(i) + (i == 0 ? " (master)" : " (slave)")
                                                : "process " + std::to_string(i) + " on " + host;
      bad.push_back({who, statuses[i]});
    }
  if (bad.empty()) {
    const std::string launcher = mpich ? "mpiexec" : "smpirun";
    if (WIFEXITED(wait_status) && WEXITSTATUS(wait_status) > 128)  // sh reports a killed command as 128 + N
      return launcher + " killed by signal " + std::to_string(WEXITSTATUS(wait_status) - 128) + " (" +
             strsignal(WEXITSTATUS(wait_status) - 128) + ")";
    return launcher + " " + wait_status_words(wait_status);
  }
  // mpiexec ends the other ranks with SIGKILL: a rank that exited, or died of another signal, ended
  // by itself and is the cause; only SIGKILLs leave the first one unknown.
  std::vector<ProcessEnd> cause;
  for (const auto& e : bad)
    if (!(WIFSIGNALED(e.status) && WTERMSIG(e.status) == SIGKILL)) cause.push_back(e);
  if (cause.empty()) cause = bad;
  std::string out;
  for (std::size_t i = 0; i < cause.size(); ++i) {
    if (i > 0) out += i + 1 == cause.size() ? " and " : ", ";
    out += cause[i].who + " " + wait_status_words(cause[i].status);
  }
  if (cause.size() > 1)
    out += " (mpiexec kills every other rank with SIGKILL once one ends and does not say which ended first)";
  return out;
}

namespace {

// SimGrid's SMPI runner: GISIM_SMPIMAIN when set, else where libsimgrid-dev installs it (CMake asks
// pkg-config).
std::string smpimain_path() {
  const char* named = std::getenv("GISIM_SMPIMAIN");
  return named ? named : GISIM_SMPIMAIN;
}

}  // namespace

std::string smpi_command(const std::string& platform_xml, const std::string& hostfile, int ranks,
                         const SmpiOptions& cfg, const std::string& program, const std::string& arguments) {
  // Modelled compute only (design principle 2): no measured CPU bursts, no wall-clock reads.
  std::ostringstream options;
  options << " --cfg=smpi/simulate-computation:no --cfg=smpi/wtime:0";
  for (const auto& c : cfg) options << " --cfg=" << shell_quote(c.key + ":" + c.value);
  options << " --log=root.thres:warning";
  std::ostringstream cmd;
  cmd << allocator_environment(smpi_allocator());
  if (const std::string smpimain = smpimain_path(); std::filesystem::exists(smpimain)) {
    // What smpirun would start, without its shell script around it (its forks cost each launch):
    // its options as it sets them (no privatization, the hostfile's first RANKS hosts, its default
    // precision and model, which the platform's own options then override).
    cmd << "SMPI_GLOBAL_SIZE=" << ranks << " exec " << shell_quote(smpimain) << " " << shell_quote(program)
        << " --cfg=smpi/privatization:no --cfg=smpi/np:" << ranks << " --cfg=smpi/hostfile:" << shell_quote(hostfile)
        << " --cfg=surf/precision:1e-9 --cfg=network/model:SMPI" << options.str() << " " << shell_quote(platform_xml);
  } else {
    cmd << "smpirun -platform " << shell_quote(platform_xml) << " -hostfile " << shell_quote(hostfile) << " -np "
        << ranks << " -no-privatize" << options.str() << " " << shell_quote(program);
  }
  if (!arguments.empty()) cmd << " " << arguments;
  return cmd.str();
}

double run_command_line(const std::string& command) {
  const auto start = std::chrono::steady_clock::now();
  const int status = std::system(command.c_str());
  if (status == -1 || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw std::runtime_error("command failed (exit status " + std::to_string(status) + "): " + command);
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

namespace {

// Splits "key:value" as the platform model writes its own smpirun options.
SmpiOption option_from_cfg(const std::string& cfg) {
  const auto colon = cfg.find(':');
  return {cfg.substr(0, colon), colon == std::string::npos ? "" : cfg.substr(colon + 1)};
}

// The frame-cycle program, started by `sh -c` in its own process group so that gisim can end it
// and everything it started, with gisim's termination signals unblocked again in it.
struct ChildProcess {
  pid_t pid = -1;
  int output_fd = -1;  // its stdout
};

ChildProcess start_child(const std::string& command) {
  int fds[2];
  if (pipe(fds) != 0) throw std::runtime_error("cannot create a pipe for: " + command);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[1], STDOUT_FILENO);
  posix_spawn_file_actions_addclose(&actions, fds[0]);
  posix_spawn_file_actions_addclose(&actions, fds[1]);
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  sigset_t none;
  sigemptyset(&none);
  posix_spawnattr_setsigmask(&attributes, &none);
  posix_spawnattr_setpgroup(&attributes, 0);
  posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETPGROUP);
  const char* argv[] = {"sh", "-c", command.c_str(), nullptr};
  ChildProcess child;
  const int error = posix_spawn(&child.pid, "/bin/sh", &actions, &attributes, const_cast<char* const*>(argv), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attributes);
  close(fds[1]);
  if (error != 0) {
    close(fds[0]);
    throw std::runtime_error("cannot start: " + command);
  }
  child.output_fd = fds[0];
  return child;
}

// Blocks the termination signals while a launch runs and hands them to the read loop as a file
// descriptor, so an interrupted run can end its simulation and say where its work folder is.
class TerminationSignals {
 public:
  TerminationSignals() {
    sigemptyset(&set_);
    for (int s : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&set_, s);
    sigprocmask(SIG_BLOCK, &set_, &previous_);
    fd_ = signalfd(-1, &set_, SFD_CLOEXEC);
  }
  ~TerminationSignals() {
    if (fd_ >= 0) close(fd_);
    sigprocmask(SIG_SETMASK, &previous_, nullptr);
  }
  int fd() const { return fd_; }
  int take() const {
    signalfd_siginfo info{};
    return read(fd_, &info, sizeof info) == ssize_t(sizeof info) ? int(info.ssi_signo) : 0;
  }

 private:
  sigset_t set_, previous_;
  int fd_ = -1;
};

// Reads the program's stdout line by line: progress lines update `status`, others are passed on.
class OutputReader {
 public:
  OutputReader(const RunPlan& plan, Backend backend, const ProgressCallback& progress, const LaunchOptions& options,
               std::chrono::steady_clock::time_point start)
      : plan_(plan), progress_(progress), options_(options), start_(start) {
    status_.simulated = backend == Backend::Smpi;
    status_.label = options.label;
    status_.cells_total = plan.cells.size();
    status_.frames_total = plan.cells.size() * std::size_t(plan.cycle.frames);
  }

  void take(const char* data, std::size_t n) {
    pending_.append(data, n);
    for (std::size_t eol; (eol = pending_.find('\n')) != std::string::npos;) {
      line(pending_.substr(0, eol + 1));
      pending_.erase(0, eol + 1);
    }
  }
  // What mpiexec printed after "Exit codes:" (each rank's raw wait status, per host).
  const std::string& exit_codes() const { return exit_codes_; }
  // Wall seconds since the program last said a cell or frame began or ended (or since the start).
  double seconds_since_progress() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - last_progress_).count();
  }
  void report() {
    if (!options_.status) return;
    status_.wall_s = seconds_since_start();
    // Reading every process's /proc entries costs milliseconds of CPU: once a frame, it took a core
    // from the MPICH ranks of real runs on a small machine and lengthened their frames. Once a second.
    if (last_memory_sample_s_ < 0 || status_.wall_s - last_memory_sample_s_ >= kMemorySampleInterval_s) {
      status_.memory_bytes = process_tree_resident_bytes(getpid());
      last_memory_sample_s_ = status_.wall_s;
    }
    options_.status(status_);
  }

 private:
  double seconds_since_start() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
  void line(const std::string& text) {
    std::size_t done = 0, total = 0;
    int cell = 0, frame = 0;
    double clock_s = 0;
    if (text.rfind("gisim-", 0) == 0) last_progress_ = std::chrono::steady_clock::now();
    // mpiexec -print-all-exitcodes: "[mpiexec@HOST] Exit codes: [HOST] S0,S1,..." (a line per host
    // after the first), kept for the failure message, not shown.
    const auto codes_at = text.find("] Exit codes: ");
    if (text.rfind("[mpiexec@", 0) == 0 && codes_at != std::string::npos) {
      exit_codes_ += text.substr(codes_at + 14);
      in_exit_codes_ = true;
      return;
    }
    if (in_exit_codes_ && std::regex_match(text, host_codes_)) {
      exit_codes_ += text;
      return;
    }
    in_exit_codes_ = false;
    if (std::sscanf(text.c_str(), "gisim-progress %zu %zu", &done, &total) == 2) {
      status_.cells_done = done;
      if (progress_) progress_(done, total);
    } else if (std::sscanf(text.c_str(), "gisim-cell-start %d", &cell) == 1 && cell >= 0 &&
               std::size_t(cell) < plan_.cells.size()) {
      if (status_.setup_wall_s < 0) status_.setup_wall_s = seconds_since_start();
      status_.cell = cell;
      status_.cell_machines = plan_.cells[std::size_t(cell)].machines;
      status_.cell_photons = plan_.cells[std::size_t(cell)].photons;
      status_.cell_frames_done = 0;
    } else if (std::sscanf(text.c_str(), "gisim-frame %d %d %lf", &cell, &frame, &clock_s) == 3) {
      ++status_.frames_done;
      status_.cell_frames_done = frame + 1;
      status_.simulated_s = clock_s;
      report();
    } else {
      std::fputs(text.c_str(), stdout);
      std::fflush(stdout);
    }
  }

  const RunPlan& plan_;
  const ProgressCallback& progress_;
  const LaunchOptions& options_;
  std::chrono::steady_clock::time_point start_, last_progress_ = start_;
  static constexpr double kMemorySampleInterval_s = 1.0;  // wall clock
  double last_memory_sample_s_ = -1;
  LaunchStatus status_;
  std::string pending_;
  std::string exit_codes_;
  bool in_exit_codes_ = false;
  const std::regex host_codes_{R"(\[[^\]]+\]\s+-?[0-9]+(,-?[0-9]+)*\s*)"};
};

// Wall seconds the MPICH ranks get to leave MPI_Finalize once every record is written; a healthy
// run takes well under one.
constexpr double kFinalizeGraceS = 10.0;

// Ends the program, its process group and every process it started: politely first (a stopped rank
// is continued so that it can take the signal), then for good. Returns once none of them runs.
void end_process_group(pid_t pid) {
  const std::vector<StartedProcess> started = started_processes(process_descendants(pid));
  kill(-pid, SIGTERM);
  for (const auto& p : started) {
    signal_process(p, SIGTERM);
    signal_process(p, SIGCONT);
  }
  bool ended = false;
  for (int i = 0; i < 50 && !ended; ++i) {
    int status = 0;
    ended = waitpid(pid, &status, WNOHANG) == pid;
    if (!ended) usleep(100000);
  }
  kill(-pid, SIGKILL);
  // The program is gisim's only child, so everything below gisim is the program's: ranks launched
  // since the first look, and (adopted) ranks whose launcher died, are ended too.
  kill_every_descendant(10.0);
  if (!ended) waitpid(pid, nullptr, 0);
}

}  // namespace

SmpiOptions platform_smpi_options(const GeneratedPlatform& generated) {
  SmpiOptions own;
  for (const auto& c : generated.smpirun_config) own.push_back(option_from_cfg(c));
  return own;
}

SmpiOptions smpirun_options(const GeneratedPlatform& generated, const PlatformModel& platform,
                            const SmpiOptions& user) {
  return merge_smpi_options(merge_smpi_options(platform_smpi_options(generated), scale_smpi_defaults(platform)), user);
}

LaunchResult launch_cycle(const RunPlan& plan, const PlatformModel& platform, const std::string& work_directory,
                          Backend backend, const ProgressCallback& progress, const LaunchOptions& options) {
  namespace fs = std::filesystem;
  fs::create_directories(work_directory);
  const std::string plan_path = work_directory + "/run_plan.json";
  const std::string frames_path = work_directory + "/frames.jsonl";
  fs::remove(frames_path);
  fs::remove(completed_cells_path(frames_path));
  write_run_plan(plan, plan_path);
  const int ranks = plan.max_machines() + 1;
  const std::string program = cycle_program_path(backend);
  if (!fs::exists(program)) throw std::runtime_error(program + ": frame-cycle program not built (run tools/build.sh)");

  // smpirun (where SimGrid's smpimain is not found) passes the program's arguments on unquoted, so
  // a space in a path splits it: run in the work folder and name its files relative to it.
  LaunchResult result;
  std::ostringstream cmd;
  cmd << "cd " << shell_quote(work_directory) << " && ";
  const std::string arguments =
      shell_quote(fs::path(plan_path).filename()) + " " + shell_quote(fs::path(frames_path).filename());
  if (backend == Backend::Smpi) {
    const GeneratedPlatform g = generate_simgrid_platform(platform, plan.max_machines(), work_directory);
    result.smpirun_cfg = smpirun_options(g, platform, options.smpi);
    result.smpi_allocator = smpi_allocator();
    cmd << smpi_command(fs::path(g.xml_path).filename(), fs::path(g.hostfile_path).filename(), ranks,
                        result.smpirun_cfg, fs::absolute(program), arguments);
  } else {
    // Each rank's own wait status, printed by mpiexec as it ends: which rank failed, and how.
    cmd << "mpiexec.mpich -print-all-exitcodes"
        << mpiexec_command(options.mpich, ranks).substr(std::strlen("mpiexec.mpich")) << " "
        << shell_quote(fs::absolute(program)) << " " << arguments;
  }

  const auto start = std::chrono::steady_clock::now();
  const TerminationSignals signals;
  const AdoptOrphans adopt_orphans;
  const ChildProcess child = start_child(cmd.str());
  OutputReader reader(plan, backend, progress, options, start);
  int caught = 0;
  bool stalled = false;
  bool hung_after_records = false;
  std::optional<std::chrono::steady_clock::time_point> records_written;
  auto last_report = start;
  const double poll_s = options.stall_timeout_s > 0 ? std::min(options.status_interval_s, options.stall_timeout_s / 4)
                                                    : options.status_interval_s;
  for (;;) {
    pollfd fds[2] = {{child.output_fd, POLLIN, 0}, {signals.fd(), POLLIN, 0}};
    const int wait_ms = std::max(1, int(poll_s * 1000));
    const int ready = poll(fds, signals.fd() >= 0 ? 2 : 1, wait_ms);
    if (ready < 0 && errno != EINTR) break;
    if (ready > 0 && (fds[1].revents & POLLIN)) {
      caught = signals.take();
      if (caught) break;
    }
    if (ready > 0 && (fds[0].revents & (POLLIN | POLLHUP))) {
      char data[4096];
      const ssize_t n = read(child.output_fd, data, sizeof data);
      if (n <= 0) break;  // the program closed its output: it has ended
      reader.take(data, std::size_t(n));
    }
    const auto now = std::chrono::steady_clock::now();
    // The program renames its records into place once every cell is done, just before MPI_Finalize.
    if (backend == Backend::Mpich && !records_written && fs::exists(frames_path)) records_written = now;
    if (records_written && std::chrono::duration<double>(now - *records_written).count() > kFinalizeGraceS) {
      hung_after_records = true;
      break;
    }
    if (options.stall_timeout_s > 0 && reader.seconds_since_progress() > options.stall_timeout_s) {
      stalled = true;
      break;
    }
    if (std::chrono::duration<double>(now - last_report).count() >= options.status_interval_s) {
      reader.report();
      last_report = now;
    }
  }
  close(child.output_fd);
  if (caught || stalled) {
    end_process_group(child.pid);
    std::vector<FrameRecord> completed = read_completed_cells(frames_path);
    const std::size_t cells_done = completed.size() / std::size_t(std::max(1, plan.cycle.frames));
    const std::string where =
        " after " + std::to_string(cells_done) + " of " + std::to_string(plan.cells.size()) + " cells";
    if (stalled) {
      std::ostringstream timeout;  // as the user wrote it: --stall-timeout 0.5 says 0.5, not 0
      timeout << options.stall_timeout_s;
      throw LaunchFailed("the frame-cycle program made no progress for " + timeout.str() +
                             " s of wall clock (a stopped or hung rank?) and was stopped" + where +
                             "; allowed: --stall-timeout SECONDS, 0 to wait as long as it takes",
                         std::move(completed), plan.cells.size());
    }
    throw LaunchInterrupted(std::string("interrupted by ") + strsignal(caught) + "; the simulation was ended" + where,
                            caught, std::move(completed), plan.cells.size());
  }
  int status = 0;
  if (hung_after_records) {
    end_process_group(child.pid);
    std::cerr << "gisim: warning: the MPICH ranks had not ended " << int(kFinalizeGraceS)
              << " s (wall clock) after writing every cell's frame records: a hang in MPI_Finalize (seen with "
                 "UCX's TCP transport, openucx/ucx#8738). They were stopped; the records are complete.\n";
  } else {
    waitpid(child.pid, &status, 0);
  }
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!hung_after_records && (!WIFEXITED(status) || WEXITSTATUS(status) != 0))
    throw LaunchFailed("the frame-cycle program failed: " +
                           describe_program_end(status, reader.exit_codes(), backend == Backend::Mpich) +
                           " (its messages are above): " + cmd.str(),
                       read_completed_cells(frames_path), plan.cells.size());
  result.frames = read_frame_records(frames_path, plan.cells.size());
  return result;
}

}  // namespace gisim
