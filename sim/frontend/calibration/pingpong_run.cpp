#include "frontend/calibration/pingpong_run.hpp"

#include "json_reader.hpp"

#include <filesystem>
#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace gisim {

namespace {

std::string sizes_argument(const std::vector<std::int64_t>& sizes) {
  std::string out;
  for (auto s : sizes) out += (out.empty() ? "" : ",") + std::to_string(s);
  return out;
}

std::string pingpong_arguments(const std::string& out_json, const PingPongSettings& s, const TokenBucket& bucket = {}) {
  std::string args = shell_quote(out_json) + " " + sizes_argument(s.sizes) + " " + std::to_string(s.repeats) + " " +
                     std::to_string(s.window);
  if (!bucket.empty()) {
    std::ostringstream figures;
    figures << std::setprecision(17) << " " << bucket.rate_Bps << " " << bucket.burst_bytes << " " << bucket.line_Bps;
    args += figures.str();
  }
  return args;
}

std::string existing_program(Backend backend) {
  const std::string program = pingpong_program_path(backend);
  if (!std::filesystem::exists(program))
    throw std::runtime_error(program + ": ping-pong program not built (run tools/build.sh)");
  return program;
}

}  // namespace

std::string pingpong_program_path(Backend backend) {
  return backend == Backend::Smpi ? program_path("GISIM_PINGPONG_SMPI", "gisim_pingpong_smpi.so")
                                  : program_path("GISIM_PINGPONG_MPICH", "gisim_pingpong_mpich");
}

PingPongMeasurement measure_pingpong(const MpichLaunch& mpich, const PingPongSettings& settings,
                                     const std::string& out_json) {
  std::filesystem::remove(out_json);
  run_command_line(mpiexec_command(mpich, 2) + " " + shell_quote(existing_program(Backend::Mpich)) + " " +
                   pingpong_arguments(out_json, settings));
  if (!std::filesystem::exists(out_json))
    throw std::runtime_error("the ping-pong wrote no measurement to " + out_json + " (its messages are above)");
  return load_pingpong_measurement(out_json);
}

std::vector<double> simulate_pingpong(const PlatformModel& platform, const PingPongSettings& settings,
                                      const std::string& directory) {
  std::filesystem::create_directories(directory);
  const GeneratedPlatform g = generate_simgrid_platform(platform, 1, directory);
  const std::string out_json = directory + "/pingpong_simulated.json";
  std::filesystem::remove(out_json);
  PingPongSettings pingpong_only = settings;  // the simulated check is of the ping-pong fit
  pingpong_only.window = 0;
  run_command_line(smpi_command(g.xml_path, g.hostfile_path, 2, platform_smpi_options(g),
                                existing_program(Backend::Smpi),
                                pingpong_arguments(out_json, pingpong_only, platform.token_bucket)));
  if (!std::filesystem::exists(out_json))
    throw std::runtime_error("the simulated ping-pong wrote nothing to " + out_json + " (its messages are above)");
  const PingPongMeasurement m = load_pingpong_measurement(out_json);
  std::vector<double> out;
  const double overheads = platform.value("master_message_overhead") + platform.value("slave_message_overhead");
  for (const auto& s : m.sizes) out.push_back(s.one_way_s + overheads);
  return out;
}

}  // namespace gisim
