#include <catch2/catch.hpp>

#include "json_reader.hpp"

#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <functional>

using gisim::InputError;
using gisim::JsonObjectReader;
using nlohmann::json;

namespace {
std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("strict reader names file, key path and allowed range") {
  const json doc = json::parse(R"({"cycle": {"photons": -5, "mode": "odd", "depth": 2.5}, "extra": 1})");
  JsonObjectReader root(doc, "s.json", "");
  const auto cycle = root.object("cycle");
  const std::string photons = error_of([&] { cycle.integer("photons", 1, 1000000); });
  CHECK(photons.find("s.json") != std::string::npos);
  CHECK(photons.find("cycle.photons") != std::string::npos);
  CHECK(photons.find("[1, 1e+06]") != std::string::npos);
  const std::string mode = error_of([&] { cycle.choice("mode", {"worst_case", "physical"}); });
  CHECK(mode.find("\"worst_case\", \"physical\"") != std::string::npos);
  CHECK(error_of([&] { cycle.integer("depth", 1, 10); }).find("expected an integer") != std::string::npos);
  CHECK(error_of([&] { root.finish(); }).find("extra: unknown key") != std::string::npos);
  CHECK(error_of([&] { cycle.number("missing", 0, 1); }).find("cycle.missing: required key is missing") !=
        std::string::npos);
}

TEST_CASE("an unknown key's error lists the allowed keys, read or optional") {
  const json doc = json::parse(R"({"frames": 3, "framez": 4})");
  JsonObjectReader root(doc, "s.json", "");
  CHECK(root.integer("frames", 1, 10) == 3);
  CHECK(root.string_or("label", "none") == "none");
  const std::string e = error_of([&] { root.finish(); });
  CHECK(e.find("s.json: framez: unknown key; allowed keys here: frames, label") != std::string::npos);
  const json empty_doc = json::parse(R"({"x": 1})");
  CHECK(error_of([&] { JsonObjectReader(empty_doc, "e.json", "").finish(); }).find("no key is allowed here") !=
        std::string::npos);
}

TEST_CASE("strict reader accepts valid values and defaults") {
  const json doc = json::parse(R"({"a": 3, "b": 3.0, "c": true, "d": [1, 2]})");
  JsonObjectReader root(doc, "s.json", "");
  CHECK(root.integer("a", 0, 10) == 3);
  CHECK(root.integer("b", 0, 10) == 3);
  CHECK(root.boolean_or("c", false));
  CHECK(root.integer_list("d", 1, 2) == std::vector<std::int64_t>{1, 2});
  CHECK(root.number_or("e", 0.5, 0, 1) == 0.5);
  CHECK_NOTHROW(root.finish());
}

TEST_CASE("malformed and missing files are reported with the file name") {
  CHECK(error_of([] { gisim::load_json_file("/nonexistent/x.json"); }).find("/nonexistent/x.json: cannot open") !=
        std::string::npos);
  const std::string bad = std::string(GISIM_BINARY_DIR) + "/malformed_test.json";
  { std::ofstream(bad) << "{\"a\": [1, 2"; }
  CHECK(error_of([&] { gisim::load_json_file(bad); }).find("malformed JSON") != std::string::npos);
}

namespace {
std::string write_scratch(const std::string& name, const std::string& text) {
  const std::string path = std::string(GISIM_BINARY_DIR) + "/" + name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}
}  // namespace

TEST_CASE("deep nesting is refused at parse time, not a stack overflow in a message") {
  // 100,000 levels crashed dump() with SIGSEGV when the value was echoed in a message.
  const std::string deep = "{\"d\": [" + std::string(100000, '[') + std::string(100000, ']') + "]}";
  const std::string path = write_scratch("deep_nesting_test.json", deep);
  const std::string e = error_of([&] { gisim::load_json_file(path); });
  CHECK(e.find(path) != std::string::npos);
  CHECK(e.find("nested more than 64 levels") != std::string::npos);
  CHECK(e.find("d[0]") != std::string::npos);
  // Exactly the limit is accepted.
  const std::string ok = std::string(63, '[') + "{}" + std::string(63, ']');
  CHECK_NOTHROW(gisim::load_json_file(write_scratch("depth_limit_test.json", ok)));
}

TEST_CASE("a bad value is echoed as a bounded excerpt") {
  json big = json::array();
  for (int i = 0; i < 1000000; ++i) big.push_back(i);
  const json doc = {{"list", big}, {"nested", json::parse("[[[[[[[[1]]]]]]]]")}};
  JsonObjectReader root(doc, "s.json", "");
  const std::string e = error_of([&] { root.triple("list", 0, 1); });
  CHECK(e.find("s.json: list") != std::string::npos);
  CHECK(e.find("1000000 entries") != std::string::npos);
  CHECK(e.size() < 600);
  const std::string n = error_of([&] { root.number("nested", 0, 1); });
  CHECK(n.size() < 400);
  CHECK(gisim::excerpt(json::parse("[[[[[[[[1]]]]]]]]")) == "[[[[[...]]]]]");
}

TEST_CASE("a key given twice in an object is refused with its path") {
  const std::string path = write_scratch("duplicate_key_test.json", R"({"cycle": {"frames": "x", "frames": 77}})");
  const std::string e = error_of([&] { gisim::load_json_file(path); });
  CHECK(e.find(path) != std::string::npos);
  CHECK(e.find("cycle.frames: duplicate key \"frames\"") != std::string::npos);
  // The same key in sibling objects, or in objects inside a list, is fine.
  CHECK_NOTHROW(
      gisim::load_json_file(write_scratch("sibling_keys_test.json", R"({"a": [{"k": 1}, {"k": 2}], "b": {"k": 3}})")));
  const std::string in_list = error_of([&] {
    gisim::load_json_file(write_scratch("duplicate_in_list_test.json", R"({"a": [{"k": 1}, {"k": 2, "k": 3}]})"));
  });
  CHECK(in_list.find("a[1].k: duplicate key") != std::string::npos);
}

TEST_CASE("a NUL byte after or inside the document is refused") {
  const std::string trailing = write_scratch("trailing_nul_test.json", std::string("{\"a\": 1}\0", 9));
  CHECK(error_of([&] { gisim::load_json_file(trailing); }).find("byte 9 is a NUL character") != std::string::npos);
  const std::string hidden = write_scratch("hidden_nul_test.json", std::string("{\"a\": 1}\0{\"b\"", 14));
  CHECK(error_of([&] { gisim::load_json_file(hidden); }).find("NUL") != std::string::npos);
}

TEST_CASE("only regular files are opened: a directory or a FIFO is refused naming who asked") {
  const std::string dir = std::string(GISIM_BINARY_DIR) + "/a_directory_test";
  std::filesystem::create_directories(dir);
  const std::string e = error_of([&] { gisim::load_json_file(dir, "s.json: platform"); });
  CHECK(e.find("s.json: platform") != std::string::npos);
  CHECK(e.find(dir) != std::string::npos);
  CHECK(e.find("is a directory") != std::string::npos);
  const std::string fifo = std::string(GISIM_BINARY_DIR) + "/a_fifo_test";
  std::filesystem::remove(fifo);
  REQUIRE(mkfifo(fifo.c_str(), 0600) == 0);
  // Opening a FIFO with no writer blocks forever: this must return at once.
  CHECK(error_of([&] { gisim::load_json_file(fifo); }).find("is a FIFO") != std::string::npos);
  CHECK(error_of([&] { gisim::read_text_file(fifo, "t.json: x"); }).find("t.json: x") != std::string::npos);
  std::filesystem::remove(fifo);
}

TEST_CASE("input_file resolves beside the reader's file and names file and key") {
  const std::string dir = std::string(GISIM_BINARY_DIR) + "/input_file_test";
  std::filesystem::create_directories(dir + "/sub");
  write_scratch("input_file_test/sub/p.json", "{}");
  const json doc = {{"ok", "sub/p.json"}, {"folder", "sub"}, {"none", "nope.json"}, {"empty", ""}};
  JsonObjectReader root(doc, dir + "/s.json", "");
  CHECK(root.input_file("ok") == dir + "/sub/p.json");
  CHECK(error_of([&] {
          root.input_file("folder");
        }).find(dir + "/s.json: folder: \"" + dir + "/sub\": is a directory") != std::string::npos);
  CHECK(error_of([&] { root.input_file("none"); }).find("s.json: none") != std::string::npos);
  CHECK(error_of([&] { root.input_file("empty"); }).find("s.json: empty: empty path") != std::string::npos);
}
