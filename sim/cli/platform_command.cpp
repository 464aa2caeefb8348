// gisim platform: the SimGrid platform, hostfile and smpirun options gisim would use for N slaves, so
// another SMPI program (tests/bench/fanout_skeleton) can run on exactly the same.
#include "cli/commands.hpp"

#include "frontend/input/platform_model.hpp"
#include "frontend/input/result_folder.hpp"
#include "frontend/launch/launcher.hpp"
#include "json_reader.hpp"

#include <cstdio>
#include <fstream>
#include <memory>

namespace gisim::cli {
namespace {

struct PlatformRequest {
  std::string platform_file, directory;
  int slaves = 1;
  std::vector<std::string> smpi_cfg;
};

int platform_command(const PlatformRequest& q) {
  const PlatformModel model = load_platform_model(q.platform_file);
  if (q.slaves > model.max_slaves())
    throw InputError("--slaves: " + q.platform_file + " holds at most " + std::to_string(model.max_slaves()) +
                     " slaves; allowed [1, " + std::to_string(model.max_slaves()) + "]");
  const std::string directory = check_result_folder(q.directory, {q.platform_file}, "--out");
  make_gisim_folder(directory);
  const auto g = generate_simgrid_platform(model, q.slaves, directory);
  std::ofstream out(directory + "/smpirun_cfg.txt");
  for (const auto& o : smpirun_options(g, model, smpi_cfg_options(q.smpi_cfg, "smpi")))
    out << "--cfg=" << o.key << ":" << o.value << "\n";
  if (!out) throw InputError(directory + "/smpirun_cfg.txt: cannot write");
  std::printf("%s\n%s\n%s/smpirun_cfg.txt\n", g.xml_path.c_str(), g.hostfile_path.c_str(), directory.c_str());
  return kExitDone;
}

}  // namespace

void add_platform_command(CLI::App& app, Subcommands& out) {
  auto q = std::make_shared<PlatformRequest>();
  auto* platform = app.add_subcommand(
      "platform", "Write the SimGrid platform, hostfile and smpirun options gisim would use for N slaves");
  platform->add_option("PLATFORM", q->platform_file, "platform model JSON (platforms/)")->required();
  platform->add_option("--slaves", q->slaves, "slave count")->required()->check(CLI::Range(1, 1 << 20));
  platform->add_option("--out", q->directory, "folder to write platform.xml, hostfile and smpirun_cfg.txt into")
      ->required();
  platform->add_option("--smpi-cfg", q->smpi_cfg, "an smpirun option KEY:VALUE (repeatable)");
  out.push_back({platform, [q](const std::string&) { return platform_command(*q); }});
}

}  // namespace gisim::cli
