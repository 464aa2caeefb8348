// Documentation that cannot drift from the code: the READMEs' generated tables equal what the
// loaders' specs generate, scenarios/README.md documents exactly the keys the scenario loader
// knows, and every "design principle N" a comment cites is written in docs/principles.md.
#include <catch2/catch.hpp>

#include "common/design_catalogue.hpp"
#include "frontend/analysis/generated_docs.hpp"
#include "frontend/input/scenario.hpp"
#include "frontend/input/scenario_keys.hpp"
#include "json_reader.hpp"
#include "shipped_scenario_check.hpp"
#include "sim_test_support.hpp"

#include <algorithm>
#include <filesystem>
#include <regex>
#include <set>

using namespace gisim;

namespace {

// The keys listed by an unknown-key error ("...; allowed keys here: a, b, c").
std::set<std::string> allowed_keys_in(const std::string& message) {
  const std::string marker = "allowed keys here: ";
  const auto at = message.find(marker);
  REQUIRE(at != std::string::npos);
  std::set<std::string> keys;
  std::istringstream list(message.substr(at + marker.size()));
  std::string key;
  while (std::getline(list, key, ',')) {
    key.erase(0, key.find_first_not_of(' '));
    keys.insert(key);
  }
  return keys;
}

// The keys of scenarios/README.md's key table under `prefix` ("" for the root, "cycle." ...): the
// first column's backticked names, the part before the next '.'.
std::set<std::string> documented_keys(const std::string& prefix) {
  std::set<std::string> keys;
  std::istringstream in(test::read_file(test::source_path("scenarios/README.md")));
  std::string line;
  const std::regex name("`([A-Za-z0-9_.]+)`");
  while (std::getline(in, line)) {
    if (line.rfind("| `", 0) != 0) continue;
    const std::string first = line.substr(0, line.find(" |", 2));
    for (std::sregex_iterator it(first.begin(), first.end(), name), e; it != e; ++it) {
      const std::string key = (*it)[1];
      if (key.rfind(prefix, 0) != 0 || key.size() == prefix.size()) continue;
      const std::string rest = key.substr(prefix.size());
      if (rest.find(".json") != std::string::npos) continue;  // the table of scenario files
      keys.insert(rest.substr(0, rest.find('.')));
    }
  }
  return keys;
}

// The keys the loader allows in the object at `where` ("" for the root, "cycle.device", ...) of the
// shipped scenario `name`, that object replaced by `extra` first when one is given.
std::set<std::string> loader_keys(const std::string& name, const std::string& where, const nlohmann::json& extra = {}) {
  const std::string dir = test::scratch_directory("docs_keys_" + name);
  const std::string file = dir + "/scenario.json";
  test::write_corner_cell_scenario(test::source_path("scenarios/" + name + ".json"), file);
  nlohmann::json j = nlohmann::json::parse(test::read_file(file));
  std::string pointer = where.empty() ? "" : "/" + where;
  std::replace(pointer.begin(), pointer.end(), '.', '/');
  nlohmann::json& object = j[nlohmann::json::json_pointer(pointer)];
  if (extra.is_object()) object = extra;
  object["zz_not_a_key"] = 1;
  test::write_file(file, j.dump());
  try {
    load_scenario(file);
  } catch (const InputError& e) {
    INFO(e.what());
    CHECK(std::string(e.what()).find("zz_not_a_key: unknown key") != std::string::npos);
    return allowed_keys_in(e.what());
  }
  FAIL("an unknown key in " << where << " was accepted");
  return {};
}

}  // namespace

TEST_CASE("platforms/README.md's parameter tables are the ones the loader's specs generate") {
  const std::string file = test::source_path("platforms/README.md");
  const std::string text = test::read_file(file);
  CHECK(with_generated_blocks(text, file) == text);
  std::size_t blocks = 0;
  for (auto at = text.find("<!-- generated: "); at != std::string::npos; at = text.find("<!-- generated: ", at + 1))
    ++blocks;
  CHECK(blocks == 5);  // costs, oversubscription, vm_host, switched_cluster, fat_tree_cluster
  CHECK(generated_block("platform oversubscription").find("| `poll_slice` | s | [0, 0.1] |") != std::string::npos);
  CHECK(generated_block("platform vm_host").find("| `bridge_latency` | s | [0, 1] |") != std::string::npos);
  CHECK_THROWS_AS(generated_block("platform mainframe"), InputError);
}

TEST_CASE("README.md's design table is the one the design catalogue generates") {
  const std::string file = test::source_path("README.md");
  const std::string text = test::read_file(file);
  REQUIRE(text.find("<!-- generated: designs") != std::string::npos);
  CHECK(with_generated_blocks(text, file) == text);
  // Every design file in the catalogue is named in the table.
  for (const DesignFacts& f : design_catalogue()) CHECK(text.find("`" + f.source + "`") != std::string::npos);
}

TEST_CASE("scenarios/README.md's key table is the one the scenario key table generates") {
  const std::string file = test::source_path("scenarios/README.md");
  const std::string text = test::read_file(file);
  CHECK(with_generated_blocks(text, file) == text);
  CHECK(text.find("<!-- generated: scenario keys") != std::string::npos);
  // The table shows what the loader checks: cycle.frames' range and default, the designs' names.
  const std::string table = generated_block("scenario keys");
  CHECK(table.find("| `cycle.frames` | integer | [1, 100000] | `10` |") != std::string::npos);
  CHECK(table.find("`\"master\"`, `\"peer_to_peer\"`, `\"replicated\"`, `\"image_space\"`") != std::string::npos);
  CHECK(table.find("| `sweep.photons` | list or `{from,to,step}` | each in [1, 2147483648];") != std::string::npos);
}

TEST_CASE("scenarios/README.md documents exactly the keys the scenario loader knows") {
  for (const std::string name : {"paper_vm_sweep", "physical_cornell_vm"}) {
    INFO(name);
    CHECK(loader_keys(name, "") == documented_keys(""));
    CHECK(loader_keys(name, "cycle") == documented_keys("cycle."));
    CHECK(loader_keys(name, "sweep") == documented_keys("sweep."));
    CHECK(loader_keys(name, "compare") == documented_keys("compare."));
  }
  CHECK(loader_keys("physical_cornell_vm", "devices") == documented_keys("devices."));
  CHECK(loader_keys("physical_cornell_vm", "cycle.device") == documented_keys("cycle.device."));
  CHECK(loader_keys("physical_cornell_vm", "outputs") == documented_keys("outputs."));
  CHECK(loader_keys("analytic_point_plane", "accuracy") == documented_keys("accuracy."));
  // The density rule's keys depend on the rule: the loader knows their union.
  std::set<std::string> density;
  for (const char* rule : {"fixed_k", "growing_k", "fixed_radius", "shrinking_radius"}) {
    nlohmann::json extra = {{"rule", rule}};
    if (std::string(rule).find("radius") != std::string::npos) extra["radius"] = 0.1;
    for (const auto& key : loader_keys("analytic_point_plane", "accuracy.density", extra)) density.insert(key);
  }
  CHECK(density == documented_keys("accuracy.density."));
}

TEST_CASE("every key in the scenario key table is read from the place its path names") {
  for (const ScenarioKey& k : scenario_keys()) {
    INFO(k.path);
    CHECK_FALSE(std::string(k.meaning).empty());
  }
  // A loader reading a key from another object than its path names, or as another type, is a bug.
  const nlohmann::json cycle = {{"frames", 3}};
  const JsonObjectReader reader(cycle, "s.json", "cycle");
  CHECK(read_integer_key(reader, "cycle.frames") == 3);
  const JsonObjectReader root(cycle, "s.json", "");
  CHECK_THROWS_AS(read_integer_key(root, "cycle.frames"), std::logic_error);
  CHECK_THROWS_AS(read_number_key(reader, "cycle.frames"), std::logic_error);
  CHECK_THROWS_AS(scenario_key("cycle.no_such_key"), std::logic_error);
  // An absent key takes the table's default; an out-of-range one names the table's range.
  const nlohmann::json empty = nlohmann::json::object();
  CHECK(read_integer_key(JsonObjectReader(empty, "s.json", "cycle"), "cycle.frames") == 10);
  const nlohmann::json big = {{"frames", 100001}};
  CHECK_THROWS_WITH(
      read_integer_key(JsonObjectReader(big, "s.json", "cycle"), "cycle.frames"),
      Catch::Contains("s.json: cycle.frames: value 100001 is out of range; allowed an integer in [1, 100000]"));
}

TEST_CASE("every cited design principle is written in docs/principles.md") {
  const std::string principles = test::read_file(test::source_path("docs/principles.md"));
  const std::regex cited("design principle ([0-9]+)");
  std::size_t citations = 0;
  for (const char* folder : {"core", "kernels", "sim", "tests", "tools", "platforms", "scenarios", "docs"})
    for (const auto& entry : std::filesystem::recursive_directory_iterator(test::source_path(folder))) {
      if (!entry.is_regular_file()) continue;
      const std::string ext = entry.path().extension().string();
      if (ext != ".cpp" && ext != ".hpp" && ext != ".cu" && ext != ".md" && ext != ".txt" && ext != ".sh" &&
          ext != ".py")
        continue;
      const std::string text = test::read_file(entry.path().string());
      for (std::sregex_iterator it(text.begin(), text.end(), cited), e; it != e; ++it) {
        INFO(entry.path().string() << " cites design principle " << (*it)[1]);
        CHECK(principles.find("\n" + std::string((*it)[1]) + ". **") != std::string::npos);
        ++citations;
      }
    }
  CHECK(citations >= 10);
}
