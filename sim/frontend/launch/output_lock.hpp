#pragma once
// One gisim at a time writes a results folder. A run holds an advisory lock (flock) on
// "<folder>.lock" from before it makes its scratch folder until it has published or cleaned up, so
// a second run into the same folder is refused at once instead of resetting the first one's
// scratch. The kernel drops the lock when its holder dies, so a lock file left by a killed run is
// stale by construction and the next run takes it over.
#include <string>

namespace gisim {

class OutputLock {
 public:
  // Takes the lock of `folder`, or throws InputError (exit 2) naming the running holder's pid.
  explicit OutputLock(const std::string& folder);
  ~OutputLock();
  OutputLock(const OutputLock&) = delete;
  OutputLock& operator=(const OutputLock&) = delete;

  const std::string& path() const { return path_; }
  // The pid a stale lock file named when this lock took it over; 0 when there was none.
  long stale_holder() const { return stale_holder_; }

 private:
  std::string path_;
  int fd_ = -1;
  long stale_holder_ = 0;
};

// The lock file of a results folder: "<folder>.lock".
std::string output_lock_path(const std::string& folder);

}  // namespace gisim
