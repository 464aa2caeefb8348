#pragma once
// What a cell's estimates are measured against (accuracy.reference, scenarios/README.md):
//   a closed form       the scene's analytic irradiance at each point (accuracy.cpp);
//   {"photons": N}      the estimate at each point from one reference map of N photons traced over the
//                       whole scene with another seed, gathering k = sqrt(N) neighbours (a rule whose
//                       bias and noise both fall as N grows; a fixed k's noise would not), boundary-
//                       corrected as the cells' rule says: traced once per run for all its cells, kept
//                       as reference/map_N_seedS.hits in the run folder and read back from there by the
//                       next run into that folder;
//   {"seeds": S}        no reference: the spread of the estimate across S maps of the cell's own
//                       photon count (the run's and S - 1 traced with other seeds). rms_rel_error is
//                       then the RMS over points of the relative standard deviation, and bias is
//                       unknown (left empty).
#include "frontend/analysis/accuracy.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace gisim {

// The seed of the reference map and of the extra maps for the spread: others than the run's.
std::uint32_t reference_map_seed(std::uint32_t run_seed);
std::uint32_t spread_seed(std::uint32_t run_seed, int map);  // map in [1, S)

// The file a reference map of the spec's photons is kept in, under a run folder.
std::string reference_map_file(const AccuracySpec& spec, std::uint32_t run_seed);

// The density rule of the reference map's estimates.
DensityRule reference_rule(const AccuracySpec& spec);

// Estimates at spec.points from the reference map: read from `cached` when that file exists, else
// traced; written to `keep` either way, with the estimates beside it (map_N_seedS.values.csv), which
// a later call with the same points and rule reads instead of the map.
std::vector<double> reference_map_values(const AccuracySpec& spec, const Scene& scene, int bounce_limit,
                                         std::uint32_t run_seed, const std::string& cached, const std::string& keep);

// The spread across spec.seeds maps of `photons` photons, `run_map` being the first.
CellAccuracy measure_seed_spread(const AccuracySpec& spec, const Scene& scene, int bounce_limit, std::uint32_t run_seed,
                                 std::int64_t photons, const PhotonMap& run_map);

}  // namespace gisim
