#include "frontend/advise/advise_request.hpp"

#include "frontend/advise/simulated_evaluator.hpp"
#include "frontend/input/install_paths.hpp"
#include "frontend/input/result_folder.hpp"
#include "json_reader.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>

namespace gisim {

namespace {

constexpr std::int64_t kMinAdvisedPhotons = 100;
constexpr std::int64_t kMaxAdvisedPhotons = 100000000;
constexpr int kMaxAdvisedSlaves = 16384;

std::string number_text(double x) {
  char text[40];
  std::snprintf(text, sizeof text, "%g", x);
  return text;
}

constexpr const char* kPhotonsForms =
    "MIN:MAX (every count at two significant digits between) or N1,N2,... "
    "(those counts, ascending), e.g. 1000:100000 or 1000,2000,5000";

std::int64_t photon_count(const std::string& text, const std::string& whole) {
  std::size_t used = 0;
  long long n = 0;
  try {
    n = std::stoll(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || text.empty()) throw InputError("--photons: \"" + whole + "\" is not " + kPhotonsForms);
  return n;
}

std::vector<std::int64_t> photon_list(const std::string& text) {
  std::vector<std::int64_t> counts;
  std::size_t from = 0;
  while (true) {
    const auto comma = text.find(',', from);
    counts.push_back(photon_count(text.substr(from, comma - from), text));
    if (comma == std::string::npos) break;
    from = comma + 1;
  }
  for (std::size_t i = 1; i < counts.size(); ++i)
    if (counts[i] <= counts[i - 1])
      throw InputError("--photons: " + text + ": the counts must be distinct and ascending (" +
                       std::to_string(counts[i - 1]) + " before " + std::to_string(counts[i]) + ")");
  return counts;
}

std::string design_names() {
  std::string out;
  for (const DesignFacts* f : advisable_designs()) out += (out.empty() ? "" : ", ") + f->design;
  return out;
}

}  // namespace

std::vector<std::int64_t> parse_photon_space(const std::string& text) {
  const auto colon = text.find(':');
  const bool listed = colon == std::string::npos;
  if (listed && text.find(',') == std::string::npos)
    throw InputError("--photons: \"" + text + "\" is not " + kPhotonsForms);
  std::vector<std::int64_t> counts;
  if (listed) counts = photon_list(text);
  else counts = {photon_count(text.substr(0, colon), text), photon_count(text.substr(colon + 1), text)};
  const std::int64_t min = counts.front(), max = counts.back();
  const std::string range = "; allowed: " + std::to_string(kMinAdvisedPhotons) +
                            " <= MIN, MAX <= " + std::to_string(kMaxAdvisedPhotons) + ", MAX at least twice MIN";
  if (min > max) throw InputError("--photons: " + text + " is an empty space (MIN above MAX)" + range);
  if (min < kMinAdvisedPhotons || max > kMaxAdvisedPhotons || max < 2 * min)
    throw InputError("--photons: " + text + " is outside the range" + range +
                     " (the accuracy model is fitted over the range)");
  return listed ? counts : photon_axis(min, max);
}

std::string platform_file(const std::string& name) {
  namespace fs = std::filesystem;
  if (fs::is_regular_file(name)) return fs::absolute(name).lexically_normal().string();
  std::string shipped;
  try {
    shipped = data_directory() + "/platforms/" + name + ".json";
  } catch (const InputError&) {
  }
  if (!shipped.empty() && fs::is_regular_file(shipped)) return fs::absolute(shipped).lexically_normal().string();
  std::string names;
  if (!shipped.empty())
    for (const auto& f : fs::directory_iterator(fs::path(shipped).parent_path()))
      if (f.path().extension() == ".json") names += (names.empty() ? "" : ", ") + f.path().stem().string();
  throw InputError("--platforms: \"" + name + "\" is neither a platform file nor a shipped platform; shipped: " +
                   (names.empty() ? "none found" : names));
}

AdviseRequest check_advise_options(const AdviseOptions& o) {
  AdviseRequest r;
  if (!(o.fps > 0) || !std::isfinite(o.fps) || o.fps > 1e6)
    throw InputError("--fps: " + number_text(o.fps) +
                     " is not a frame rate to meet; allowed: above 0, at most 1e6 frames per second (simulated clock)");
  if (!(o.max_error > 0) || !(o.max_error < 1))
    throw InputError("--max-error: " + number_text(o.max_error) +
                     " is not an RMS relative error to meet; allowed: above 0 and below 1 (0.1 = 10 %)");
  if (o.max_slaves < 1 || o.max_slaves > kMaxAdvisedSlaves)
    throw InputError("--max-slaves: " + std::to_string(o.max_slaves) + "; allowed: 1 to " +
                     std::to_string(kMaxAdvisedSlaves));
  if (o.memory_limit_MiB < 0 || !std::isfinite(o.memory_limit_MiB))
    throw InputError("--memory-limit: " + number_text(o.memory_limit_MiB) + "; allowed: above 0 MiB per rank");
  if (o.wall_budget_s < 0 || !std::isfinite(o.wall_budget_s))
    throw InputError("--wall-budget: " + number_text(o.wall_budget_s) + "; allowed: 0 (none) or more wall seconds");
  if (!(o.fit_tolerance > 0) || o.fit_tolerance > 1)
    throw InputError("--fit-tolerance: " + number_text(o.fit_tolerance) + "; allowed: above 0, at most 1");
  if (o.verify < 0 || o.verify > 10)
    throw InputError("--verify: " + std::to_string(o.verify) + "; allowed: 0 to 10 configurations");
  r.targets = {o.fps, o.max_error, objective_named(o.minimize)};
  r.space.photons = parse_photon_space(o.photons);
  r.space.photons_described = o.photons.find(':') == std::string::npos
                                  ? o.photons + " (the counts given)"
                                  : std::to_string(r.space.min_photons()) + " to " +
                                        std::to_string(r.space.max_photons()) + " (two significant digits)";
  const std::int64_t max = r.space.max_photons();
  r.reference_photons = o.reference_photons > 0 ? o.reference_photons : 20 * max;
  if (r.reference_photons < 2 * max || r.reference_photons > (std::int64_t(1) << 31))
    throw InputError("--reference-photons: " + std::to_string(r.reference_photons) +
                     "; allowed: at least twice the most photons (" + std::to_string(2 * max) + "), at most 2^31");
  for (const std::string& d : o.designs) {
    if (!advisable_design(d))
      throw InputError("--designs: \"" + d +
                       "\" is no design that runs the physical cycle; allowed: " + design_names());
    r.space.designs.push_back(d);
  }
  if (r.space.designs.empty())
    for (const DesignFacts* f : advisable_designs()) r.space.designs.push_back(f->design);
  for (int s = 1; s <= o.max_slaves; s *= 2) r.space.slaves.push_back(s);
  r.space.wire_formats = {"float", "compact"};
  r.space.wall_budget_s = o.wall_budget_s;
  r.fit_tolerance = o.fit_tolerance;
  r.verify = o.verify;
  r.memory_limit_MiB = o.memory_limit_MiB;

  r.base = read_base_scenario(scenario_argument(o.scenario));
  r.inputs = {r.base.file, r.base.scene_file};
  if (o.platforms.empty()) {
    if (!r.base.doc.contains("platform") || !r.base.doc["platform"].is_string())
      throw InputError(r.base.file + ": platform: none, and no --platforms");
    r.space.platforms.push_back(r.base.doc["platform"].get<std::string>());
  }
  for (const std::string& p : o.platforms) r.space.platforms.push_back(platform_file(p));
  r.inputs.insert(r.inputs.end(), r.space.platforms.begin(), r.space.platforms.end());
  if (r.base.doc.contains("devices"))
    for (const auto& [role, file] : r.base.doc["devices"].items())
      if (file.is_string()) r.inputs.push_back(file.get<std::string>());
  r.output = check_result_folder(o.output.empty() ? "advise_" + r.base.name : o.output, r.inputs, "--output");
  return r;
}

}  // namespace gisim
