#include "json_reader.hpp"

#include <sys/stat.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

namespace gisim {

namespace {
std::string range_text(double lo, double hi) {
  std::ostringstream s;
  s << "[" << lo << ", " << hi << "]";
  return s.str();
}

// Depth-limited, length-limited text of a value for messages: a 1,000,000-element list must not
// become a 6 MB message, nor a deeply nested one overflow the stack.
void append_excerpt(const nlohmann::json& v, std::string& out, std::size_t max_chars, int depth) {
  if (out.size() > max_chars) return;
  if (!v.is_structured()) {
    const std::string text = v.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    out += text.size() > max_chars ? text.substr(0, max_chars) + "..." : text;
    return;
  }
  const bool array = v.is_array();
  if (depth >= 4 && !v.empty()) {
    out += array ? "[...]" : "{...}";
    return;
  }
  out += array ? "[" : "{";
  std::size_t i = 0;
  for (auto it = v.begin(); it != v.end(); ++it, ++i) {
    if (i > 0) out += ",";  // compact, as nlohmann's dump()
    if (out.size() > max_chars) {
      out += "... (" + std::to_string(v.size()) + " entries)";
      break;
    }
    if (!array) out += nlohmann::json(it.key()).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + ":";
    append_excerpt(*it, out, max_chars, depth + 1);
  }
  out += array ? "]" : "}";
}

// Checks made while parsing: nesting depth (the DOM, its destructor and dump() recurse) and
// duplicate keys (nlohmann keeps the last one silently).
// Depth and duplicate keys, checked in a SAX pass of its own before the document is built: a
// parser callback would do it in one pass, but nlohmann's callback parser rescans the enclosing
// array at every object's end, which is quadratic (65,536 lights took 1.4 s to refuse).
class StructureCheck : public nlohmann::json_sax<nlohmann::json> {
 public:
  explicit StructureCheck(std::string file) : file_(std::move(file)) {}

  bool null() override { return entry_done(); }
  bool boolean(bool) override { return entry_done(); }
  bool number_integer(number_integer_t) override { return entry_done(); }
  bool number_unsigned(number_unsigned_t) override { return entry_done(); }
  bool number_float(number_float_t, const string_t&) override { return entry_done(); }
  bool string(string_t&) override { return entry_done(); }
  bool binary(binary_t&) override { return entry_done(); }
  bool start_object(std::size_t) override { return open(false); }
  bool start_array(std::size_t) override { return open(true); }
  bool end_object() override { return close(); }
  bool end_array() override { return close(); }
  bool key(string_t& k) override {
    Level& l = levels_.back();
    l.key = k;
    if (!l.keys.insert(l.key).second) {
      levels_.push_back(Level{});  // so that path() names the duplicated key
      throw InputError(file_ + ": " + path() + ": duplicate key \"" + k + "\"; allowed: each key once per object");
    }
    return true;
  }
  // A syntax error stops this pass; the parse that builds the document then reports it.
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) override { return false; }

 private:
  struct Level {
    bool array = false;
    std::size_t index = 0;  // array: entries completed so far
    std::string key;        // object: the key being read
    std::set<std::string> keys;
  };

  std::string path() const {
    std::string p;
    for (std::size_t i = 0; i + 1 < levels_.size(); ++i)
      p += levels_[i].array ? "[" + std::to_string(levels_[i].index) + "]" : (p.empty() ? "" : ".") + levels_[i].key;
    return p.empty() ? "(document)" : p;
  }
  bool open(bool array) {
    levels_.push_back(Level{array, 0, {}, {}});
    if (levels_.size() > kMaxJsonDepth) {
      levels_.pop_back();
      throw InputError(file_ + ": " + path() + ": nested more than " + std::to_string(kMaxJsonDepth) +
                       " levels deep; allowed: at most " + std::to_string(kMaxJsonDepth));
    }
    return true;
  }
  bool close() {
    levels_.pop_back();
    return entry_done();
  }
  bool entry_done() {
    if (!levels_.empty() && levels_.back().array) ++levels_.back().index;
    return true;
  }

  std::string file_;
  std::vector<Level> levels_;
};
}  // namespace

void require_regular_file(const std::string& path, const std::string& where) {
  const std::string who = where.empty() ? path : where + ": \"" + path + "\"";
  struct stat st {};
  if (path.empty()) throw InputError(who + ": empty path; allowed: a regular file");
  if (::stat(path.c_str(), &st) != 0) throw InputError(who + ": cannot open file (missing or unreadable)");
  // A directory fails mid-read and a FIFO blocks the open forever: refuse both before opening.
  if (!S_ISREG(st.st_mode))
    throw InputError(who + ": is " +
                     (S_ISDIR(st.st_mode)    ? "a directory"
                      : S_ISFIFO(st.st_mode) ? "a FIFO"
                                             : "not a regular file") +
                     "; allowed: a regular file");
}

std::string read_text_file(const std::string& path, const std::string& where) {
  require_regular_file(path, where);
  std::ifstream in(path, std::ios::binary);
  std::string text;
  if (in) text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  if (!in.is_open() || in.bad())
    throw InputError((where.empty() ? path : where + ": \"" + path + "\"") + ": cannot read file");
  return text;
}

std::string excerpt(const nlohmann::json& value, std::size_t max_chars) {
  std::string out;
  append_excerpt(value, out, max_chars, 0);
  return out;
}

nlohmann::json load_json_file(const std::string& path, const std::string& where) {
  const std::string text = read_text_file(path, where);
  // nlohmann stops at a NUL as at the end of input, so "{...}\0garbage" would pass unseen.
  if (const auto nul = text.find('\0'); nul != std::string::npos)
    throw InputError(path + ": malformed JSON: byte " + std::to_string(nul + 1) +
                     " is a NUL character; allowed: UTF-8 JSON text without NUL bytes");
  try {
    StructureCheck check{path};
    nlohmann::json::sax_parse(text, &check);
    return nlohmann::json::parse(text);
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
    fail(key, "value " + excerpt(v) + " is out of range; allowed " + range_text(lo, hi));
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
      if (d < double(lo) || d > double(hi)) fail(key, "value " + excerpt(v) + " is out of range; allowed " + allowed);
      return std::int64_t(d);
    }
    fail(key, "expected " + allowed + ", got " + (v.is_number() ? excerpt(v) : std::string(v.type_name())));
  }
  if (v.is_number_unsigned() && v.get<std::uint64_t>() > std::uint64_t(INT64_MAX))
    fail(key, "value " + excerpt(v) + " is out of range; allowed " + allowed);
  const std::int64_t x = v.get<std::int64_t>();
  if (x < lo || x > hi) fail(key, "value " + excerpt(v) + " is out of range; allowed " + allowed);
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
  return choice(key, std::vector<const char*>(allowed));
}

std::string JsonObjectReader::choice(const std::string& key, const std::vector<const char*>& allowed) const {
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
  if (!v.is_array() || v.empty()) fail(key, "expected " + allowed + ", got " + excerpt(v));
  std::vector<std::int64_t> out;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const auto& e = v[i];
    if (!e.is_number_integer() || e.get<std::int64_t>() < lo || e.get<std::int64_t>() > hi)
      fail(key + "[" + std::to_string(i) + "]", "value " + excerpt(e) + " not allowed; expected " + allowed);
    out.push_back(e.get<std::int64_t>());
  }
  return out;
}

std::vector<double> JsonObjectReader::triple(const std::string& key, double lo, double hi) const {
  const auto& v = require(key);
  const std::string allowed = "three numbers, each in " + range_text(lo, hi);
  if (!v.is_array() || v.size() != 3) fail(key, "expected " + allowed + ", got " + excerpt(v));
  std::vector<double> out;
  for (std::size_t i = 0; i < 3; ++i) {
    if (!v[i].is_number()) fail(key, "expected " + allowed + ", got " + excerpt(v));
    const double x = v[i].get<double>();
    if (!std::isfinite(x) || x < lo || x > hi) fail(key, "value " + excerpt(v) + " out of range; expected " + allowed);
    out.push_back(x);
  }
  return out;
}

std::string path_beside(const std::string& file, const std::string& relative) {
  if (!relative.empty() && relative[0] == '/') return relative;
  const auto slash = file.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : file.substr(0, slash);
  // "scenarios/../platforms/x.json" reads better as "platforms/x.json" in every message.
  return std::filesystem::path(dir + "/" + relative).lexically_normal().string();
}

std::string JsonObjectReader::input_file(const std::string& key) const {
  const std::string rel = string(key);
  if (rel.empty()) fail(key, "empty path; allowed: a path to a regular file");
  const std::string path = path_beside(file_, rel);
  require_regular_file(path, file_ + ": " + path_of(key));
  return path;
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
