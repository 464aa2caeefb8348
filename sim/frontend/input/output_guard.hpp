#pragma once
// The one rule every command follows before it writes anything: no path it will write may be, hold
// or lie inside a path it reads, and no two of its outputs may touch each other. A command lists its
// inputs and outputs by the names the user gave them (an option, an argument, a scenario key), and a
// refusal names both, so nothing is overwritten and the user sees which two paths collide.
#include <string>
#include <vector>

namespace gisim {

struct NamedPath {
  std::string path;
  std::string name;  // how the user gave it: "--out", "MAP", "scenario x.json: platform", ...
};

// What writing the file `path` touches: the file and its ".partial" staging copy.
std::vector<NamedPath> file_output(const std::string& path, const std::string& name);

// What writing the results folder `path` touches: the folder and its ".partial", ".work",
// ".previous" and ".lock" siblings (result_folder.hpp, output_lock.hpp).
std::vector<NamedPath> folder_output(const std::string& path, const std::string& name);

// Inputs given as plain paths, all under one name ("an input of this run").
std::vector<NamedPath> named_inputs(const std::vector<std::string>& paths, const std::string& name);

// True when `folder`, resolved (links, "." and ".." as far as the path exists), is `path` or holds it.
bool holds_path(const std::string& folder, const std::string& path);

// Throws InputError (exit 2) naming both paths when an output is an input (the same file, through
// any link), holds one, or lies inside one; or when two outputs of different names touch each other.
// Empty paths are ignored.
void check_outputs_apart_from_inputs(const std::vector<NamedPath>& outputs, const std::vector<NamedPath>& inputs);

}  // namespace gisim
