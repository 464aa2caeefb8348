#pragma once
// Animated scenes: a sphere shape may carry `"motion": {"velocity": [x,y,z]}`, a linear path whose
// velocity is its displacement per frame in scene units (frame f: centre = centre at frame 0 +
// f * velocity). Kept beside the scene, not in it: the flat Scene arrays shipped to ranks and
// devices stay as they are, and only the frame cycle's master and slaves need the motion.
#include "json_reader.hpp"
#include "scene.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace gisim {

// Largest displacement per frame on any axis, scene units (as the loader's coordinate range).
constexpr double kMaxVelocity = 1e12;

struct SphereMotion {
  std::uint32_t sphere = 0;  // index in Scene::spheres (the loader's file order of sphere shapes)
  Vec3 velocity;             // displacement per frame, scene units
};

// Validates a shape's optional `motion` object (only spheres may move); the velocity, zero if absent.
Vec3 read_shape_motion(const JsonObjectReader& shape, const std::string& type);

// The moving spheres of a scene file (the scene itself is load_scene's), in sphere order.
std::vector<SphereMotion> load_sphere_motions(const std::string& scene_file);

// Sphere `s` (as at frame 0) moved along `velocity` to `frame`: the one formula every rank uses, so
// that the master's and the slaves' copies agree bit for bit.
inline Sphere sphere_at_frame(Sphere s, const Vec3& velocity, int frame) {
  s.center = s.center + velocity * float(frame);
  return s;
}

}  // namespace gisim
