#pragma once
// The density-estimate rule: how many photons (or how large a disc) one irradiance estimate gathers.
//
//   fixed_k      k nearest, whatever the photon count: bias shrinks as r_k² ~ k/N, the relative
//                standard deviation stays 1/sqrt(k−2), so the error stops falling once noise dominates.
//   growing_k    k = max(3, round(k0 · (N / N0)^p)), N the photons emitted in the frame: with p = 1 the
//                disc keeps its size and the noise falls like 1/sqrt(N) (a uniform density: the error
//                too); 0 < p < 1 trades bias against noise (p = 1/2 shrinks both).
//   fixed_radius every photon within r (scene units): noise ~ 1/sqrt(N), bias set by r alone.
//   shrinking_radius  every photon within r = r0 · (N / N0)^(−(1−α)/2), 0 < α < 1: progressive photon
//                mapping's radius schedule (Hachisuka et al.; r² shrinks by (i+α)/(i+1) per pass, so
//                r² ~ N^(α−1)) applied to one map of N photons: the disc shrinks (bias → 0) while the
//                photons in it grow like N^α (noise → 0). It converges where fixed k does not: at a
//                caustic's focus, where the k nearest sit ever closer and k/(π r_k²) keeps growing.
// Boundary correction (any rule): divide by the area of the gather disc that lies on the query's
// surface (surface_disc.hpp) instead of π r²: corrects the open-edge and corner under-estimate.
#include "photon_map.hpp"

#include <cstdint>
#include <string>

namespace gisim {

enum class DensityRuleKind : std::uint8_t { FixedK = 0, GrowingK = 1, FixedRadius = 2, ShrinkingRadius = 3 };

struct DensityRule {
  DensityRuleKind kind = DensityRuleKind::FixedK;
  std::uint32_t k = 50;             // fixed_k: k; growing_k: k0, the k at reference_photons
  double reference_photons = 1000;  // growing_k: N0
  double exponent = 1.0;            // growing_k: p, in (0, 1]
  float radius = 0.f;               // fixed_radius: r > 0; shrinking_radius: r0 at reference_photons
  double alpha = 2.0 / 3.0;         // shrinking_radius: α in (0, 1)
  bool boundary_correction = false;
};

// "fixed_k", "growing_k", "fixed_radius", "shrinking_radius".
const char* density_rule_name(DensityRuleKind kind);
// Short description for tables, e.g. "fixed_k(50)", "growing_k(10@1000^1)", "fixed_radius(0.05)",
// with "+edge" when boundary corrected.
std::string density_rule_label(const DensityRule& rule);

// Empty when the rule can be used; else what is wrong and the allowed range (k >= 3 ...).
std::string density_rule_problem(const DensityRule& rule);

// Neighbours the rule gathers for a frame of `emitted` photons (radius rules: 0).
std::uint32_t neighbours_for(const DensityRule& rule, double emitted);
// Gather radius of the radius rules for `emitted` photons (k rules: 0).
float radius_for(const DensityRule& rule, double emitted);

// One irradiance estimate at q (normal n) under the rule, without boundary correction.
IrradianceEstimate estimate_irradiance(const PhotonMap& map, Vec3 q, Vec3 n, const DensityRule& rule, double emitted,
                                       std::vector<Neighbour>& scratch, WorkCounters& counters);

}  // namespace gisim
