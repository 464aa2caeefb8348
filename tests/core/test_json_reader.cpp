#include <catch2/catch.hpp>

#include "json_reader.hpp"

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
