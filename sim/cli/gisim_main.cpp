// gisim: the command-line front end. Thin by design: it parses, validates, launches and writes;
// the model lives in the frame-cycle program and the platform files. Each subcommand is one file
// under cli/; this file only puts them together and maps what they throw to the exit statuses,
// one per class (README.md): 0 done, 1 the run failed, 2 bad input (nothing ran or was written),
// 64 usage error (the command line itself).
#include "cli/commands.hpp"
#include "frontend/launch/launcher.hpp"
#include "json_reader.hpp"

#include <CLI/CLI.hpp>

#include <csignal>
#include <cstdio>
#include <ctime>
#include <string>

namespace {

// The invocation as typed, time-stamped, for outputs that record the command that made them.
std::string command_text(int argc, char** argv) {
  std::string out = "gisim";
  for (int i = 1; i < argc; ++i) out += std::string(" ") + argv[i];
  char stamp[32];
  const std::time_t now = std::time(nullptr);
  std::strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  return out + " (" + stamp + ")";
}

}  // namespace

int main(int argc, char** argv) {
  namespace cli = gisim::cli;
  // A reader of gisim's output that goes away (a pipe closed, a parent tool ended) must not kill a
  // run half-way, leaving its lock and work folder: the results are files; only the lines are lost.
  std::signal(SIGPIPE, SIG_IGN);
  CLI::App app{"gisim: discrete-event simulation of the distributed photon-mapping frame cycle"};
  app.require_subcommand(1);
  cli::add_version_flag(app);
  app.footer(
      "Exit status: 0 done, 1 the run failed, 2 bad input (file, key path and allowed range named), "
      "64 usage error.\nData (platforms/, scenarios/): GISIM_DATA_DIR, else ../share/gisim beside bin/gisim."
      "\nTools (compare_designs.py, slurm_shards.sh, plots; each has --help): ../share/gisim/tools beside "
      "bin/gisim, which they run (GISIM names another); tools/ in the source tree.");

  cli::Subcommands subcommands;
  cli::add_commands(app, subcommands);

  // CLI11 reports a mistyped subcommand as "A subcommand is required": name it, and the choices.
  if (argc > 1 && argv[1][0] != '-') {
    std::string names;
    bool known = false;
    for (const CLI::App* s : app.get_subcommands({})) {
      known = known || s->get_name() == argv[1];
      names += (names.empty() ? "" : ", ") + s->get_name();
    }
    if (!known) {
      std::fprintf(stderr, "gisim: unknown command \"%s\"; the commands: %s (gisim --help)\n", argv[1], names.c_str());
      return cli::kExitUsage;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int status = app.exit(e);  // prints --help, --version or the usage error
    return status == 0 ? cli::kExitDone : cli::kExitUsage;
  }
  try {
    for (const auto& subcommand : subcommands)
      if (subcommand.parser->parsed()) return subcommand.action(command_text(argc, argv));
  } catch (const gisim::LaunchInterrupted& e) {
    std::fprintf(stderr, "\ngisim: %s\n", e.what());
    return 128 + e.signal_number;
  } catch (const cli::UsageError& e) {
    std::fprintf(stderr, "gisim: usage error: %s\n", e.what());
    return cli::kExitUsage;
  } catch (const gisim::InputError& e) {
    std::fprintf(stderr, "gisim: error: %s\n", e.what());
    return cli::kExitBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gisim: failed: %s\n", e.what());
    return cli::kExitRunFailed;
  }
  return cli::kExitDone;
}
