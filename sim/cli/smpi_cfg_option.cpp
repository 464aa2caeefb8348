#include "cli/commands.hpp"

#include "json_reader.hpp"

namespace gisim::cli {

SmpiOptions smpi_cfg_options(const std::vector<std::string>& texts, const std::string& backend) {
  SmpiOptions out;
  for (const auto& t : texts) out.push_back(parse_smpi_cfg(t, "--smpi-cfg"));
  if (!out.empty() && backend != "smpi")
    throw InputError("--smpi-cfg: smpirun options apply to --backend smpi only, not " + backend);
  return out;
}

}  // namespace gisim::cli
