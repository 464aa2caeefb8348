#include "mutation.hpp"

#include <algorithm>
#include <cctype>
#include <cstring>
#include <vector>

namespace gisim::fuzz {

namespace {

const std::vector<std::string> kNumbers = {"0",
                                           "-0",
                                           "-1",
                                           "1",
                                           "3.5",
                                           "1e30",
                                           "1.0000001e30",
                                           "-1e30",
                                           "3e9",
                                           "1e31",
                                           "1e-45",
                                           "1e-300",
                                           "1e308",
                                           "1e400",
                                           "2147483647",
                                           "2147483648",
                                           "-2147483649",
                                           "4294967296",
                                           "9223372036854775807",
                                           "18446744073709551616",
                                           "nan",
                                           "inf",
                                           "\"7\"",
                                           "null",
                                           "[]",
                                           "{}",
                                           "[1,2,3]",
                                           "true",
                                           "65536",
                                           "100000000",
                                           "1.5",
                                           "1e-9"};

const std::vector<std::string> kStrings = {
    "\"\"",        "\".\"",       "\"..\"",        "\"/\"",           "\"a b\"",          "\"node:2\"",  "\"<&>\"",
    "\"x\\\"y\"",  "\"\\u0000\"", "\"/dev/null\"", "\"/proc\"",       "\"missing.json\"", "\"../\"",     "\"nan\"",
    "\"diffuse\"", "\"mesh\"",    "\"physical\"",  "\"sphere_mesh\"", "\"area\"",         "\"compact\"", "\"async\""};

const std::string kBytes = "\"[]{},:-.e0\\\n\r\t \x01\xff";

std::size_t pick(std::mt19937_64& rng, std::size_t n) { return n == 0 ? 0 : std::size_t(rng() % n); }

// Token spans of one kind: numbers (or OBJ indices) or JSON strings.
std::vector<std::pair<std::size_t, std::size_t>> spans(const std::string& t, bool numbers) {
  std::vector<std::pair<std::size_t, std::size_t>> out;
  for (std::size_t i = 0; i < t.size();) {
    if (numbers && (std::isdigit(static_cast<unsigned char>(t[i])) || t[i] == '-')) {
      std::size_t j = i + 1;
      while (j < t.size() && (std::isdigit(static_cast<unsigned char>(t[j])) ||
                              (t[j] != '\0' && std::strchr(".eE+-", t[j]) != nullptr)))
        ++j;
      out.emplace_back(i, j - i);
      i = j;
    } else if (!numbers && t[i] == '"') {
      std::size_t j = i + 1;
      while (j < t.size() && t[j] != '"') j += t[j] == '\\' ? 2 : 1;
      if (j >= t.size()) break;
      out.emplace_back(i, j + 1 - i);
      i = j + 1;
    } else {
      ++i;
    }
  }
  return out;
}

std::string one_mutation(std::string t, std::mt19937_64& rng) {
  const std::size_t at = pick(rng, t.size() + 1);
  switch (pick(rng, 12)) {
    case 0:  // flip a byte
      if (!t.empty()) t[std::min(at, t.size() - 1)] ^= char(1u << pick(rng, 8));
      break;
    case 1:  // delete a short span
      if (!t.empty()) t.erase(std::min(at, t.size() - 1), 1 + pick(rng, 8));
      break;
    case 2:  // insert a structural byte
      t.insert(at, 1, kBytes[pick(rng, kBytes.size())]);
      break;
    case 3:
    case 4: {  // a number becomes an edge value
      const auto s = spans(t, true);
      if (!s.empty()) {
        const auto [from, n] = s[pick(rng, s.size())];
        t.replace(from, n, kNumbers[pick(rng, kNumbers.size())]);
      }
      break;
    }
    case 5: {  // a string becomes an edge value
      const auto s = spans(t, false);
      if (!s.empty()) {
        const auto [from, n] = s[pick(rng, s.size())];
        t.replace(from, n, kStrings[pick(rng, kStrings.size())]);
      }
      break;
    }
    case 6: {  // duplicate a "key": value pair inside its object
      const auto s = spans(t, false);
      if (!s.empty()) {
        const auto [from, n] = s[pick(rng, s.size())];
        const std::size_t end = t.find_first_of(",}", from + n);
        if (end != std::string::npos) t.insert(end, ", " + t.substr(from, end - from));
      }
      break;
    }
    case 7: {  // repeat a span many times (long lists, long lines)
      const std::size_t n = 1 + pick(rng, 40);
      const std::string piece = t.substr(std::min(at, t.size()), n);
      std::string rep;
      for (std::size_t k = 0, times = 2 + pick(rng, 2000); k < times; ++k) rep += piece;
      t.insert(std::min(at, t.size()), rep);
      break;
    }
    case 8:  // truncate
      t.resize(std::min(at, t.size()));
      break;
    case 9: {  // wrap a value in deep nesting
      const std::size_t depth = pick(rng, 3) == 0 ? 100000 : 1 + pick(rng, 80);
      const std::size_t colon = t.find(':', at);
      if (colon != std::string::npos) {
        const std::size_t end = t.find_first_of(",}", colon);
        if (end != std::string::npos) {
          t.insert(end, std::string(depth, ']'));
          t.insert(colon + 1, std::string(depth, '['));
        }
      }
      break;
    }
    case 10:  // NUL, CR-only line ends
      if (pick(rng, 2) == 0) {
        t.insert(at, 1, '\0');
      } else {
        std::replace(t.begin(), t.end(), '\n', '\r');
      }
      break;
    default: {  // swap two lines (OBJ and CSV order)
      const std::size_t a = t.rfind('\n', at), b = t.find('\n', at);
      if (a != std::string::npos && b != std::string::npos && a < b) {
        const std::string line = t.substr(a, b - a);
        t.erase(a, b - a);
        t.insert(std::min(pick(rng, t.size() + 1), t.size()), line);
      }
      break;
    }
  }
  return t;
}

}  // namespace

std::string mutate(const std::string& text, std::mt19937_64& rng) {
  std::string t = text;
  for (std::size_t k = 0, n = 1 + pick(rng, 4); k < n; ++k) t = one_mutation(t, rng);
  return t;
}

}  // namespace gisim::fuzz
