#pragma once
// What a slave needs to hold geometry, estimated before anything is sent: the run refuses a memory
// limit with it (the designs), and so does `validate` (scenario.cpp) where the scene alone decides.
#include <cstddef>
#include <string>

namespace gisim {

// A slave holding `triangles`, `spheres` and `materials`: the flat arrays and its leaf box, a BVH of
// at most one node per primitive (every node has two children or more) and one packed copy and one
// id per primitive.
double held_geometry_bytes(std::size_t triangles, std::size_t spheres, std::size_t materials);

// "12.5 MiB": bytes as the memory-limit messages print them.
std::string mib_text(double bytes);

}  // namespace gisim
