#pragma once
// What a scenario asks of a physical run's photon maps: the "accuracy" and "outputs" keys
// (documented in scenarios/README.md), read and checked before anything runs.
//
//   "accuracy": {
//     "reference": "point_light_plane" | "area_light" | "sphere_furnace" | "mirror_ceiling" | "glass_slab" | "none"
//                  | {"photons": N} | {"seeds": S},
//     "points": {"corner": [x,y,z], "edge_u": [x,y,z], "edge_v": [x,y,z], "count": [nu, nv], "normal": [x,y,z]}
//             | {"on_sphere": n}       (n points on the scene's first sphere, normals inwards),
//     "density": {"rule": "fixed_k" | "growing_k" | "fixed_radius" | "shrinking_radius", "k": 50,
//                 "reference_photons": 1000, "exponent": 1, "radius": r, "alpha": 0.667,
//                 "boundary_correction": false}
//   }
//   "outputs": {"photon_maps": false, "irradiance_points": "points.csv", "render": false,
//               "render_view": "radiance" | "irradiance"}
#include "density_rule.hpp"
#include "json_reader.hpp"
#include "scene.hpp"

#include <optional>
#include <string>
#include <vector>

namespace gisim {

// A closed form, a reference map of many more photons, or the spread across seeds
// (accuracy_reference.hpp); None: the k-NN radius only.
enum class ReferenceKind { None, PointLightPlane, AreaLight, SphereFurnace, MirrorCeiling, GlassSlab, Map, Seeds };

struct QueryPoint {
  Vec3 position;
  Vec3 normal;  // unit; the estimate counts photons arriving on this side
};

// accuracy.reference {"photons": N}: N in [kMinReferencePhotons, 2^31].
constexpr std::int64_t kMinReferencePhotons = 1000;

struct AccuracySpec {
  ReferenceKind reference = ReferenceKind::None;
  std::string reference_name = "none";
  std::int64_t reference_photons = 0;  // Map: photons of the reference map
  int seeds = 0;                       // Seeds: maps whose spread is measured
  std::vector<QueryPoint> points;
  DensityRule rule;
};

struct OutputSpec {
  bool photon_maps = false;
  std::string irradiance_points_file;  // empty: no irradiance table
  std::vector<QueryPoint> irradiance_points;
  bool render = false;
  bool render_irradiance = false;  // "render_view": "irradiance" (E/π, albedo ignored) or "radiance"
  bool any() const { return photon_maps || !irradiance_points_file.empty() || render; }
};

// Reads "density" objects (also used by gisim query's options); fails naming the key path.
DensityRule read_density_rule(const JsonObjectReader& density);
// Checks the scene fits the reference (the light kinds and shapes its closed form assumes).
std::optional<AccuracySpec> read_accuracy_spec(const JsonObjectReader& root, const Scene& scene);
OutputSpec read_output_spec(const JsonObjectReader& root, const std::string& scenario_file);

// Points file: CSV with the header x,y,z,nx,ny,nz; InputError naming the file and line otherwise.
std::vector<QueryPoint> read_query_points(const std::string& path);

}  // namespace gisim
