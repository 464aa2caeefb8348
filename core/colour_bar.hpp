#pragma once
// A colour bar beside a tone-mapped image: the grey ramp of the tone map (image.hpp) from 0 to the
// image's brightest pixel, ticks labelled with the physical value each grey stands for, and a
// caption naming the quantity and its unit, drawn in a small built-in bitmap font (no font files).
// The bar reads luminance: a coloured light's pixels carry its tint at the luminance the bar shows.
#include "image.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace gisim {

struct ColourBarImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // 8-bit RGB, row-major, top row first
};

// The tone-mapped `image` with the bar to its right and the caption below. A tick's label is
// `value_factor` times the radiance its grey stands for (pi turns E/pi back into irradiance E).
ColourBarImage with_colour_bar(const RadianceImage& image, double value_factor, const std::string& caption);

// The width in pixels `text` takes in the bar's font (for laying out captions).
int bar_text_width(const std::string& text);

}  // namespace gisim
