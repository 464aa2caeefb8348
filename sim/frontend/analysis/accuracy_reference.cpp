#include "frontend/analysis/accuracy_reference.hpp"

#include "common/photon_map_file.hpp"
#include "common/whole_scene_map.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>

namespace gisim {

namespace {

// The estimate (first channel) at every point of the spec from `map` of `emitted` photons.
std::vector<double> estimates(const AccuracySpec& spec, const DensityRule& rule, const Scene& scene,
                              const PhotonMap& map, double emitted, double* mean_radius = nullptr) {
  std::vector<double> out;
  std::vector<Neighbour> scratch;
  WorkCounters counters;
  double radius = 0;
  for (const QueryPoint& p : spec.points) {
    const IrradianceEstimate e = estimate_at(map, scene, rule, emitted, p, scratch, counters);
    out.push_back(e.irradiance.x);
    radius += e.radius;
  }
  if (mean_radius && !spec.points.empty()) *mean_radius = radius / double(spec.points.size());
  return out;
}

// The reference's estimates beside its map, with the points and the rule they were taken at: a
// run into the same folder with the same points and rule reads them instead of the map.
std::string values_file(const std::string& map_file) {
  return std::filesystem::path(map_file).replace_extension(".values.csv").string();
}

// FNV-1a over what the reference map's photons depend on: the scene's geometry, materials and lights.
class Fingerprint {
 public:
  template <class T>
  void add(const T& value) {
    const auto* bytes = reinterpret_cast<const unsigned char*>(&value);
    for (std::size_t i = 0; i < sizeof(T); ++i) hash_ = (hash_ ^ bytes[i]) * 0x100000001b3ull;
  }
  void add(const Vec3& v) {
    add(v.x);
    add(v.y);
    add(v.z);
  }
  std::uint64_t value() const { return hash_; }

 private:
  std::uint64_t hash_ = 0xcbf29ce484222325ull;
};

std::uint64_t scene_fingerprint(const Scene& scene) {
  Fingerprint f;
  for (const Material& m : scene.materials) {
    f.add(m.kind);
    f.add(m.albedo);
    f.add(m.ior);
  }
  for (const Triangle& t : scene.triangles) {
    f.add(t.v0);
    f.add(t.v1);
    f.add(t.v2);
    f.add(t.material);
  }
  for (const Sphere& sp : scene.spheres) {
    f.add(sp.center);
    f.add(sp.radius);
    f.add(sp.material);
  }
  for (const Light& l : scene.lights) {
    f.add(l.kind);
    f.add(l.power);
    f.add(l.position);
    f.add(l.direction);
    f.add(l.cos_cutoff);
    f.add(l.edge_u);
    f.add(l.edge_v);
    f.add(l.triangle_emitter);
  }
  return f.value();
}

// The first line names what the map was traced from, the second how the estimates were taken.
std::string map_header(const Scene& scene, int bounce_limit) {
  char text[96];
  std::snprintf(text, sizeof text, "# reference map of scene %016llx at bounce limit %d",
                static_cast<unsigned long long>(scene_fingerprint(scene)), bounce_limit);
  return text;
}

std::string estimates_header(const DensityRule& rule) {
  char text[96];
  std::snprintf(text, sizeof text, "# estimates with k %u, boundary correction %d", rule.k,
                rule.boundary_correction ? 1 : 0);
  return text;
}

std::string first_line(const std::string& file) {
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  return line;
}

std::string point_text(const QueryPoint& p) {
  char text[256];
  std::snprintf(text, sizeof text, "%.9g,%.9g,%.9g,%.9g,%.9g,%.9g", p.position.x, p.position.y, p.position.z,
                p.normal.x, p.normal.y, p.normal.z);
  return text;
}

void write_values(const std::string& file, const std::string& header, const DensityRule& rule,
                  const std::vector<QueryPoint>& points, const std::vector<double>& values) {
  const std::string partial = file + ".partial";
  {
    std::ofstream out(partial);
    out << header << "\n" << estimates_header(rule) << "\nx,y,z,nx,ny,nz,value\n";
    char text[40];
    for (std::size_t i = 0; i < points.size(); ++i) {
      std::snprintf(text, sizeof text, "%.17g", values[i]);
      out << point_text(points[i]) << "," << text << "\n";
    }
    if (!out) return;  // only a cache: the next run takes the estimates from the map again
  }
  std::filesystem::rename(partial, file);
}

std::optional<std::vector<double>> read_values(const std::string& file, const std::string& header,
                                               const DensityRule& rule, const std::vector<QueryPoint>& points) {
  std::ifstream in(file);
  std::string line;
  if (!std::getline(in, line) || line != header || !std::getline(in, line) || line != estimates_header(rule) ||
      !std::getline(in, line))
    return std::nullopt;
  std::vector<double> values;
  for (const QueryPoint& p : points) {
    const std::string point = point_text(p) + ",";
    if (!std::getline(in, line) || line.compare(0, point.size(), point) != 0) return std::nullopt;
    char* end = nullptr;
    const double v = std::strtod(line.c_str() + point.size(), &end);
    if (end == line.c_str() + point.size() || *end != '\0') return std::nullopt;
    values.push_back(v);
  }
  if (std::getline(in, line)) return std::nullopt;  // more points than asked for: another spec's
  return values;
}

// The map at `to` as it is at `from`: a hard link where the file system allows one.
void keep_copy(const std::string& from, const std::string& to) {
  std::error_code failed;
  std::filesystem::remove(to, failed);
  std::filesystem::create_hard_link(from, to, failed);
  if (failed) std::filesystem::copy_file(from, to, std::filesystem::copy_options::overwrite_existing);
}

}  // namespace

std::uint32_t reference_map_seed(std::uint32_t run_seed) { return run_seed ^ 0x9e3779b9u; }
std::uint32_t spread_seed(std::uint32_t run_seed, int map) { return run_seed + 0x632be5abu * std::uint32_t(map); }

std::string reference_map_file(const AccuracySpec& spec, std::uint32_t run_seed) {
  return "reference/map_" + std::to_string(spec.reference_photons) + "_seed" +
         std::to_string(reference_map_seed(run_seed)) + ".hits";
}

std::vector<double> reference_map_values(const AccuracySpec& spec, const Scene& scene, int bounce_limit,
                                         std::uint32_t run_seed, const std::string& cached, const std::string& keep) {
  const DensityRule rule = reference_rule(spec);
  const std::string header = map_header(scene, bounce_limit);
  std::filesystem::create_directories(std::filesystem::path(keep).parent_path());
  const bool kept_map = std::filesystem::is_regular_file(cached) && std::filesystem::file_size(cached) > 0;
  if (kept_map)
    if (auto values = read_values(values_file(cached), header, rule, spec.points)) {
      keep_copy(cached, keep);
      keep_copy(values_file(cached), values_file(keep));
      return *values;
    }
  // A map kept with its estimates says what it was traced from: another scene's is traced again.
  const bool same_scene = !std::filesystem::exists(values_file(cached)) || first_line(values_file(cached)) == header;
  std::vector<Hit> hits;
  bool read = false;
  if (kept_map && same_scene) {
    try {
      const PhotonMapFile f = read_photon_map_file(cached);
      if (f.emitted == std::uint64_t(spec.reference_photons)) {
        hits = f.hits;
        read = true;
      }
    } catch (const std::runtime_error&) {
      // a truncated or foreign file: traced again below
    }
  }
  if (!read)
    hits = trace_whole_scene_map(scene, std::uint32_t(spec.reference_photons), reference_map_seed(run_seed), 0,
                                 bounce_limit);
  write_photon_map(hits, keep, std::uint64_t(spec.reference_photons));
  std::vector<double> values = estimates(spec, rule, scene, PhotonMap(std::move(hits)), double(spec.reference_photons));
  write_values(values_file(keep), header, rule, spec.points, values);
  return values;
}

DensityRule reference_rule(const AccuracySpec& spec) {
  DensityRule r;
  r.kind = DensityRuleKind::FixedK;
  r.k = std::max(kMinDensityNeighbours, std::uint32_t(std::lround(std::sqrt(double(spec.reference_photons)))));
  r.boundary_correction = spec.rule.boundary_correction;
  return r;
}

CellAccuracy measure_seed_spread(const AccuracySpec& spec, const Scene& scene, int bounce_limit, std::uint32_t run_seed,
                                 std::int64_t photons, const PhotonMap& run_map) {
  CellAccuracy a;
  a.reference = spec.reference_name;
  a.density_rule = density_rule_label(spec.rule);
  a.k = neighbours_for(spec.rule, double(photons));
  a.bias_known = false;
  a.bias = std::nan("");  // no reference to be biased against: printed as nan, left empty in cells.csv
  std::vector<std::vector<double>> maps{estimates(spec, spec.rule, scene, run_map, double(photons), &a.mean_radius)};
  for (int m = 1; m < spec.seeds; ++m)
    maps.push_back(estimates(
        spec, spec.rule, scene,
        PhotonMap(trace_whole_scene_map(scene, std::uint32_t(photons), spread_seed(run_seed, m), 0, bounce_limit)),
        double(photons)));
  double sum = 0;
  for (std::size_t p = 0; p < spec.points.size(); ++p) {
    double mean = 0, var = 0;
    for (const auto& m : maps) mean += m[p];
    mean /= double(maps.size());
    if (!(mean > 0)) continue;  // no light reaches the point in any map
    for (const auto& m : maps) var += (m[p] - mean) * (m[p] - mean);
    var /= double(maps.size() - 1);
    sum += var / (mean * mean);
    ++a.points;
  }
  if (a.points > 0) a.rms_rel_error = std::sqrt(sum / double(a.points));
  return a;
}

}  // namespace gisim
