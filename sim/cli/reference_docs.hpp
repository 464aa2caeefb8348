#pragma once
// gisim's man page and bash completion, generated from the CLI11 tree that parses its command line,
// so that neither misses a command or an option (installed by cmake --install; see sim/CMakeLists.txt).
#include <CLI/CLI.hpp>

#include <string>

namespace gisim::cli {

// gisim(1) in man(7) roff: the root's options, then each command with its arguments and options,
// then the root's footer (exit statuses, data lookup).
std::string man_page(const CLI::App& root, const std::string& version);
// A bash completion script defining _gisim and `complete -F _gisim gisim`: commands, each command's
// options, the choices of options that have them, file names for other values. Plain bash: it needs
// no bash-completion helpers.
std::string bash_completion(const CLI::App& root);

}  // namespace gisim::cli
