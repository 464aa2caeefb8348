#include "cli/commands.hpp"

#include "json_reader.hpp"

#include <filesystem>
#include <fstream>

namespace gisim::cli {

void write_text_atomically(const std::string& path, const std::string& text) {
  std::error_code ignored;
  std::filesystem::create_directories(std::filesystem::absolute(path).parent_path(), ignored);
  const std::string partial = path + ".partial";
  {
    std::ofstream out(partial);
    out << text;
    if (!out) throw InputError(path + ": cannot write");
  }
  std::error_code renamed;
  std::filesystem::rename(partial, path, renamed);
  if (renamed) throw InputError(path + ": cannot rename " + partial + " into place: " + renamed.message());
}

}  // namespace gisim::cli
