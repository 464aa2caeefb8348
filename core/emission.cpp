#include "emission.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

namespace gisim {

std::vector<std::uint32_t> allocate_photons(const std::vector<Light>& lights, std::uint32_t total) {
  std::vector<double> w(lights.size());
  double sum = 0.0;
  for (std::size_t i = 0; i < lights.size(); ++i) {
    const Vec3 p = lights[i].power;
    if (!all_finite(p) || p.x < 0.f || p.y < 0.f || p.z < 0.f)
      throw std::invalid_argument("light " + std::to_string(i) + ": power must be finite and >= 0");
    w[i] = static_cast<double>(p.x) + p.y + p.z;
    sum += w[i];
  }
  std::vector<std::uint32_t> n(lights.size(), 0u);
  if (total == 0) return n;
  if (!(sum > 0.0)) throw std::invalid_argument("photons requested but no light has power");
  std::uint64_t given = 0;
  std::vector<double> rem(lights.size());
  for (std::size_t i = 0; i < lights.size(); ++i) {
    const double exact = static_cast<double>(total) * w[i] / sum;
    const double fl = std::floor(exact);
    n[i] = static_cast<std::uint32_t>(fl);
    rem[i] = exact - fl;
    given += n[i];
  }
  std::vector<std::size_t> order(lights.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return rem[a] > rem[b]; });
  // given <= total always; the loop hands out the rest (fewer than lights.size()), skipping powerless lights.
  for (std::size_t j = 0; given < total; j = (j + 1) % order.size()) {
    if (w[order[j]] > 0.0) {
      ++n[order[j]];
      ++given;
    }
  }
  return n;
}

LightTable build_light_table(const std::vector<Light>& lights, std::uint32_t total) {
  LightTable t;
  t.lights = lights;
  const std::vector<std::uint32_t> n = allocate_photons(lights, total);
  t.first.resize(lights.size() + 1, 0u);
  for (std::size_t i = 0; i < lights.size(); ++i) t.first[i + 1] = t.first[i] + n[i];
  return t;
}

void emit_photons(const LightTable& table, std::uint32_t seed, std::uint32_t frame, std::uint32_t first_id,
                  std::uint32_t count, std::vector<Photon>& out, WorkCounters& counters) {
  out.resize(count);
  const LightTableView v = table.view();
  for (std::uint32_t i = 0; i < count; ++i) out[i] = emit_photon(v, seed, frame, first_id + i);
  counters.photons_emitted += count;
}

}  // namespace gisim
