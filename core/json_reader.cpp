#include "json_reader.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

namespace gisim {

namespace {
std::string range_text(double lo, double hi) {
  std::ostringstream s;
  s << "[" << lo << ", " << hi << "]";
  return s.str();
}
}  // namespace

nlohmann::json load_json_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open file (missing or unreadable)");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(path + ": malformed JSON: " + e.what());
  } catch (const nlohmann::json::out_of_range& e) {  // e.g. 1e400: "number overflow" (error 406)
    throw InputError(path + ": malformed JSON (number out of range; allowed: finite numbers): " + e.what());
  }
}

JsonObjectReader::JsonObjectReader(const nlohmann::json& value, std::string file, std::string where)
    : value_(&value), file_(std::move(file)), where_(std::move(where)) {
  if (!value.is_object())
    throw InputError(file_ + ": " + (where_.empty() ? std::string("(document)") : where_) +
                     ": expected a JSON object, got " + value.type_name());
}

std::string JsonObjectReader::path_of(const std::string& key) const {
  return where_.empty() ? key : where_ + "." + key;
}

void JsonObjectReader::fail(const std::string& key, const std::string& message) const {
  throw InputError(file_ + ": " + path_of(key) + ": " + message);
}

bool JsonObjectReader::has(const std::string& key) const {
  asked_.insert(key);  // every accessor asks here first: the keys a loader knows, for finish()
  return value_->contains(key);
}

const nlohmann::json& JsonObjectReader::require(const std::string& key) const {
  if (!has(key)) fail(key, "required key is missing");
  read_.insert(key);
  return (*value_)[key];
}

const nlohmann::json& JsonObjectReader::raw(const std::string& key) const { return require(key); }

double JsonObjectReader::number(const std::string& key, double lo, double hi) const {
  const auto& v = require(key);
  if (!v.is_number()) fail(key, std::string("expected a number in ") + range_text(lo, hi) + ", got " + v.type_name());
  const double x = v.get<double>();
  if (!std::isfinite(x) || x < lo || x > hi)
    fail(key, "value " + v.dump() + " is out of range; allowed " + range_text(lo, hi));
  return x;
}

double JsonObjectReader::number_or(const std::string& key, double fallback, double lo, double hi) const {
  return has(key) ? number(key, lo, hi) : fallback;
}

std::int64_t JsonObjectReader::integer(const std::string& key, std::int64_t lo, std::int64_t hi) const {
  const auto& v = require(key);
  const std::string allowed = "an integer in " + range_text(double(lo), double(hi));
  if (!v.is_number_integer()) {
    // 3.0 is accepted as 3; 3.5 or "3" is not.
    if (v.is_number_float() && std::floor(v.get<double>()) == v.get<double>() && std::isfinite(v.get<double>())) {
      const double d = v.get<double>();
      if (d < double(lo) || d > double(hi)) fail(key, "value " + v.dump() + " is out of range; allowed " + allowed);
      return std::int64_t(d);
    }
    fail(key, "expected " + allowed + ", got " + (v.is_number() ? v.dump() : std::string(v.type_name())));
  }
  if (v.is_number_unsigned() && v.get<std::uint64_t>() > std::uint64_t(INT64_MAX))
    fail(key, "value " + v.dump() + " is out of range; allowed " + allowed);
  const std::int64_t x = v.get<std::int64_t>();
  if (x < lo || x > hi) fail(key, "value " + v.dump() + " is out of range; allowed " + allowed);
  return x;
}

std::int64_t JsonObjectReader::integer_or(const std::string& key, std::int64_t fallback, std::int64_t lo,
                                          std::int64_t hi) const {
  return has(key) ? integer(key, lo, hi) : fallback;
}

bool JsonObjectReader::boolean_or(const std::string& key, bool fallback) const {
  if (!has(key)) return fallback;
  const auto& v = require(key);
  if (!v.is_boolean()) fail(key, std::string("expected true or false, got ") + v.type_name());
  return v.get<bool>();
}

std::string JsonObjectReader::string(const std::string& key) const {
  const auto& v = require(key);
  if (!v.is_string()) fail(key, std::string("expected a string, got ") + v.type_name());
  return v.get<std::string>();
}

std::string JsonObjectReader::string_or(const std::string& key, const std::string& fallback) const {
  return has(key) ? string(key) : fallback;
}

std::string JsonObjectReader::choice(const std::string& key, std::initializer_list<const char*> allowed) const {
  const std::string s = string(key);
  std::string list;
  for (const char* a : allowed) {
    if (s == a) return s;
    list += (list.empty() ? "\"" : ", \"") + std::string(a) + "\"";
  }
  fail(key, "value \"" + s + "\" is not allowed; allowed: " + list);
}

std::string JsonObjectReader::choice_or(const std::string& key, const std::string& fallback,
                                        std::initializer_list<const char*> allowed) const {
  return has(key) ? choice(key, allowed) : fallback;
}

std::vector<std::int64_t> JsonObjectReader::integer_list(const std::string& key, std::int64_t lo,
                                                         std::int64_t hi) const {
  const auto& v = require(key);
  const std::string allowed = "a non-empty list of integers in " + range_text(double(lo), double(hi));
  if (!v.is_array() || v.empty()) fail(key, "expected " + allowed + ", got " + v.dump());
  std::vector<std::int64_t> out;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const auto& e = v[i];
    if (!e.is_number_integer() || e.get<std::int64_t>() < lo || e.get<std::int64_t>() > hi)
      fail(key + "[" + std::to_string(i) + "]", "value " + e.dump() + " not allowed; expected " + allowed);
    out.push_back(e.get<std::int64_t>());
  }
  return out;
}

std::vector<double> JsonObjectReader::triple(const std::string& key, double lo, double hi) const {
  const auto& v = require(key);
  const std::string allowed = "three numbers, each in " + range_text(lo, hi);
  if (!v.is_array() || v.size() != 3) fail(key, "expected " + allowed + ", got " + v.dump());
  std::vector<double> out;
  for (std::size_t i = 0; i < 3; ++i) {
    if (!v[i].is_number()) fail(key, "expected " + allowed + ", got " + v.dump());
    const double x = v[i].get<double>();
    if (!std::isfinite(x) || x < lo || x > hi) fail(key, "value " + v.dump() + " out of range; expected " + allowed);
    out.push_back(x);
  }
  return out;
}

JsonObjectReader JsonObjectReader::object(const std::string& key) const {
  const auto& v = require(key);
  if (!v.is_object()) fail(key, std::string("expected a JSON object, got ") + v.type_name());
  return JsonObjectReader(v, file_, path_of(key));
}

std::optional<JsonObjectReader> JsonObjectReader::optional_object(const std::string& key) const {
  if (!has(key)) return std::nullopt;
  return object(key);
}

std::vector<JsonObjectReader> JsonObjectReader::object_list(const std::string& key) const {
  const auto& v = require(key);
  if (!v.is_array()) fail(key, std::string("expected a list of objects, got ") + v.type_name());
  std::vector<JsonObjectReader> out;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const std::string item = path_of(key) + "[" + std::to_string(i) + "]";
    if (!v[i].is_object()) throw InputError(file_ + ": " + item + ": expected a JSON object, got " + v[i].type_name());
    out.emplace_back(v[i], file_, item);
  }
  return out;
}

void JsonObjectReader::finish() const {
  for (const auto& item : value_->items()) {
    if (!read_.count(item.key())) {
      std::string allowed;
      for (const auto& k : asked_) allowed += (allowed.empty() ? "" : ", ") + k;
      fail(item.key(), "unknown key" + (allowed.empty() ? std::string("; no key is allowed here")
                                                        : "; allowed keys here: " + allowed));
    }
  }
}

}  // namespace gisim
