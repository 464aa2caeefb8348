#include "frontend/launch/plot_module.hpp"

#include "common/write_failure.hpp"
#include "frontend/input/install_paths.hpp"
#include "json_reader.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>
#include <vector>

extern char** environ;

namespace gisim {

namespace {

bool executable(const std::string& path) { return !path.empty() && access(path.c_str(), X_OK) == 0; }

struct Captured {
  int status = -1;  // the exit status; -1 when it could not start or did not exit
  bool timed_out = false;
  std::string output;
};

// Wall seconds the plotting module may take: GISIM_PLOT_TIMEOUT_S, else the default.
double plot_timeout_s() {
  constexpr double kDefaultPlotTimeout_s = 300;
  const char* text = std::getenv("GISIM_PLOT_TIMEOUT_S");
  if (!text || !*text) return kDefaultPlotTimeout_s;
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  return *end == '\0' && v > 0 ? v : kDefaultPlotTimeout_s;
}

// Runs argv with stdout and stderr into one pipe, stdin from /dev/null, in a process group of its
// own: past `timeout_s` wall seconds the group is killed (a hung interpreter, or anything it
// started), so that gisim run does not hang on its plots.
Captured run_capturing(const std::vector<std::string>& args, double timeout_s) {
  Captured r;
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) return r;
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, fds[1], 1);
  posix_spawn_file_actions_adddup2(&actions, fds[1], 2);
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETPGROUP);
  posix_spawnattr_setpgroup(&attributes, 0);
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int error = posix_spawnp(&pid, argv[0], &actions, &attributes, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  posix_spawnattr_destroy(&attributes);
  close(fds[1]);
  if (error == 0) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    char buffer[4096];
    for (;;) {
      const auto left = std::chrono::duration<double>(deadline - std::chrono::steady_clock::now()).count();
      pollfd ready{fds[0], POLLIN, 0};
      const int polled = left > 0 ? poll(&ready, 1, int(std::min(left * 1000 + 1, 1e9))) : 0;
      if (polled < 0 && errno == EINTR) continue;
      if (polled == 0) {  // the deadline passed with the pipe still open
        kill(-pid, SIGKILL);
        r.timed_out = true;
        break;
      }
      const ssize_t n = read(fds[0], buffer, sizeof buffer);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) break;
      r.output.append(buffer, std::size_t(n));
    }
    int status = 0;
    // One that closed its output but has not exited gets what is left of the deadline too.
    for (pid_t done = 0; done == 0;) {
      done = waitpid(pid, &status, r.timed_out ? 0 : WNOHANG);
      if (done < 0 && errno == EINTR) done = 0;
      if (done != 0) break;
      if (std::chrono::steady_clock::now() >= deadline) {
        kill(-pid, SIGKILL);
        r.timed_out = true;
      } else {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
    }
    r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  close(fds[0]);
  return r;
}

std::string last_line(const std::string& text) {
  std::istringstream in(text);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  return last;
}

void write_plain_page(const std::string& folder, const ReportFacts& facts, const std::string& why) {
  const std::string path = folder + "/report.html";
  std::ofstream out(path);
  out << plain_report_html(facts, why);
  out.flush();
  if (!out) throw_write_failure(path, "result file");
}

}  // namespace

std::string plotting_interpreter() {
  if (const char* chosen = std::getenv("GISIM_PYTHON"); chosen && *chosen) return chosen;
  if (executable("/usr/bin/python3")) return "/usr/bin/python3";
  const char* path = std::getenv("PATH");
  std::istringstream dirs(path ? path : "");
  for (std::string dir; std::getline(dirs, dir, ':');)
    if (!dir.empty() && executable(dir + "/python3")) return dir + "/python3";
  return "";
}

PlotToolRun run_plotting_tool(const std::string& tool_path, const std::vector<std::string>& arguments) {
  const char* setting = std::getenv("GISIM_PLOTS");
  if (setting && std::string(setting) == "off") return {false, "plots turned off (GISIM_PLOTS=off)", false};
  std::string tool;
  try {
    tool = data_directory() + "/" + tool_path;
  } catch (const InputError&) {
  }
  if (tool.empty() || !std::filesystem::exists(tool))
    return {false,
            "no plots: the plotting module " + (tool.empty() ? tool_path : tool) +
                " is not where gisim's data is (set GISIM_DATA_DIR)",
            true};
  const std::string python = plotting_interpreter();
  if (python.empty())
    return {false,
            "no plots: no Python found (GISIM_PYTHON, /usr/bin/python3, python3 on PATH); Debian: apt-get install "
            "python3-matplotlib",
            true};
  std::vector<std::string> args = {python, tool};
  args.insert(args.end(), arguments.begin(), arguments.end());
  const double timeout_s = plot_timeout_s();
  const Captured run = run_capturing(args, timeout_s);
  if (run.status == 0 && !run.timed_out) return {true, "", false};
  std::string why;
  if (run.timed_out)
    why = "no plots: the plotting module (" + python + " " + tool + ") did not finish within " +
          std::to_string(int(timeout_s)) + " s (wall clock) and was stopped (GISIM_PLOT_TIMEOUT_S sets the limit)";
  else if (run.output.find("needs the Python module(s)") != std::string::npos)
    why = "no plots: " + python +
          " cannot import matplotlib (Debian: apt-get install python3-matplotlib, or "
          "GISIM_PYTHON=an interpreter that has it)";
  else if (run.status < 0 && run.output.empty()) why = "no plots: " + python + " could not run";
  else
    why = "no plots: the plotting module failed (" + python + " " + tool + ", exit " + std::to_string(run.status) +
          ": " + last_line(run.output) + ")";
  return {false, why, true};
}

std::string write_plots_and_report(const std::string& folder, const ReportFacts& facts) {
  const PlotToolRun run = run_plotting_tool("tools/plot_results.py", {folder});
  if (run.drawn) return "";
  write_plain_page(folder, facts, run.why);
  if (!run.worth_saying) return "";
  return "gisim: " + run.why + "; the CSVs are written and report.html has the cells' table only";
}

}  // namespace gisim
