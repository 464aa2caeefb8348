// Documentation that cannot drift from the code: the READMEs' generated tables equal what the
// loaders' specs generate, scenarios/README.md documents exactly the keys the scenario loader
// knows, and every "design principle N" a comment cites is written in docs/principles.md.
#include <catch2/catch.hpp>

#include "generated_docs.hpp"
#include "json_reader.hpp"
#include "scenario.hpp"
#include "shipped_scenario_check.hpp"
#include "sim_test_support.hpp"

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

// The keys the loader allows in the object at `where` ("" for the root) of the shipped scenario `name`.
std::set<std::string> loader_keys(const std::string& name, const std::string& where) {
  const std::string dir = test::scratch_directory("docs_keys_" + name);
  const std::string file = dir + "/scenario.json";
  test::write_corner_cell_scenario(test::source_path("scenarios/" + name + ".json"), file);
  nlohmann::json j = nlohmann::json::parse(test::read_file(file));
  (where.empty() ? j : j[where])["zz_not_a_key"] = 1;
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

TEST_CASE("scenarios/README.md documents exactly the keys the scenario loader knows") {
  for (const std::string name : {"paper_vm_sweep", "physical_cornell_vm"}) {
    INFO(name);
    CHECK(loader_keys(name, "") == documented_keys(""));
    CHECK(loader_keys(name, "cycle") == documented_keys("cycle."));
    CHECK(loader_keys(name, "sweep") == documented_keys("sweep."));
  }
  CHECK(loader_keys("physical_cornell_vm", "devices") == documented_keys("devices."));
}

TEST_CASE("every cited design principle is written in docs/principles.md") {
  const std::string principles = test::read_file(test::source_path("docs/principles.md"));
  const std::regex cited("design principle ([0-9]+)");
  std::size_t citations = 0;
  for (const char* folder : {"core", "kernels", "sim", "tests", "tools", "platforms", "scenarios", "docs"})
    for (const auto& entry : std::filesystem::recursive_directory_iterator(test::source_path(folder))) {
      if (!entry.is_regular_file()) continue;
      const std::string ext = entry.path().extension().string();
      if (ext != ".cpp" && ext != ".hpp" && ext != ".cu" && ext != ".md" && ext != ".txt" && ext != ".sh" && ext != ".py")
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
