#include "launcher.hpp"

#include "json_reader.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/signalfd.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>

namespace gisim {

namespace {

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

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

struct ChildOutcome {
  int status = -1;  // waitpid's
  bool interrupted = false, stalled = false;
  std::size_t cells_done = 0;
};

// Stops the child's process group: TERM, then KILL after a grace period (a SIGSTOPped rank ignores
// TERM until continued).
void stop_group(pid_t group) {
  ::kill(-group, SIGTERM);
  ::kill(-group, SIGCONT);
  for (int i = 0; i < 50; ++i) {
    if (::waitpid(group, nullptr, WNOHANG) != 0) break;  // the shell is gone (or reaped below)
    ::usleep(100000);
  }
  ::kill(-group, SIGKILL);
}

// Runs `command` under /bin/sh in its own process group with its stdout read here: progress lines
// go to `progress`, other lines to our stdout. SIGINT and SIGTERM are taken through a signalfd (no
// handler, no global flag) and stop the group; so does a stall of `stall_timeout_s` between cells.
ChildOutcome run_watched(const std::string& command, const ProgressCallback& progress, double stall_timeout_s) {
  sigset_t stop_signals, previous;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  if (sigprocmask(SIG_BLOCK, &stop_signals, &previous) != 0) throw std::runtime_error("sigprocmask failed");
  const int sig_fd = signalfd(-1, &stop_signals, SFD_CLOEXEC);
  int out[2];
  if (sig_fd < 0 || pipe2(out, O_CLOEXEC) != 0) {
    sigprocmask(SIG_SETMASK, &previous, nullptr);
    throw std::runtime_error("cannot start: " + command);
  }
  const pid_t pid = fork();
  if (pid == 0) {
    setpgid(0, 0);
    sigprocmask(SIG_SETMASK, &previous, nullptr);
    dup2(out[1], STDOUT_FILENO);
    const int null_in = open("/dev/null", O_RDONLY);
    if (null_in >= 0) dup2(null_in, STDIN_FILENO);
    execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  ChildOutcome o;
  if (pid < 0) {
    close(out[0]);
    close(out[1]);
    close(sig_fd);
    sigprocmask(SIG_SETMASK, &previous, nullptr);
    throw std::runtime_error("cannot start: " + command);
  }
  setpgid(pid, pid);
  close(out[1]);
  std::string pending;
  auto last_progress = std::chrono::steady_clock::now();
  bool open_pipe = true;
  while (open_pipe) {
    pollfd fds[2] = {{out[0], POLLIN, 0}, {sig_fd, POLLIN, 0}};
    const int wait_ms = stall_timeout_s > 0 && !o.interrupted && !o.stalled ? 1000 : -1;
    const int ready = poll(fds, 2, wait_ms);
    if (ready < 0 && errno != EINTR) break;
    if (fds[1].revents & POLLIN) {
      signalfd_siginfo info;
      if (read(sig_fd, &info, sizeof info) > 0 && !o.interrupted && !o.stalled) {
        o.interrupted = true;
        std::fprintf(stderr, "\ngisim: interrupted: stopping the ranks\n");
        stop_group(pid);
      }
    }
    if (fds[0].revents & (POLLIN | POLLHUP)) {
      char buffer[4096];
      const ssize_t n = read(out[0], buffer, sizeof buffer);
      if (n <= 0) {
        open_pipe = false;
      } else {
        pending.append(buffer, std::size_t(n));
        for (std::size_t nl; (nl = pending.find('\n')) != std::string::npos; pending.erase(0, nl + 1)) {
          const std::string line = pending.substr(0, nl + 1);
          std::size_t done = 0, total = 0;
          if (std::sscanf(line.c_str(), "gisim-progress %zu %zu", &done, &total) == 2) {
            o.cells_done = done;
            last_progress = std::chrono::steady_clock::now();
            if (progress && !o.interrupted) progress(done, total);
          } else {
            std::fputs(line.c_str(), stdout);
          }
        }
      }
    }
    const double quiet_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - last_progress).count();
    if (stall_timeout_s > 0 && quiet_s > stall_timeout_s && !o.interrupted && !o.stalled) {
      o.stalled = true;
      stop_group(pid);
    }
  }
  if (!pending.empty()) std::fputs(pending.c_str(), stdout);
  int status = 0;
  o.status = waitpid(pid, &status, 0) == pid ? status : -1;
  close(out[0]);
  close(sig_fd);
  sigprocmask(SIG_SETMASK, &previous, nullptr);
  return o;
}

}  // namespace

std::string cycle_program_path(Backend backend) {
  const char* env = std::getenv(backend == Backend::Smpi ? "GISIM_CYCLE_SMPI" : "GISIM_CYCLE_MPICH");
  if (env && *env) return env;
  return backend == Backend::Smpi ? GISIM_CYCLE_SMPI_PATH : GISIM_CYCLE_MPICH_PATH;
}

LaunchResult launch_cycle(const RunPlan& plan, const PlatformModel& platform, const std::string& work_directory,
                          Backend backend, const ProgressCallback& progress, double stall_timeout_s) {
  namespace fs = std::filesystem;
  fs::create_directories(work_directory);
  const std::string plan_path = work_directory + "/run_plan.json";
  const std::string frames_path = work_directory + "/frames.jsonl";
  fs::remove(frames_path);
  fs::remove(frames_path + ".cells");
  write_run_plan(plan, plan_path);
  const int ranks = plan.max_machines() + 1;
  const std::string program = cycle_program_path(backend);
  if (!fs::exists(program)) throw std::runtime_error(program + ": frame-cycle program not built (run tools/build.sh)");

  // smpirun passes the program's arguments on unquoted, so a space in a path splits it: run in the
  // work folder and name its files relative to it (plain names, no spaces).
  std::ostringstream cmd;
  cmd << "cd " << shell_quote(work_directory) << " && ";
  if (backend == Backend::Smpi) {
    const GeneratedPlatform g = generate_simgrid_platform(platform, plan.max_machines(), work_directory);
    // Modelled compute only (design principle 2): no measured CPU bursts, no wall-clock reads.
    cmd << "smpirun -platform " << shell_quote(fs::path(g.xml_path).filename()) << " -hostfile "
        << shell_quote(fs::path(g.hostfile_path).filename()) << " -np " << ranks
        << " -no-privatize --cfg=smpi/simulate-computation:no --cfg=smpi/wtime:0";
    for (const auto& c : g.smpirun_config) cmd << " --cfg=" << c;
    cmd << " --log=root.thres:warning " << shell_quote(fs::absolute(program));
  } else {
    cmd << "mpiexec.mpich -n " << ranks << " " << shell_quote(fs::absolute(program));
  }
  cmd << " " << shell_quote(fs::path(plan_path).filename()) << " " << shell_quote(fs::path(frames_path).filename());

  const auto start = std::chrono::steady_clock::now();
  const ChildOutcome outcome = run_watched(cmd.str(), progress, stall_timeout_s);
  LaunchResult result;
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (outcome.interrupted) {
    std::vector<FrameRecord> completed;
    if (fs::exists(frames_path + ".cells")) completed = read_frame_records(frames_path + ".cells");
    throw LaunchInterrupted(std::move(completed), outcome.cells_done, plan.cells.size());
  }
  if (outcome.stalled)
    throw std::runtime_error("the frame-cycle program made no progress for " + std::to_string(int(stall_timeout_s)) +
                             " s of wall clock (a stopped or hung rank?) and was stopped after " +
                             std::to_string(outcome.cells_done) + " of " + std::to_string(plan.cells.size()) +
                             " cells; allowed: --stall-timeout SECONDS, 0 to wait forever");
  const int status = outcome.status;
  if (status == -1 || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw std::runtime_error("the frame-cycle program failed (exit status " + std::to_string(status) + "): " + cmd.str());
  result.frames = read_frame_records(frames_path);
  return result;
}

}  // namespace gisim
