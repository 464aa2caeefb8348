#include "frontend/input/install_paths.hpp"

#include "json_reader.hpp"

#include <cstdlib>
#include <filesystem>

namespace gisim {

namespace fs = std::filesystem;

std::string executable_directory() { return fs::read_symlink("/proc/self/exe").parent_path().string(); }

std::string data_directory() {
  const char* env = std::getenv("GISIM_DATA_DIR");
  if (env && *env) {
    if (!fs::is_directory(fs::path(env) / "platforms"))
      throw InputError(std::string("GISIM_DATA_DIR=") + env + ": no platforms/ folder there");
    return env;
  }
  const fs::path beside = (fs::path(executable_directory()) / ".." / "share" / "gisim").lexically_normal();
  if (!fs::is_directory(beside / "platforms"))
    throw InputError(beside.string() +
                     ": gisim's data (platforms/, scenarios/) is not there; "
                     "install gisim (cmake --install) or set GISIM_DATA_DIR");
  return beside.string();
}

std::string program_beside_executable(const std::string& file_name) {
  const fs::path exe = executable_directory();
  if (fs::exists(exe / file_name)) return (exe / file_name).string();
  return (exe / ".." / "libexec" / "gisim" / file_name).lexically_normal().string();
}

std::string scenario_argument(const std::string& path) {
  std::error_code ec;
  if (path.empty() || fs::path(path).is_absolute() || fs::exists(fs::symlink_status(path, ec))) return path;
  try {
    const fs::path in_data = fs::path(data_directory()) / path;
    if (fs::exists(in_data, ec)) return in_data.string();
  } catch (const InputError&) {  // no data folder: the path as given, whose absence the loader names
  }
  return path;
}

}  // namespace gisim
