#include "frontend/launch/process_tree.hpp"

#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace gisim {

namespace {

struct StatFields {
  char state = 0;
  pid_t parent = -1;
  std::uint64_t start_ticks = 0;
};

// Fields of /proc/PID/stat ("pid (comm) state ppid ... starttime ..."; comm may hold spaces).
StatFields stat_fields(const std::string& stat_line) {
  StatFields fields;
  const auto close = stat_line.rfind(')');
  if (close == std::string::npos) return fields;
  std::istringstream rest(stat_line.substr(close + 1));
  long long ppid = -1;
  rest >> fields.state >> ppid;
  fields.parent = pid_t(ppid);
  std::string skipped;
  for (int field = 5; field < 22 && rest >> skipped; ++field) {
  }
  rest >> fields.start_ticks;  // field 22: clock ticks after boot at which the process started
  return fields;
}

std::optional<StatFields> read_stat(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string line;
  if (!std::getline(stat, line)) return std::nullopt;  // the process has ended and been reaped
  return stat_fields(line);
}

// Ended: a zombie waiting to be reaped, or dead.
bool has_ended(const StatFields& stat) { return stat.state == 'Z' || stat.state == 'X' || stat.state == 'x'; }

// Every process below `root` with its /proc/PID/stat fields, from one pass over /proc.
std::vector<std::pair<pid_t, StatFields>> descendant_stats(pid_t root) {
  std::map<pid_t, std::vector<std::pair<pid_t, StatFields>>> children;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator("/proc", ec)) {
    const std::string name = entry.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    const pid_t pid = pid_t(std::stol(name));
    if (const auto stat = read_stat(pid)) children[stat->parent].push_back({pid, *stat});
  }
  std::vector<std::pair<pid_t, StatFields>> out;
  std::vector<pid_t> todo{root};
  while (!todo.empty()) {
    const auto it = children.find(todo.back());
    todo.pop_back();
    if (it == children.end()) continue;
    for (const auto& child : it->second) {
      out.push_back(child);
      todo.push_back(child.first);
    }
  }
  return out;
}

std::uint64_t resident_bytes(pid_t pid) {
  std::ifstream statm("/proc/" + std::to_string(pid) + "/statm");
  std::uint64_t size = 0, resident = 0;
  if (!(statm >> size >> resident)) return 0;
  return resident * std::uint64_t(sysconf(_SC_PAGESIZE));
}

}  // namespace

std::vector<pid_t> process_descendants(pid_t root) {
  std::vector<pid_t> out;
  for (const auto& [pid, stat] : descendant_stats(root)) out.push_back(pid);
  return out;
}

std::vector<StartedProcess> started_processes(const std::vector<pid_t>& pids) {
  std::vector<StartedProcess> out;
  for (pid_t pid : pids)
    if (const auto stat = read_stat(pid)) out.push_back({pid, stat->start_ticks});
  return out;
}

bool process_running(const StartedProcess& process) {
  const auto stat = read_stat(process.pid);
  return stat && stat->start_ticks == process.start_ticks && !has_ended(*stat);
}

void signal_process(const StartedProcess& process, int signal) {
  if (process_running(process)) kill(process.pid, signal);
}

AdoptOrphans::AdoptOrphans() {
  prctl(PR_GET_CHILD_SUBREAPER, &was_subreaper_);
  prctl(PR_SET_CHILD_SUBREAPER, 1);
}

AdoptOrphans::~AdoptOrphans() {
  // An adopted process that ended is a zombie of ours: reap it (only children can be waited for).
  for (const pid_t pid : process_descendants(getpid())) waitpid(pid, nullptr, WNOHANG);
  prctl(PR_SET_CHILD_SUBREAPER, was_subreaper_);
}

void kill_every_descendant(double limit_s) {
  const int tries = std::max(1, int(limit_s / 0.01));
  // A process that is forking or being handed to this one as an orphan as a pass reads /proc can be
  // missed by that pass; a tree seen empty in several passes in a row is empty.
  constexpr int kEmptyPassesToTrust = 5;
  int empty_passes = 0;
  for (int i = 0; i < tries; ++i) {
    bool any_running = false;
    for (const auto& [pid, stat] : descendant_stats(getpid())) {
      if (has_ended(stat)) {
        waitpid(pid, nullptr, WNOHANG);  // reaps it where it is our child (adopted or not)
      } else {
        any_running = true;
        kill(pid, SIGKILL);
      }
    }
    // SIGKILL only asks: on a loaded machine a process may wait a while to be scheduled and die.
    empty_passes = any_running ? 0 : empty_passes + 1;
    if (empty_passes == kEmptyPassesToTrust) return;
    usleep(10000);
  }
}

std::uint64_t process_tree_resident_bytes(pid_t root) {
  std::uint64_t total = resident_bytes(root);
  for (pid_t pid : process_descendants(root)) total += resident_bytes(pid);
  return total;
}

}  // namespace gisim
