#pragma once
// A failed write says why, as the system put it ("No space left on device"), with the path: a
// results folder on a full disk must not read like a bug in the run.
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>

namespace gisim {

// Call right after the failed write, before anything else can change errno. A result that cannot
// be written is a failed run (exit 1), not bad input.
[[noreturn]] inline void throw_write_failure(const std::string& path, const std::string& what) {
  const int error = errno;
  throw std::runtime_error(path + ": cannot write " + what + " (" +
                           (error != 0 ? std::strerror(error) : "the stream failed without a system error") + ")");
}

}  // namespace gisim
