#pragma once
// In-memory photon and hit records (the wire formats that pack them live in wire_format.hpp).
#include "vec3.hpp"

#include <cstdint>

namespace gisim {

struct Photon {
  Vec3 origin;
  Vec3 direction;            // unit
  Vec3 power;                // RGB watts carried
  std::uint32_t id = 0;      // emission index within the frame: keys its random numbers
  std::uint16_t bounce = 0;  // surface interactions so far
  std::uint16_t flags = 0;
  // Where this flight resumes, as a distance along `direction` from `origin`. 0 for a fresh flight
  // (just emitted or just scattered). When a slave hands the photon back because it left its leaf,
  // the origin is kept (the flight stays the very same float ray in every partition, which is what
  // makes "partitioned equals whole" hold bit for bit) and t_min is set to the leaf box's exit
  // distance: the exit point origin + t_min * direction is where the master resumes binning.
  float t_min = 0.f;
};

// A photon stored on a diffuse surface: one entry of the photon map.
struct Hit {
  Vec3 position;
  Vec3 incoming;  // direction of travel when it arrived (unit)
  Vec3 normal;    // geometric normal of the surface, facing the incoming side
  Vec3 power;
  std::uint32_t photon_id = 0;
  std::uint16_t bounce = 0;
  std::uint16_t flags = 0;
};

}  // namespace gisim
