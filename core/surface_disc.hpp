#pragma once
// Area of a gather disc that lies on the surface: the boundary correction of the density estimate.
//
// A k-NN (or fixed-radius) estimate divides the gathered power by π r², the area of the disc of radius
// r around q in the tangent plane. At an open edge half that disc hangs off the surface (at a corner,
// three quarters), no photon can land there, and the estimate falls to 1/2 (1/4) of the truth. Dividing
// by the disc's area that lies on the surface instead removes that bias.
// The surface: the scene's triangles coplanar with q's plane (normal within 1e-4 of ±n, distance to
// q within 1e-5 of the scene's extent); their intersections with the disc are summed (a mesh's
// triangles do not overlap). A disc on no triangle (q on a sphere, whose ball-cut cap is exactly π r²)
// keeps π r².
#include "scene.hpp"
#include "vec3.hpp"

namespace gisim {

// Area of the intersection of the disc (centre 0, radius r) with the 2-D triangle (a, b, c).
double disc_triangle_area(double r, const double a[2], const double b[2], const double c[2]);

// Area on the surface of the disc of radius r around q in the plane of normal n (unit).
double disc_area_on_surface(const Scene& scene, Vec3 q, Vec3 n, double r);

}  // namespace gisim
