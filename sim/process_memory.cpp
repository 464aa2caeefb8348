#include "process_memory.hpp"

#include <filesystem>
#include <cstdio>
#include <fstream>
#include <map>
#include <string>
#include <unistd.h>
#include <vector>

namespace gisim {

namespace {

// The parent pid from /proc/PID/stat ("pid (comm) state ppid ..."; comm may hold spaces).
pid_t parent_of(const std::string& stat_line) {
  const auto close = stat_line.rfind(')');
  if (close == std::string::npos) return -1;
  char state = 0;
  int ppid = -1;
  if (std::sscanf(stat_line.c_str() + close + 1, " %c %d", &state, &ppid) != 2) return -1;
  return pid_t(ppid);
}

std::uint64_t resident_bytes(pid_t pid) {
  std::ifstream statm("/proc/" + std::to_string(pid) + "/statm");
  std::uint64_t size = 0, resident = 0;
  if (!(statm >> size >> resident)) return 0;
  return resident * std::uint64_t(sysconf(_SC_PAGESIZE));
}

}  // namespace

std::vector<pid_t> process_descendants(pid_t root) {
  std::map<pid_t, std::vector<pid_t>> children;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator("/proc", ec)) {
    const std::string name = entry.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream stat(entry.path() / "stat");
    std::string line;
    if (!std::getline(stat, line)) continue;  // the process ended meanwhile
    children[parent_of(line)].push_back(pid_t(std::stol(name)));
  }
  std::vector<pid_t> out;
  std::vector<pid_t> todo{root};
  while (!todo.empty()) {
    const auto it = children.find(todo.back());
    todo.pop_back();
    if (it == children.end()) continue;
    out.insert(out.end(), it->second.begin(), it->second.end());
    todo.insert(todo.end(), it->second.begin(), it->second.end());
  }
  return out;
}

std::uint64_t process_tree_resident_bytes(pid_t root) {
  std::uint64_t total = resident_bytes(root);
  for (pid_t pid : process_descendants(root)) total += resident_bytes(pid);
  return total;
}

}  // namespace gisim
