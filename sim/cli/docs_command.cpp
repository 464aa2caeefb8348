// gisim docs: the READMEs' tables generated from the loaders' specs, checked or rewritten in place.
#include "cli/commands.hpp"

#include "frontend/analysis/generated_docs.hpp"
#include "json_reader.hpp"

#include <cstdio>
#include <fstream>
#include <iterator>
#include <memory>

namespace gisim::cli {
namespace {

struct DocsRequest {
  std::vector<std::string> files;
  bool write = false;
};

// Exit 1 when a table is stale and not rewritten, so a check in CI fails.
int docs_command(const DocsRequest& q) {
  int stale = 0;
  for (const auto& file : q.files) {
    std::ifstream in(file);
    if (!in) throw InputError(file + ": cannot read");
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::string regenerated = with_generated_blocks(text, file);
    if (regenerated == text) continue;
    if (!q.write) {
      std::printf("%s: generated tables differ from the specs (gisim docs --write %s)\n", file.c_str(), file.c_str());
      ++stale;
      continue;
    }
    write_text_atomically(file, regenerated);
    std::printf("%s: generated tables rewritten\n", file.c_str());
  }
  return stale > 0 ? kExitRunFailed : kExitDone;
}

}  // namespace

void add_docs_command(CLI::App& app, Subcommands& out) {
  auto q = std::make_shared<DocsRequest>();
  auto* docs = app.add_subcommand("docs", "Check (or --write) the READMEs' tables generated from the loaders' specs");
  docs->add_option("FILE", q->files, "Markdown files with generated blocks")->required();
  docs->add_flag("--write", q->write, "rewrite the generated tables in place");
  out.push_back({docs, [q](const std::string&) { return docs_command(*q); }});
}

}  // namespace gisim::cli
