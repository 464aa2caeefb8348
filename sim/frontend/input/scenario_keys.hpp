#pragma once
// Every key a scenario file may hold, in one table (as Mitsuba documents each plugin's parameters at
// its top): its path, type, range or choices, default and meaning. The scenario loader reads each
// key through this table (scenario.cpp, accuracy_spec.cpp), and scenarios/README.md's key table is
// generated from it (generated_docs.hpp, `gisim docs --write scenarios/README.md`; test_docs fails when they differ), so
// the checks and the documentation cannot drift apart. A new key is one line here plus its read.
#include "json_reader.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace gisim {

enum class KeyType { Integer, Number, Boolean, String, Choice, Path, Series, Object };

struct ScenarioKey {
  const char* path = "";  // "cycle.frames": its place in the scenario file
  KeyType type = KeyType::String;
  double lo = 0, hi = 0;             // Integer, Number, Series: each value's range
  std::vector<const char*> choices;  // Choice
  const char* fallback = nullptr;    // the default as JSON text ("10", "\"blocking\""); nullptr: none
  const char* absent = nullptr;      // without a default: what leaving the key out means; nullptr: required
  const char* condition = "";        // what else is checked, in words ("physical only")
  const char* meaning = "";

  bool required() const { return fallback == nullptr && absent == nullptr; }
  std::string name() const;  // the last part of the path, as the object holding it spells it
};

// The table, in the order scenarios/README.md shows it.
const std::vector<ScenarioKey>& scenario_keys();

// The key at `path`; throws std::logic_error for a path not in the table (a loader bug).
const ScenarioKey& scenario_key(const std::string& path);

// Reads the key at `path` from `object` (the object holding it) with the table's range, choices and
// default: the default when it is absent, an InputError naming file, key path and what is allowed
// when it is missing (required), of the wrong type or out of range. Each throws std::logic_error
// when the table gives the key another type.
std::int64_t read_integer_key(const JsonObjectReader& object, const std::string& path);
double read_number_key(const JsonObjectReader& object, const std::string& path);
bool read_boolean_key(const JsonObjectReader& object, const std::string& path);
std::string read_string_key(const JsonObjectReader& object, const std::string& path);
std::string read_choice_key(const JsonObjectReader& object, const std::string& path);
std::string read_path_key(const JsonObjectReader& object, const std::string& path);  // a regular file (input_file)

}  // namespace gisim
