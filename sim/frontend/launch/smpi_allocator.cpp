#include "frontend/launch/smpi_allocator.hpp"

#include "frontend/launch/launcher.hpp"
#include "json_reader.hpp"

#include <cstdlib>
#include <filesystem>

namespace gisim {

namespace {

// Where CMake found libjemalloc.so.2 ("" when it did not, or when the front end is built with a
// sanitizer, whose runtime must be the process's allocator).
#if defined(__SANITIZE_ADDRESS__)
constexpr const char* kJemalloc = "";
#else
constexpr const char* kJemalloc = GISIM_JEMALLOC_LIBRARY;
#endif

std::string environment(const char* name) {
  const char* value = std::getenv(name);
  return value ? value : "";
}

}  // namespace

SmpiAllocator smpi_allocator() {
  const std::string chosen = environment("GISIM_SMPI_ALLOCATOR");
  const bool built_with = *kJemalloc != '\0';
  const bool present = built_with && std::filesystem::exists(kJemalloc);
  if (chosen == "system") return {"system", "", "GISIM_SMPI_ALLOCATOR=system"};
  if (chosen == "jemalloc") {
    if (!present)
      throw InputError(std::string("GISIM_SMPI_ALLOCATOR=jemalloc: ") +
                       (built_with ? std::string(kJemalloc) + " is missing (Debian package libjemalloc2)"
                                   : "this gisim was built without libjemalloc (Debian package libjemalloc2)") +
                       "; allowed: jemalloc, system");
    return {"jemalloc", kJemalloc, "GISIM_SMPI_ALLOCATOR=jemalloc"};
  }
  if (!chosen.empty())
    throw InputError("GISIM_SMPI_ALLOCATOR=" + chosen + ": not an allocator; allowed: jemalloc, system");
  if (!built_with) return {"system", "", "the default: this gisim was built without libjemalloc"};
  if (!present) return {"system", "", std::string("the default: ") + kJemalloc + " is missing"};
  if (!environment("LD_PRELOAD").empty()) return {"system", "", "the default: LD_PRELOAD is set, and kept as it is"};
  return {"jemalloc", kJemalloc, "the default"};
}

std::string allocator_environment(const SmpiAllocator& allocator) {
  if (allocator.library.empty()) return "";
  const std::string preloaded = environment("LD_PRELOAD");
  return "LD_PRELOAD=" + shell_quote(preloaded.empty() ? allocator.library : preloaded + ":" + allocator.library) + " ";
}

}  // namespace gisim
