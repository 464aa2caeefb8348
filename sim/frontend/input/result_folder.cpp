#include "frontend/input/result_folder.hpp"

#include "frontend/input/output_guard.hpp"
#include "json_reader.hpp"

#include <filesystem>
#include <fstream>

namespace gisim {

namespace fs = std::filesystem;

namespace {

[[noreturn]] void refuse(const std::string& where, const std::string& folder, const std::string& why) {
  throw InputError(where + ": \"" + folder + "\" " + why +
                   "; allowed: a new folder, or one that an earlier gisim run wrote (it holds " + kResultFolderMarker +
                   "), outside the run's inputs and the current folder");
}

}  // namespace

bool is_gisim_folder(const std::string& folder) {
  std::error_code ec;
  return fs::is_directory(folder, ec) && fs::is_regular_file(fs::path(folder) / kResultFolderMarker, ec);
}

namespace {

void check_result_folder_paths(const std::string& folder, const std::vector<std::string>& inputs,
                               const std::string& where) {
  if (folder.empty()) refuse(where, folder, "is empty");
  const fs::path lexical = fs::path(folder).lexically_normal();
  const std::string name = lexical.filename().string();
  if (lexical == "/" || name == "." || name == ".." || lexical.filename().empty())
    refuse(where, folder, "names no folder of its own");
  if (holds_path(folder, ".")) refuse(where, folder, "is the current folder or one above it");
  check_outputs_apart_from_inputs(folder_output(folder, where), named_inputs(inputs, "input"));
  for (const std::string& path : {folder, folder + ".partial", folder + ".work"}) {
    std::error_code ec;
    if (fs::exists(fs::symlink_status(path, ec)) && !is_gisim_folder(path))
      refuse(
          where, folder,
          "would replace " + path + ", which exists and holds no " + kResultFolderMarker +
              " marker (gisim did not write it, or an older gisim did: remove it yourself or choose another folder)");
  }
}

// `folder` resolved, relative to the current folder when it lies below it.
std::string resolved_folder(const std::string& folder) {
  const fs::path full = fs::weakly_canonical(fs::absolute(folder));
  const fs::path relative = full.lexically_proximate(fs::current_path());
  const bool below = !relative.empty() && *relative.begin() != "..";
  return (below ? relative : full).string();
}

}  // namespace

std::string check_result_folder(const std::string& folder, const std::vector<std::string>& inputs,
                                const std::string& where) {
  try {
    check_result_folder_paths(folder, inputs, where);
    return resolved_folder(folder);
  } catch (const fs::filesystem_error& e) {  // a name too long, a component that is a file...
    refuse(where, folder.substr(0, 200), "cannot be used as a folder (" + e.code().message() + ")");
  }
}

void make_gisim_folder(const std::string& folder) {
  std::error_code ec;
  if (fs::exists(fs::symlink_status(folder, ec))) {
    if (!is_gisim_folder(folder))
      throw InputError(folder + ": exists and was not written by gisim (no " + std::string(kResultFolderMarker) +
                       "); gisim will not replace it");
    fs::remove_all(folder);
  }
  fs::create_directories(folder);
  std::ofstream marker(fs::path(folder) / kResultFolderMarker);
  marker << "This folder was written by gisim, which may replace or remove it.\n";
  if (!marker) throw InputError(folder + ": cannot write " + kResultFolderMarker);
}

bool remove_gisim_folder(const std::string& folder) {
  if (!is_gisim_folder(folder)) return false;
  fs::remove_all(folder);
  return true;
}

void publish_gisim_folder(const std::string& staged, const std::string& folder) {
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(folder, ec))) {
    fs::rename(staged, folder);
    return;
  }
  if (!is_gisim_folder(folder))
    throw InputError(folder + ": exists and was not written by gisim; the complete results stay in " + staged);
  // Swap: the old result moves aside, the new one takes its name, then the old one goes.
  const std::string previous = folder + ".previous";
  remove_gisim_folder(previous);
  fs::rename(folder, previous);
  fs::rename(staged, folder);
  remove_gisim_folder(previous);
}

}  // namespace gisim
