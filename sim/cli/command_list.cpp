// The subcommands gisim has, in one place: main parses with them, and the man page, the completion
// script and their test walk the same tree.
#include "cli/commands.hpp"

namespace gisim::cli {

void add_commands(CLI::App& app, Subcommands& out) {
  for (auto add : {add_run_commands, add_calibrate_network_command, add_merge_command, add_calibrate_command,
                   add_calibrate_device_command, add_map_commands, add_docs_command, add_kernels_info_command,
                   add_platform_command, add_advise_command, add_reference_commands})
    add(app, out);
}

}  // namespace gisim::cli
