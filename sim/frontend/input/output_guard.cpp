#include "frontend/input/output_guard.hpp"

#include "json_reader.hpp"

#include <filesystem>

namespace gisim {

namespace fs = std::filesystem;

namespace {

// Absolute, with "." and ".." and links resolved as far as the path exists.
fs::path resolved(const std::string& path) { return fs::weakly_canonical(fs::absolute(path)); }

// True when `inner` is `outer` or lies below it.
bool is_within(const fs::path& inner, const fs::path& outer) {
  auto i = inner.begin();
  for (auto o = outer.begin(); o != outer.end(); ++o, ++i) {
    if (o->empty()) continue;  // a trailing separator
    if (i == inner.end() || *i != *o) return false;
  }
  return true;
}

// Two names of one existing file (a hard link, a bind mount) that the paths alone do not show.
bool same_existing_file(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  return fs::exists(a, ec) && fs::exists(b, ec) && fs::equivalent(a, b, ec) && !ec;
}

// How `output` touches `input`, or "" when it does not.
std::string collision(const fs::path& output, const fs::path& input) {
  if (output == input || same_existing_file(output, input)) return "is";
  if (is_within(input, output)) return "holds";
  if (is_within(output, input)) return "lies inside";
  return "";
}

std::string quoted(const NamedPath& p) { return p.name + " \"" + p.path + "\""; }

}  // namespace

bool holds_path(const std::string& folder, const std::string& path) {
  return is_within(resolved(path), resolved(folder));
}

std::vector<NamedPath> file_output(const std::string& path, const std::string& name) {
  if (path.empty()) return {};
  return {{path, name}, {path + ".partial", name}};
}

std::vector<NamedPath> folder_output(const std::string& path, const std::string& name) {
  if (path.empty()) return {};
  return {{path, name},
          {path + ".partial", name},
          {path + ".work", name},
          {path + ".previous", name},
          {path + ".lock", name}};
}

std::vector<NamedPath> named_inputs(const std::vector<std::string>& paths, const std::string& name) {
  std::vector<NamedPath> out;
  for (const auto& p : paths)
    if (!p.empty()) out.push_back({p, name});
  return out;
}

void check_outputs_apart_from_inputs(const std::vector<NamedPath>& outputs, const std::vector<NamedPath>& inputs) {
  try {
    std::vector<fs::path> resolved_inputs;  // once each, not once per output
    for (const auto& in : inputs) resolved_inputs.push_back(in.path.empty() ? fs::path() : resolved(in.path));
    for (const auto& out : outputs) {
      if (out.path.empty()) continue;
      const fs::path o = resolved(out.path);
      for (std::size_t i = 0; i < inputs.size(); ++i) {
        const NamedPath& in = inputs[i];
        if (in.path.empty()) continue;
        if (const std::string how = collision(o, resolved_inputs[i]); !how.empty())
          throw InputError(quoted(out) + " " + how + " " + quoted(in) +
                           ", an input of this command; gisim never "
                           "writes over what it reads: choose an output path outside every input");
      }
      for (const auto& other : outputs) {
        if (&other == &out || other.name == out.name || other.path.empty()) continue;
        if (const std::string how = collision(o, resolved(other.path)); !how.empty())
          throw InputError(quoted(out) + " " + how + " " + quoted(other) +
                           ", another output of this command; choose two outputs apart");
      }
    }
  } catch (const fs::filesystem_error& e) {  // a name too long, a component that is a file...
    throw InputError(std::string(e.path1().string()) + ": cannot be used as a path (" + e.code().message() + ")");
  }
}

}  // namespace gisim
