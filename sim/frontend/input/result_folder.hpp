#pragma once
// The folders gisim writes — a results folder, its "<folder>.partial" staging copy and its
// "<folder>.work" scratch — carry a marker file. gisim removes or replaces only folders that carry
// it, so a mistyped "output" can never delete the user's own files (issue 14's data loss).
#include <string>
#include <vector>

namespace gisim {

// The marker's file name inside every folder gisim made.
inline constexpr const char* kResultFolderMarker = ".gisim-result";

// Throws InputError, naming `where` (e.g. "scenarios/x.json: output"), unless `folder` is a safe
// place for results: not empty, not "/", ".", "..", not the current folder or one above it, apart
// from every one of `inputs` (output_guard.hpp), and — where it, its ".partial" or its ".work"
// sibling exists already — a folder gisim made. Returns the folder to write: `folder` with "." and
// ".." resolved (relative to the current folder where it lies below it), so "res/../res" creates no
// stray "res" before the run and names the folder that is checked.
[[nodiscard]] std::string check_result_folder(const std::string& folder, const std::vector<std::string>& inputs,
                                              const std::string& where);

// True when `folder` is a directory carrying the marker.
bool is_gisim_folder(const std::string& folder);

// Creates `folder` empty, with the marker. An existing one is removed first only if gisim made it;
// otherwise this throws and touches nothing.
void make_gisim_folder(const std::string& folder);

// Removes `folder` if gisim made it; leaves anything else alone. Returns whether it removed it.
bool remove_gisim_folder(const std::string& folder);

// Moves the complete `staged` folder to `folder`. A previous gisim result there is replaced only
// now, after the new one is complete; anything else there makes this throw with nothing moved.
void publish_gisim_folder(const std::string& staged, const std::string& folder);

}  // namespace gisim
