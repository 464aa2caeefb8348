#pragma once
// Closed forms of irradiance for the shipped analytic scenes (scenarios/scenes/analytic_*.json).
// Units: W per unit² of the scene's length; powers are the lights' watts (one channel).
//
//   point light over a plane     E = I cos θ / r², I = Φ / 4π, θ between the normal and the light.
//   area light (Lambertian polygon, radiance L = Φ / (π A)), Lambert's polygon formula:
//                                E = L/2 · |Σ_i Θ_i (n · Γ_i)|, Θ_i the angle subtended by edge i at q,
//                                Γ_i the unit normal of the plane through q and edge i.
//   sphere furnace (point light at the centre of a diffuse sphere of radius R, albedo ρ, bounce limit D)
//                                E_D = Φ / (4π R²) · (1 − ρ^D) / (1 − ρ); photons cut at the limit = ρ^D.
//   mirror over a black floor    E = direct + ρ_m · (the same from the light mirrored in the mirror plane),
//                                the second term only where the reflection point lies on the mirror
//                                (one reflection; reaching the floor after it takes bounce limit >= 2:
//                                the closed form does not drop it, so a run at limit 1 shows it as bias).
//   glass slab (index n, faces at heights y0 < y1, over a black floor y = 0; point light at height h on
//                the axis x = z = 0): the photons reaching the floor after 2k internal reflections leave
//                at angle θ and land at ρ_k(θ) = (h − t) tan θ + (2k+1) t tan θ_t, t = y1 − y0,
//                sin θ_t = sin θ / n, weight (1 − F)² F^(2k) (unpolarised Fresnel F, the same on both
//                faces); E(ρ) = Σ_k I w_k sin θ / (ρ dρ_k/dθ), θ solving ρ_k(θ) = ρ (bisection: the only
//                numerics). Term k needs bounce limit >= 3 + 2k (two faces, 2k reflections, the floor);
//                the closed form sums every k, the physical answer, like the mirror's.
// The furnace alone is given at the run's bounce limit D (E_D above), as its test of the depth counter.
#include "vec3.hpp"

#include <vector>

namespace gisim {

double point_light_irradiance(Vec3 light, double power, Vec3 q, Vec3 n);

// Parallelogram (or triangle) emitter corner + s edge_u + t edge_v, emitting on the side of
// cross(edge_u, edge_v); q must see its front side (else 0).
double area_light_irradiance(Vec3 corner, Vec3 edge_u, Vec3 edge_v, bool triangle, double power, Vec3 q, Vec3 n);

double sphere_furnace_irradiance(double power, double radius, double albedo, int bounce_limit);

// A planar mirror given as triangles (all in one plane), reflectance rho.
struct PlanarMirror {
  std::vector<Vec3> triangles;  // 3 vertices each
  double reflectance = 1;
};
double mirror_point_light_irradiance(Vec3 light, double power, const PlanarMirror& mirror, int bounce_limit, Vec3 q,
                                     Vec3 n);

struct GlassSlab {
  double ior = 1.5;
  double y0 = 0, y1 = 0;  // bottom and top face heights
};
// Light on the axis at height h above the floor y = 0; q on the floor (normal +y).
double glass_slab_floor_irradiance(double h, double power, const GlassSlab& slab, int bounce_limit, Vec3 q);

// Unpolarised dielectric Fresnel reflectance (cos_i > 0, eta = n_incident / n_transmitted).
double fresnel_unpolarised(double cos_i, double eta);

}  // namespace gisim
