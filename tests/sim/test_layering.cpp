// sim/'s include layering: which folder's files may include which folder's headers, so that the
// dependencies run one way. kLayers below is the one statement of it; sim/README.md shows it, and a
// test case here fails when the two differ, so the doc cannot drift from what is checked.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

struct Layer {
  std::string folder;                    // relative to sim/; its subfolders belong to it
  std::vector<std::string> may_include;  // other layers' folders whose headers it may include
};

// Top to bottom: each layer may include only layers above it, and its own headers. A quoted include
// without a folder names a header outside sim/ (core, kernels), which every layer may use.
const std::vector<Layer> kLayers = {
    {"common", {}},
    {"rank", {"common"}},
    {"frontend/input", {"common"}},
    {"frontend/analysis", {"common", "frontend/input"}},
    {"frontend/launch", {"common", "frontend/input", "frontend/analysis"}},
    {"frontend/calibration", {"common", "frontend/input", "frontend/analysis", "frontend/launch"}},
    {"frontend/advise", {"common", "frontend/input", "frontend/analysis", "frontend/launch"}},
    {"cli",
     {"common", "frontend/input", "frontend/analysis", "frontend/launch", "frontend/calibration", "frontend/advise"}},
};

const fs::path kSim = fs::path(GISIM_SOURCE_DIR) / "sim";

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// The layer holding `path` (relative to sim/): the longest folder of the table it lies in.
const Layer* layer_of(const std::string& path) {
  const Layer* found = nullptr;
  for (const Layer& l : kLayers)
    if (path.rfind(l.folder + "/", 0) == 0 && (found == nullptr || l.folder.size() > found->folder.size())) found = &l;
  return found;
}

std::string list_text(const std::vector<std::string>& folders) {
  if (folders.empty()) return "nothing else under sim/";
  std::string out;
  for (const std::string& f : folders) out += (out.empty() ? "" : ", ") + f + "/";
  return out;
}

// Every include of `text` (the file sim/`path`) that breaks the layering, as
// "sim/<path>:<line>: includes \"<header>\": <rule broken>". `sim_files`: every source under sim/,
// relative to it.
std::vector<std::string> layering_breaks(const std::string& path, const std::string& text,
                                         const std::set<std::string>& sim_files,
                                         const std::set<std::string>& sim_file_names) {
  static const std::regex include_line(R"(^\s*#\s*include\s*"([^"]+)\")");
  std::vector<std::string> breaks;
  const Layer* from = layer_of(path);
  std::istringstream lines(text);
  std::string line;
  for (int number = 1; std::getline(lines, line); ++number) {
    std::smatch m;
    if (!std::regex_search(line, m, include_line)) continue;
    const std::string header = m[1];
    const std::string where = "sim/" + path + ":" + std::to_string(number) + ": includes \"" + header + "\": ";
    if (from == nullptr) {
      breaks.push_back(where + "sim/" + path + " lies in no folder of the layer table");
      continue;
    }
    if (header.find('/') == std::string::npos) {
      if (sim_file_names.count(header) != 0)
        breaks.push_back(where + "a header under sim/ is included by its folder relative to sim/");
      continue;  // outside sim/: core, kernels
    }
    if (sim_files.count(header) == 0) {
      breaks.push_back(where + "no file sim/" + header + "; includes name the folder relative to sim/");
      continue;
    }
    const Layer* to = layer_of(header);
    if (to == nullptr) {
      breaks.push_back(where + "sim/" + header + " lies in no folder of the layer table");
      continue;
    }
    if (to == from) continue;
    bool allowed = false;
    for (const std::string& f : from->may_include) allowed = allowed || f == to->folder;
    if (!allowed)
      breaks.push_back(where + from->folder + "/ may not include " + to->folder + "/ (" + from->folder +
                       "/ may include " + list_text(from->may_include) + ")");
  }
  return breaks;
}

struct SimSources {
  std::set<std::string> files;  // relative to sim/
  std::set<std::string> names;  // their file names
};

SimSources sim_sources() {
  SimSources s;
  for (const auto& entry : fs::recursive_directory_iterator(kSim)) {
    const std::string ext = entry.path().extension().string();
    if (!entry.is_regular_file() || (ext != ".cpp" && ext != ".hpp")) continue;
    s.files.insert(entry.path().lexically_relative(kSim).generic_string());
    s.names.insert(entry.path().filename().string());
  }
  return s;
}

// The table as sim/README.md shows it.
std::string layer_table_markdown() {
  std::string out = "| folder | may include |\n|---|---|\n";
  for (const Layer& l : kLayers) {
    std::string allowed;
    for (const std::string& f : l.may_include) allowed += (allowed.empty() ? "`" : ", `") + f + "/`";
    out += "| `" + l.folder + "/` | " + (allowed.empty() ? "nothing else under `sim/`" : allowed) + " |\n";
  }
  return out;
}

}  // namespace

TEST_CASE("every quoted include under sim/ follows the layer table") {
  const SimSources sources = sim_sources();
  REQUIRE(sources.files.size() > 100);
  std::size_t breaks = 0;
  for (const std::string& path : sources.files)
    for (const std::string& b : layering_breaks(path, read_file(kSim / path), sources.files, sources.names)) {
      FAIL_CHECK(b);
      ++breaks;
    }
  CHECK(breaks == 0);
}

// The check itself, on includes against the layers, so a passing first test case means something.
TEST_CASE("the layering check names the file, the line and the rule of an include against the layers") {
  const std::set<std::string> files = {"frontend/input/scenario.cpp", "frontend/analysis/paper_table.hpp",
                                       "common/slave_memory.hpp", "rank/leaf_bouncer.hpp", "cli/run_command.cpp"};
  const std::set<std::string> names = {"scenario.cpp", "paper_table.hpp", "slave_memory.hpp", "leaf_bouncer.hpp",
                                       "run_command.cpp"};
  const std::string scenario_text =
      "#include \"common/slave_memory.hpp\"\n\n#include \"frontend/analysis/paper_table.hpp\"\n";
  const auto upward = layering_breaks("frontend/input/scenario.cpp", scenario_text, files, names);
  REQUIRE(upward.size() == 1);
  CHECK(upward[0] ==
        "sim/frontend/input/scenario.cpp:3: includes \"frontend/analysis/paper_table.hpp\": "
        "frontend/input/ may not include frontend/analysis/ (frontend/input/ may include common/)");
  const auto into_rank =
      layering_breaks("common/slave_memory.hpp", "#include \"rank/leaf_bouncer.hpp\"\n", files, names);
  REQUIRE(into_rank.size() == 1);
  CHECK(into_rank[0].find("common/ may not include rank/ (common/ may include nothing else under sim/)") !=
        std::string::npos);
  const auto bare =
      layering_breaks("cli/run_command.cpp", "#include \"leaf_bouncer.hpp\"\n#include \"bounce.hpp\"\n", files, names);
  REQUIRE(bare.size() == 1);
  CHECK(bare[0].find("by its folder relative to sim/") != std::string::npos);
  CHECK(
      layering_breaks("cli/run_command.cpp", "#include \"frontend/analysis/paper_table.hpp\"\n", files, names).empty());
}

TEST_CASE("the layer table runs one way: each layer includes only layers above it") {
  for (std::size_t i = 0; i < kLayers.size(); ++i)
    for (const std::string& f : kLayers[i].may_include) {
      bool above = false;
      for (std::size_t j = 0; j < i; ++j) above = above || kLayers[j].folder == f;
      INFO(kLayers[i].folder << "/ may include " << f << "/");
      CHECK(above);
    }
}

TEST_CASE("sim/README.md shows the layer table the layering test checks") {
  const std::string text = read_file(kSim / "README.md");
  const std::string begin = "<!-- layer table: tests/sim/test_layering.cpp checks includes against it -->\n";
  const std::string end = "<!-- end layer table -->";
  const auto b = text.find(begin);
  REQUIRE(b != std::string::npos);
  const auto e = text.find(end, b);
  REQUIRE(e != std::string::npos);
  CHECK(text.substr(b + begin.size(), e - b - begin.size()) == layer_table_markdown());
}
