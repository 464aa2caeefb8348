// gisim query and gisim render: a photon map read back by hand (irradiance at points, or a PNG).
#include "cli/commands.hpp"

#include "common/photon_map_file.hpp"
#include "common/slave_memory.hpp"
#include "common/whole_scene_map.hpp"
#include "frontend/analysis/map_products.hpp"
#include "frontend/input/install_paths.hpp"
#include "frontend/input/memory_estimate.hpp"
#include "frontend/input/output_guard.hpp"
#include "frontend/input/scenario.hpp"
#include "json_reader.hpp"
#include "scene_loader.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

namespace gisim::cli {
namespace {

struct QueryRequest {
  std::string map_path, points_path, scene_path;
  std::uint32_t k = 50;
  double radius = 0;
  bool radius_given = false;
  std::uint64_t photons = 0;
};

struct RenderRequest {
  std::string input, scene_path, png;
  std::int64_t photons = 0;
  std::uint32_t k = 50;
  bool irradiance_view = false;
  int width = 0, height = 0;  // 0: the scene camera's
};

// A map file that cannot be read is the user's input, not a failed run; `key` names the argument.
PhotonMapFile read_map_input(const std::string& path, const std::string& key) {
  require_regular_file(path, key);
  // The file's bytes and its hits are held at once: refuse, with the figure, what cannot fit.
  const double need = double(std::filesystem::file_size(path)) * (1.0 + double(sizeof(Hit)) / double(kFloatHitBytes));
  if (const double ram = physical_memory_bytes(); ram > 0 && need > ram)
    throw InputError(path + ": reading this photon map takes at least " + mib_text(need) +
                     ", more than this machine's memory of " + mib_text(ram));
  try {
    return read_photon_map_file(path);
  } catch (const std::runtime_error& e) {
    throw InputError(e.what());
  }
}

int query_command(const QueryRequest& q) {
  DensityRule rule;
  if (q.radius_given && !(std::isfinite(q.radius) && q.radius > 0 && q.radius <= 1e30))
    throw InputError("--radius: " + std::to_string(q.radius) +
                     "; allowed: a finite gather radius > 0 in scene units (or --k for the k nearest photons)");
  if (q.radius_given) {
    rule.kind = DensityRuleKind::FixedRadius;
    rule.radius = float(q.radius);
  } else {
    rule.k = q.k;
  }
  if (const std::string problem = density_rule_problem(rule); !problem.empty())
    throw InputError((q.radius_given ? "--radius: " : "--k: ") + problem);
  require_regular_file(q.points_path, "--points");
  const auto points = read_query_points(q.points_path);
  const PhotonMapFile file = read_map_input(q.map_path, "MAP");
  std::optional<Scene> scene;
  if (!q.scene_path.empty()) {
    scene = load_scene(q.scene_path);
    rule.boundary_correction = true;
  }
  const PhotonMap map(file.hits);
  std::size_t unbounded = 0;
  std::cout << irradiance_table_csv(map, scene ? &*scene : nullptr, rule, double(q.photons ? q.photons : file.emitted),
                                    points, &unbounded);
  if (unbounded > 0)
    std::fprintf(stderr,
                 "%s: warning: at %zu of %zu points every photon gathered lies on the point itself (radius 0): the "
                 "power falls on a point, so the irradiance there is unbounded (inf); --radius R gives its mean over "
                 "a disc of radius R\n",
                 q.map_path.c_str(), unbounded, points.size());
  std::fprintf(stderr, "%s: %zu hits, %zu points, %s; irradiance in W per scene unit squared\n", q.map_path.c_str(),
               map.size(), points.size(), density_rule_label(rule).c_str());
  return kExitDone;
}

int render_command(const RenderRequest& q) {
  if (q.k < kMinDensityNeighbours)
    throw InputError("--k: " + std::to_string(q.k) + " neighbours; the k-NN estimate needs k >= 3");
  const bool is_map = q.input.size() > 5 && q.input.substr(q.input.size() - 5) == ".hits";
  std::vector<Hit> hits;
  Scene scene;
  const std::string hdr = hdr_path_beside(q.png);
  if (hdr == q.png) throw InputError("--out " + q.png + ": name a .png file (the HDR image goes beside it as .pfm)");
  std::vector<NamedPath> png = file_output(q.png, "--out");
  const std::vector<NamedPath> pfm = file_output(hdr, "the HDR image beside --out");
  png.insert(png.end(), pfm.begin(), pfm.end());
  check_outputs_apart_from_inputs(png, {{q.input, "INPUT"}, {q.scene_path, "--scene"}});
  if (is_map) {
    if (q.scene_path.empty()) throw InputError(q.input + ": a photon map needs --scene SCENE.json to render from");
    scene = load_scene(q.scene_path);
    hits = read_map_input(q.input, "INPUT").hits;
  } else {
    const Scenario s = load_scenario(scenario_argument(q.input));
    check_outputs_apart_from_inputs(png, named_inputs(s.input_files, "input of " + q.input));
    if (s.cycle.traffic != "physical")
      throw InputError(q.input + ": cycle.traffic is \"" + s.cycle.traffic +
                       "\": no scene to render; use a physical scenario");
    scene = load_scene(s.physical.scene_file);
    const std::int64_t n = q.photons > 0 ? q.photons : s.photons.back();
    if (const std::string problem = whole_scene_map_memory_problem(scene, std::uint64_t(n), s.physical.seed,
                                                                   s.cycle.bounce_limit, kRenderMapBytesPerHit);
        !problem.empty())
      throw InputError((q.photons > 0 ? "--photons: " : q.input + ": sweep.photons: ") + problem +
                       "; allowed: fewer photons (--photons N)");
    hits = trace_whole_scene_map(scene, std::uint32_t(n), s.physical.seed, 0, s.cycle.bounce_limit);
  }
  if (q.width > 0) scene.camera.width = q.width;
  if (q.height > 0) scene.camera.height = q.height;
  const PhotonMap map(std::move(hits));
  // A failed render leaves no image that looks finished: both are written aside, then renamed.
  const std::string partial = q.png + ".partial", hdr_partial = hdr + ".partial";
  render_map_png(scene, map, q.k, q.irradiance_view, partial, hdr_partial);
  for (const auto& [from, to] : {std::pair{partial, q.png}, std::pair{hdr_partial, hdr}}) {
    std::error_code renamed;
    std::filesystem::rename(from, to, renamed);
    if (renamed) throw std::runtime_error(to + ": cannot rename " + from + " into place: " + renamed.message());
  }
  std::printf(
      "%s: %dx%d pixels from the camera of %s, %zu hits, k = %u%s\n%s: the same image as linear HDR (PFM, "
      "W/(m^2 sr) per channel%s)\n",
      q.png.c_str(), scene.camera.width, scene.camera.height, scene.source.c_str(), map.size(), q.k,
      q.irradiance_view ? "; colour bar: irradiance E in W per scene unit squared" : "", hdr.c_str(),
      q.irradiance_view ? ", E/pi" : "");
  return kExitDone;
}

}  // namespace

void add_map_commands(CLI::App& app, Subcommands& out) {
  auto q = std::make_shared<QueryRequest>();
  auto* query =
      app.add_subcommand("query", "Print the irradiance a photon map (.hits) estimates at given points (CSV)");
  query->add_option("MAP", q->map_path, "photon map file written by a run (photon_maps/cellN.hits)")->required();
  query->add_option("--points", q->points_path, "CSV with the header x,y,z,nx,ny,nz, one point per line")->required();
  auto* qk = query->add_option("--k", q->k, "k nearest photons per estimate (>= 3)")->capture_default_str();
  query->add_option("--radius", q->radius, "fixed gather radius (scene units, > 0) instead of k nearest")
      ->excludes(qk)
      ->each([q](const std::string&) { q->radius_given = true; });
  query->add_option("--scene", q->scene_path, "scene JSON: clip each gather disc to its surface (boundary correction)");
  query->add_option("--photons", q->photons, "photons emitted (default: the map's header)");
  out.push_back({query, [q](const std::string&) { return query_command(*q); }});

  auto r = std::make_shared<RenderRequest>();
  auto* render =
      app.add_subcommand("render", "Write a PNG of a photon map (or of a scenario's scene) from the scene's camera");
  render->add_option("INPUT", r->input, "physical scenario JSON (traces its map here) or a .hits photon map")
      ->required();
  render->add_option("--scene", r->scene_path, "scene JSON (needed with a .hits map)");
  render->add_option("--photons", r->photons, "scenario: photons to trace (default: the sweep's largest)")
      ->check(CLI::Range(std::int64_t(1), std::int64_t(1) << 31));
  render->add_option("--k", r->k, "k nearest photons per pixel (>= 3)")->capture_default_str();
  render->add_option("--out", r->png, "PNG file to write; the linear HDR image goes beside it (.pfm)")->required();
  render->add_option("--width", r->width, "image width in pixels (default: the scene camera's)")
      ->check(CLI::Range(1, 8192));
  render->add_option("--height", r->height, "image height in pixels (default: the scene camera's)")
      ->check(CLI::Range(1, 8192));
  render->add_flag("--irradiance", r->irradiance_view,
                   "show E/pi as if every diffuse albedo were 1 (black surfaces too)");
  out.push_back({render, [r](const std::string&) { return render_command(*r); }});
}

}  // namespace gisim::cli
