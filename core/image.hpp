#pragma once
// Radiance image of the photon map seen from the scene camera, and its PNG output.
//
// For each pixel centre a primary ray from Camera (position, look_at, up, vertical_fov_deg, width x
// height; pixel (0, 0) is the top-left) is traced through the whole-scene BVH. Mirrors reflect
// (weight *= reflectance); glass follows the refracted ray (weight *= tint * (1 - F)) or, under total
// internal reflection, the reflected one — up to max_specular levels. At the first diffuse surface the
// radiance is albedo/π × irradiance estimate (k nearest, front-face filtered with the normal facing the
// ray). Rays that escape or run out of levels give 0. Units: W/(m² sr) per channel.
//
// Tone map: scale so that the mean luminance (Rec. 709 weights) of the non-zero pixels maps to 0.18,
// then Reinhard x/(1+x), then gamma 1/2.2, 8 bits per channel.
#include "bounce.hpp"
#include "photon_map.hpp"
#include "scene.hpp"
#include "work_counters.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace gisim {

struct RadianceImage {
  int width = 0;
  int height = 0;
  std::vector<Vec3> pixels;  // row-major, top row first
  const Vec3& at(int x, int y) const { return pixels[static_cast<std::size_t>(y) * width + x]; }
};

struct ImageParams {
  std::uint32_t k = 50;
  int max_specular = 4;
  // Irradiance view: E/π at the first diffuse surface as if its albedo were 1, so maps on black
  // surfaces (the analytic scenes' floors) can be seen. W/(m² sr) per channel as well.
  bool irradiance_view = false;
};

// Primary ray through the centre of pixel (px, py) (unit direction).
Ray camera_ray(const Camera& cam, int px, int py);

RadianceImage render_radiance(const Scene& scene, const WholeScene& whole, const PhotonMap& map,
                              const ImageParams& params, WorkCounters& counters);

// The tone map's exposure: 0.18 over the mean luminance of the non-zero pixels (1 when none).
double tone_scale(const RadianceImage& image);

// 8-bit RGB, tone mapped as described above.
std::vector<std::uint8_t> tone_map(const RadianceImage& image);

// Writes the tone-mapped image as PNG. Throws std::runtime_error naming the path if it cannot be written.
void write_png(const RadianceImage& image, const std::string& path);
// 8-bit RGB pixels (row-major, top row first) as PNG; throws std::runtime_error naming the path.
void write_png_rgb(int width, int height, const std::vector<std::uint8_t>& rgb, const std::string& path);

// The linear radiance, W/(m^2 sr) per channel, untouched by the tone map: a PFM file (Portable
// Float Map, "PF", 32-bit little-endian floats, bottom row first), which HDR viewers and
// imageio read. Throws std::runtime_error naming the path if it cannot be written.
void write_pfm(const RadianceImage& image, const std::string& path);

}  // namespace gisim
