#pragma once
// gisim's subcommands, one file each. Every add_*_command registers its options on the front end's
// CLI::App and returns what to run once the command line is parsed; main (gisim_main.cpp) maps the
// exceptions a command throws to the exit statuses below, the same for every subcommand.
#include "common/run_plan.hpp"
#include "frontend/input/smpi_options.hpp"

#include <CLI/CLI.hpp>

#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace gisim::cli {

// One status per class (README.md).
constexpr int kExitDone = 0;
constexpr int kExitRunFailed = 1;
constexpr int kExitBadInput = 2;  // nothing ran or was written; the file, key path and range are named
constexpr int kExitUsage = 64;    // the command line itself (sysexits.h EX_USAGE)

// A command line that parsed but asks for what cannot be (an option's value out of its range once
// the scenario is known): exit 64, as CLI11's own usage errors.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// What a subcommand runs; `command_line` is the invocation as typed, with a UTC time stamp, for
// outputs that record how they were made.
using Action = std::function<int(const std::string& command_line)>;

struct Subcommand {
  CLI::App* parser = nullptr;
  Action action;
};

using Subcommands = std::vector<Subcommand>;

// --version: the version, the commit (at configure time; "unknown" outside a git clone), the build
// type and the SimGrid, MPICH and CUDA versions built with (CUDA "not built" without nvcc).
void add_version_flag(CLI::App& app);
std::string version_text();
std::string version_number();  // "0.1"

// Every subcommand, in the order --help lists them.
void add_commands(CLI::App& app, Subcommands& out);

void add_run_commands(CLI::App& app, Subcommands& out);  // run, validate
void add_merge_command(CLI::App& app, Subcommands& out);
void add_calibrate_command(CLI::App& app, Subcommands& out);
void add_calibrate_network_command(CLI::App& app, Subcommands& out);
void add_calibrate_device_command(CLI::App& app, Subcommands& out);
void add_map_commands(CLI::App& app, Subcommands& out);  // query, render
void add_docs_command(CLI::App& app, Subcommands& out);
void add_kernels_info_command(CLI::App& app, Subcommands& out);
void add_platform_command(CLI::App& app, Subcommands& out);
void add_advise_command(CLI::App& app, Subcommands& out);
void add_reference_commands(CLI::App& app, Subcommands& out);  // man-page, completion (hidden)

// The command line's --smpi-cfg options, checked; only the SMPI backend has smpirun options.
SmpiOptions smpi_cfg_options(const std::vector<std::string>& texts, const std::string& backend);

// run --trace [CELL[:FRAMES]] (`values`: what followed it, none for the default: the first cell, all
// its frames) against the scenario's `cells`, `frames` per cell and traffic; UsageError naming
// --trace and the ranges otherwise.
TracePlan trace_option(const std::vector<std::string>& values, std::size_t cells, int frames,
                       const std::string& traffic);

}  // namespace gisim::cli

namespace gisim::cli {

// Writes `text` to `path` through `path.partial`, renamed into place only once it is complete, so a
// failed write never leaves a file that looks finished; creates the parent folder. InputError on failure.
void write_text_atomically(const std::string& path, const std::string& text);

}  // namespace gisim::cli
