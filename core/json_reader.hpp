#pragma once
// Strict reading of JSON input files (design principle 8). Every error names the file, the key path
// and what is allowed; keys that nobody read are reported as unknown by finish().
#include <nlohmann/json.hpp>

#include <cstdint>
#include <initializer_list>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace gisim {

// Any problem with user input. what() is the full user-facing message.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Deepest nesting of arrays and objects a JSON input may have.
inline constexpr std::size_t kMaxJsonDepth = 64;

// Throws InputError unless `path` is a regular file (a directory or a FIFO is refused before it is
// opened). `where` names who asked for it ("scenarios/x.json: platform"); empty: the path alone.
void require_regular_file(const std::string& path, const std::string& where = "");

// The whole content of a regular file (checked as above).
std::string read_text_file(const std::string& path, const std::string& where = "");

// Parses a JSON file; throws InputError naming the file for a missing or non-regular file,
// malformed JSON, a NUL byte, nesting deeper than kMaxJsonDepth or a key given twice in an object.
nlohmann::json load_json_file(const std::string& path, const std::string& where = "");

// `relative` resolved against the folder of `file` (unchanged when absolute), lexically normalised.
std::string path_beside(const std::string& file, const std::string& relative);

// A value's JSON text for messages, cut to about `max_chars` characters and 4 levels.
std::string excerpt(const nlohmann::json& value, std::size_t max_chars = 160);

class JsonObjectReader {
 public:
  // `where` is the key path of this object ("" for the document root).
  JsonObjectReader(const nlohmann::json& value, std::string file, std::string where);

  bool has(const std::string& key) const;

  double number(const std::string& key, double lo, double hi) const;
  double number_or(const std::string& key, double fallback, double lo, double hi) const;
  std::int64_t integer(const std::string& key, std::int64_t lo, std::int64_t hi) const;
  std::int64_t integer_or(const std::string& key, std::int64_t fallback, std::int64_t lo, std::int64_t hi) const;
  bool boolean_or(const std::string& key, bool fallback) const;
  std::string string(const std::string& key) const;
  std::string string_or(const std::string& key, const std::string& fallback) const;
  // A string restricted to a set of choices.
  std::string choice(const std::string& key, std::initializer_list<const char*> allowed) const;
  std::string choice(const std::string& key, const std::vector<const char*>& allowed) const;
  std::string choice_or(const std::string& key, const std::string& fallback,
                        std::initializer_list<const char*> allowed) const;
  // A list of integers, each within [lo, hi], non-empty.
  std::vector<std::int64_t> integer_list(const std::string& key, std::int64_t lo, std::int64_t hi) const;
  // Three numbers [x, y, z], each within [lo, hi].
  std::vector<double> triple(const std::string& key, double lo, double hi) const;

  // A path to an input file, relative to this reader's file unless absolute, that must be a
  // regular file; a missing one, a directory or a FIFO fails naming this file and the key.
  std::string input_file(const std::string& key) const;

  JsonObjectReader object(const std::string& key) const;
  std::optional<JsonObjectReader> optional_object(const std::string& key) const;
  std::vector<JsonObjectReader> object_list(const std::string& key) const;
  const nlohmann::json& raw(const std::string& key) const;  // marks the key as read

  // Throws for every key that no accessor read: unknown keys are errors, not silently ignored; the
  // message lists the keys the accessors looked for (the allowed ones).
  void finish() const;

  const std::string& file() const { return file_; }
  std::string path_of(const std::string& key) const;
  [[noreturn]] void fail(const std::string& key, const std::string& message) const;

 private:
  const nlohmann::json& require(const std::string& key) const;

  const nlohmann::json* value_;
  std::string file_;
  std::string where_;
  mutable std::set<std::string> read_;
  mutable std::set<std::string> asked_;  // every key an accessor looked for, present or not
};

}  // namespace gisim
