#pragma once
// Shared helpers for the frame-cycle tests: scratch folders, platform models built in code,
// running the gisim binary and capturing what it printed.
#include "frontend/input/platform_model.hpp"
#include "frontend/input/scenario.hpp"

#include "photon.hpp"

#include <map>
#include <string>
#include <vector>

namespace gisim::test {

// A fresh, empty folder under the build tree, unique per name.
std::string scratch_directory(const std::string& name);

// A VM-host platform with the given bridge and no software costs unless set afterwards.
PlatformModel vm_platform(double bridge_bandwidth, double bridge_latency, int max_vms = 9);

struct CommandResult {
  int exit_code;
  std::string output;  // stdout and stderr together
};
CommandResult run_command(const std::string& command);

std::string gisim_binary();
std::string source_path(const std::string& relative);
void write_file(const std::string& path, const std::string& text);
std::string read_file(const std::string& path);

// A CSV text (header first) as rows of column -> value.
std::vector<std::map<std::string, std::string>> csv_table(const std::string& text);

// A worst-case traffic scenario's JSON on `platform` (a path); `machines` and `photons` are JSON
// lists; `extra` is appended to the root object (e.g. `, "smpi": {...}`).
std::string worst_case_scenario(const std::string& name, const std::string& platform, const std::string& machines,
                                const std::string& photons, int frames, int bounce_limit, const std::string& output,
                                const std::string& extra = "");
// cells.csv's row of a 1,000-photon worst-case cell of `slaves` slaves (2 frames, bounce limit 3:
// three pairs of slave messages sent back to back) run on platforms/gigabit_beowulf.json with
// `block` added to the platform's root as `key` (nothing added where `block` is empty), in scratch
// folder `name`.
std::map<std::string, std::string> beowulf_worst_case_cell(const std::string& name, const std::string& key,
                                                           const std::string& block_json, int slaves = 1);
// A physical scenario on `scene` (relative to scenarios/, or absolute), bounce limit 4, 2 frames,
// written into the test's scratch folder; `extra_cycle` is appended inside "cycle" (e.g. R"(, "variant": "async")").
Scenario physical_scenario(const std::string& name, const std::string& scene, const std::string& extra_cycle = "",
                           const std::string& platform = "platforms/vm_alpha_calibrated.json");

// DIR/sphere.json: one sphere of radius 1 tessellated into 2 x rings x segments triangles, lit by a
// point light; its path. A scene big enough to outgrow a small memory limit, quick to load.
std::string write_sphere_mesh_scene(const std::string& dir, int rings, int segments);

// The photon map in `file` in a canonical order (by photon id, then bounce): designs merge their
// slaves' hits in different orders.
std::vector<Hit> sorted_photon_map(const std::string& file);

// Same hits, field by field and bit for bit, in the same order.
bool same_hits(const std::vector<Hit>& a, const std::vector<Hit>& b);

}  // namespace gisim::test
