#pragma once
// What gisim's man page and bash completion read from the CLI11 tree that parses its command line:
// the commands and options a user sees (CLI11 hides those in the empty group, as --help does).
#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace gisim::cli {

std::vector<const CLI::App*> visible_subcommands(const CLI::App& app);
std::vector<const CLI::Option*> visible_options(const CLI::App& app);  // positionals included
// A positional argument (SCENARIO), not an option (--out).
bool is_argument(const CLI::Option& option);
// "-h, --help" as a user types them; an argument's name.
std::vector<std::string> option_names(const CLI::Option& option);
bool takes_value(const CLI::Option& option);
// The allowed values of an option checked by CLI::IsMember ("{a,b}" in its type name); none otherwise.
std::vector<std::string> option_choices(const CLI::Option& option);

}  // namespace gisim::cli
