// gisim man-page and gisim completion bash: the man page and the completion script from the very
// CLI11 tree that parses gisim's command line. Hidden from --help; the build runs them to make the
// installed files (sim/CMakeLists.txt).
#include "cli/commands.hpp"
#include "cli/reference_docs.hpp"

#include <cstdio>
#include <memory>

namespace gisim::cli {

void add_reference_commands(CLI::App& app, Subcommands& out) {
  auto* man = app.add_subcommand("man-page", "Print gisim(1), the man page, in roff")->group("");
  out.push_back({man, [&app](const std::string&) {
                   std::fputs(man_page(app, "gisim " + version_number()).c_str(), stdout);
                   return kExitDone;
                 }});
  auto shell = std::make_shared<std::string>();
  auto* completion = app.add_subcommand("completion", "Print the shell completion script")->group("");
  completion->add_option("SHELL", *shell, "the shell")->required()->check(CLI::IsMember({"bash"}));
  out.push_back({completion, [&app, shell](const std::string&) {
                   std::fputs(bash_completion(app).c_str(), stdout);
                   return kExitDone;
                 }});
}

}  // namespace gisim::cli
