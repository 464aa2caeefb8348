#include "frontend/launch/output_lock.hpp"

#include "json_reader.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>

namespace gisim {

namespace {

// The pid a lock file names, or 0 when it names none.
long holder_named_in(int fd) {
  char text[64] = {};
  const ssize_t n = pread(fd, text, sizeof text - 1, 0);
  return n > 0 ? std::strtol(text, nullptr, 10) : 0;
}

// True when the file holds nothing or one pid line, as a lock gisim wrote does.
bool looks_like_a_lock(int fd) {
  char text[64] = {};
  const ssize_t n = pread(fd, text, sizeof text - 1, 0);
  if (n == 0) return true;
  if (n < 2 || text[n - 1] != '\n') return false;
  for (ssize_t i = 0; i + 1 < n; ++i)
    if (text[i] < '0' || text[i] > '9') return false;
  return true;
}

// True when `fd` is still the file at `path` (no other run removed and re-created it meanwhile).
bool still_at(int fd, const std::string& path) {
  struct stat opened {
  }, named{};
  return fstat(fd, &opened) == 0 && stat(path.c_str(), &named) == 0 && opened.st_dev == named.st_dev &&
         opened.st_ino == named.st_ino;
}

}  // namespace

std::string output_lock_path(const std::string& folder) { return folder + ".lock"; }

OutputLock::OutputLock(const std::string& folder) : path_(output_lock_path(folder)) {
  std::error_code ignored;  // the folder the results go into, as the run would make it anyway
  std::filesystem::create_directories(std::filesystem::absolute(path_).parent_path(), ignored);
  for (int attempt = 0; attempt < 100; ++attempt) {
    // O_CLOEXEC: the ranks gisim starts must not inherit (and outlive gisim holding) the lock.
    const int fd = open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) throw InputError(path_ + ": cannot create the lock of " + folder + " (" + std::strerror(errno) + ")");
    if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int error = errno;
      const long holder = holder_named_in(fd);
      close(fd);
      if (error != EWOULDBLOCK) throw InputError(path_ + ": cannot lock (" + std::string(std::strerror(error)) + ")");
      throw InputError(folder + ": another gisim (pid " + std::to_string(holder) +
                       ") is writing these results now (lock " + path_ +
                       "); wait for it to end, or give this run another --output");
    }
    if (!still_at(fd, path_)) {  // the holder finished and removed it between our open and flock
      close(fd);
      continue;
    }
    if (!looks_like_a_lock(fd)) {  // the user's own file: never overwritten or removed
      close(fd);
      throw InputError(path_ +
                       ": exists and is not a lock gisim wrote (one pid line); gisim will not replace it: "
                       "remove it yourself or give this run another --output");
    }
    stale_holder_ = holder_named_in(fd);
    const std::string pid = std::to_string(long(getpid())) + "\n";
    if (ftruncate(fd, 0) != 0 || pwrite(fd, pid.data(), pid.size(), 0) != ssize_t(pid.size())) {
      close(fd);
      throw InputError(path_ + ": cannot write the lock (" + std::string(std::strerror(errno)) + ")");
    }
    fd_ = fd;
    return;
  }
  throw InputError(path_ + ": the lock file keeps being replaced by other runs; try again");
}

OutputLock::~OutputLock() {
  if (fd_ < 0) return;
  unlink(path_.c_str());  // while still holding it: a waiting run then finds the path gone and retries
  close(fd_);
}

}  // namespace gisim
