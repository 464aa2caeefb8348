#include "frontend/launch/plot_module.hpp"

#include "common/write_failure.hpp"
#include "frontend/input/install_paths.hpp"
#include "json_reader.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

extern char** environ;

namespace gisim {

namespace {

bool executable(const std::string& path) { return !path.empty() && access(path.c_str(), X_OK) == 0; }

struct Captured {
  int status = -1;  // the exit status; -1 when it could not start or did not exit
  std::string output;
};

// Runs argv with stdout and stderr into one pipe, stdin from /dev/null.
Captured run_capturing(const std::vector<std::string>& args) {
  Captured r;
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) return r;
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, fds[1], 1);
  posix_spawn_file_actions_adddup2(&actions, fds[1], 2);
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int error = posix_spawnp(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(fds[1]);
  if (error == 0) {
    char buffer[4096];
    for (ssize_t n; (n = read(fds[0], buffer, sizeof buffer)) != 0;) {
      if (n < 0) {
        if (errno == EINTR) continue;
        break;
      }
      r.output.append(buffer, std::size_t(n));
    }
    int status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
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
  const Captured run = run_capturing(args);
  if (run.status == 0) return {true, "", false};
  std::string why;
  if (run.output.find("needs the Python module(s)") != std::string::npos)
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
