#include "image.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <stdexcept>

#define STB_IMAGE_WRITE_IMPLEMENTATION
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wunused-parameter"
#endif
#include <stb/stb_image_write.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

namespace gisim {

Ray camera_ray(const Camera& cam, int px, int py) {
  const Vec3 fwd = normalize(cam.look_at - cam.position);
  const Vec3 right = normalize(cross(fwd, cam.up));
  const Vec3 up = cross(right, fwd);
  const float tan_half = std::tan(cam.vertical_fov_deg * 0.5f * 3.14159265358979f / 180.f);
  const float aspect = static_cast<float>(cam.width) / static_cast<float>(cam.height);
  const float sx = ((px + 0.5f) / cam.width * 2.f - 1.f) * tan_half * aspect;
  const float sy = (1.f - (py + 0.5f) / cam.height * 2.f) * tan_half;
  return Ray{cam.position, normalize(fwd + right * sx + up * sy)};
}

RadianceImage render_radiance(const Scene& scene, const WholeScene& whole, const PhotonMap& map,
                              const ImageParams& params, WorkCounters& counters) {
  RadianceImage img;
  img.width = scene.camera.width;
  img.height = scene.camera.height;
  img.pixels.assign(static_cast<std::size_t>(img.width) * img.height, Vec3{});
  const GeometryView g = geometry_view(scene);
  const BvhView bvh = whole.bvh.view();
  std::vector<Neighbour> scratch;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      Ray ray = camera_ray(scene.camera, x, y);
      Vec3 weight{1.f, 1.f, 1.f};
      Vec3 L{0.f, 0.f, 0.f};
      for (int level = 0; level <= params.max_specular; ++level) {
        const ClosestHit h = bvh_closest_hit(bvh, g, ray, 0.f, FLT_MAX, counters);
        if (h.prim == kNoPrimitive) break;
        const SurfacePoint sp = surface_point(g, h.prim, ray, h.t);
        const float dn = dot(ray.direction, sp.outward);
        if (dn == 0.f) break;
        const Vec3 facing = dn < 0.f ? sp.outward : -sp.outward;
        const SurfaceMaterial& m = whole.materials[sp.material];
        const float off = kOffsetScale * FLT_EPSILON * sp.scale;
        if (m.kind == MaterialKind::Diffuse) {
          const IrradianceEstimate e = map.irradiance(sp.position, facing, params.k, scratch, counters);
          L = weight * (params.irradiance_view ? Vec3{1.f, 1.f, 1.f} : m.albedo) * e.irradiance * (1.f / kPi);
          break;
        }
        if (m.kind == MaterialKind::Mirror) {
          weight = weight * m.albedo;
          ray =
              Ray{offset_origin(sp.position + sp.inward * off, facing, off), normalize(reflect(ray.direction, facing))};
          continue;
        }
        const float eta = dn < 0.f ? 1.f / m.ior : m.ior;
        const float cos_i = -dot(ray.direction, facing);
        float cos_t;
        const float F = fresnel_dielectric(cos_i, eta, &cos_t);
        if (F >= 1.f) {
          ray =
              Ray{offset_origin(sp.position + sp.inward * off, facing, off), normalize(reflect(ray.direction, facing))};
        } else {
          weight = weight * m.albedo * (1.f - F);
          ray = Ray{offset_origin(sp.position + sp.inward * off, -facing, off),
                    normalize(ray.direction * eta + facing * (eta * cos_i - cos_t))};
        }
      }
      img.pixels[static_cast<std::size_t>(y) * img.width + x] = L;
    }
  return img;
}

double tone_scale(const RadianceImage& image) {
  double sum = 0;
  std::size_t n = 0;
  for (const Vec3& p : image.pixels) {
    const double lum = 0.2126 * p.x + 0.7152 * p.y + 0.0722 * p.z;
    if (lum > 0 && std::isfinite(lum)) {
      sum += lum;
      ++n;
    }
  }
  return n > 0 ? 0.18 / (sum / double(n)) : 1.0;
}

std::vector<std::uint8_t> tone_map(const RadianceImage& image) {
  const double scale = tone_scale(image);
  std::vector<std::uint8_t> out(image.pixels.size() * 3);
  for (std::size_t i = 0; i < image.pixels.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      double v = image.pixels[i][c] * scale;
      if (!(v > 0)) v = 0;  // also NaN
      v = v / (1 + v);
      v = std::pow(v, 1 / 2.2);
      out[3 * i + c] = static_cast<std::uint8_t>(std::min(255.0, std::floor(v * 255.0 + 0.5)));
    }
  return out;
}

void write_png(const RadianceImage& image, const std::string& path) {
  if (image.width <= 0 || image.height <= 0) throw std::runtime_error("write_png: empty image for '" + path + "'");
  write_png_rgb(image.width, image.height, tone_map(image), path);
}

void write_png_rgb(int width, int height, const std::vector<std::uint8_t>& rgb, const std::string& path) {
  if (stbi_write_png(path.c_str(), width, height, 3, rgb.data(), width * 3) == 0)
    throw std::runtime_error("cannot write PNG '" + path + "'");
}

void write_pfm(const RadianceImage& image, const std::string& path) {
  if (image.width <= 0 || image.height <= 0) throw std::runtime_error("write_pfm: empty image for '" + path + "'");
  std::ofstream out(path, std::ios::binary);
  out << "PF\n" << image.width << " " << image.height << "\n-1.0\n";  // negative scale: little-endian
  std::vector<float> row(std::size_t(image.width) * 3);
  for (int y = image.height - 1; y >= 0; --y) {
    for (int x = 0; x < image.width; ++x)
      for (int c = 0; c < 3; ++c) row[std::size_t(x) * 3 + std::size_t(c)] = float(image.at(x, y)[c]);
    out.write(reinterpret_cast<const char*>(row.data()), std::streamsize(row.size() * sizeof(float)));
  }
  out.flush();
  if (!out) throw std::runtime_error("cannot write PFM '" + path + "'");
}

}  // namespace gisim
