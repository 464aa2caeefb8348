#pragma once
// Deterministic, structure-aware mutations of a text input file (JSON, OBJ or CSV) for the loader
// fuzz campaign: the same (text, seed) always gives the same mutant, so a failure is replayed by
// its mutant number alone.
#include <cstdint>
#include <random>
#include <string>

namespace gisim::fuzz {

// Applies 1 to 4 mutations drawn from `rng`: byte edits, number and string tokens swapped for edge
// values, keys duplicated, spans repeated or cut, deep nesting, NUL and CR bytes, truncation.
std::string mutate(const std::string& text, std::mt19937_64& rng);

}  // namespace gisim::fuzz
