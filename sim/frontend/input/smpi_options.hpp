#pragma once
// smpirun configuration (`--cfg=KEY:VALUE`): what a user may set (scenario key "smpi",
// `gisim run --smpi-cfg KEY:VALUE`), checked against what SimGrid 3.32 accepts before anything
// runs, and the collective algorithms gisim chooses for scale on what-if cluster platforms.
#include "frontend/input/platform_model.hpp"

#include <string>
#include <vector>

namespace gisim {

struct SmpiOption {
  std::string key, value;
};
using SmpiOptions = std::vector<SmpiOption>;

// Throws InputError naming `where` (a file and key path, or a command-line option), the key and
// what is allowed, when SimGrid 3.32 would refuse the option or gisim must set it itself.
void check_smpi_option(const SmpiOption& option, const std::string& where);
// "KEY:VALUE" as smpirun's --cfg takes it; checked.
SmpiOption parse_smpi_cfg(const std::string& key_colon_value, const std::string& where);

// The options gisim adds for a platform before the user's: on homogeneous what-if clusters (a
// `nodes` block), collectives that scale (measured: tools/bench_scale.sh); the paper's platforms
// keep SimGrid's defaults, with which vm_alpha_calibrated.json was fitted.
SmpiOptions scale_smpi_defaults(const PlatformModel& platform);

// `base` with each of `overrides` replacing the option of the same key, or appended.
SmpiOptions merge_smpi_options(SmpiOptions base, const SmpiOptions& overrides);

// SimGrid's Paje trace: its file name in the results folder when `options` turn tracing on, else "".
std::string paje_trace_file(const SmpiOptions& options);
// `options` with the trace's file name set where tracing is on, so SimGrid writes it where gisim
// looks for it (the run's work folder, from which it is moved into the results folder).
SmpiOptions with_paje_trace_file(const SmpiOptions& options);

// One line per settable key with its allowed values, for error messages and docs.
std::string settable_smpi_keys();

}  // namespace gisim
