#include "colour_bar.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace gisim {

namespace {

constexpr int kGlyphW = 5, kGlyphH = 7, kAdvance = 6;

// 5 x 7 glyphs, one string of 7 rows of 5 cells each ('#' lit); characters outside the set draw blank.
const char* glyph(char c) {
  switch (c) {
    case '0':
      return " ### #   ##  ### # ###  ##   # ### ";
    case '1':
      return "  #   ##    #    #    #    #   ### ";
    case '2':
      return " ### #   #    #   #   #   #   #####";
    case '3':
      return "#####   #   #     #     ##   # ### ";
    case '4':
      return "   #   ##  # # #  # #####   #    # ";
    case '5':
      return "######    ####     #    ##   # ### ";
    case '6':
      return "  ##  #   #    #### #   ##   # ### ";
    case '7':
      return "#####    #   #   #   #    #    #   ";
    case '8':
      return " ### #   ##   # ### #   ##   # ### ";
    case '9':
      return " ### #   ##   # ####    #   #  ##  ";
    case '.':
      return "                          ##   ##  ";
    case ',':
      return "                     ##    #   #   ";
    case '+':
      return "       #    #  #####  #    #       ";
    case '-':
      return "               #####               ";
    case '/':
      return "        #   #   #   #   #          ";
    case '^':
      return "  #   # # #   #                    ";
    case '(':
      return "   #   #   #    #    #     #     # ";
    case ')':
      return " #     #     #    #    #   #   #   ";
    case ':':
      return "      ##   ##        ##   ##       ";
    case '=':
      return "          #####     #####          ";
    case 'e':
      return "           ### #   #######    ###  ";
    case 'E':
      return "######    #    #### #    #    #####";
    case 'W':
      return "#   ##   ##   ##   ## # ## # # # # ";
    case 'm':
      return "          ## # # # ## # ##   ##   #";
    case 'n':
      return "          # ## ##  ##   ##   ##   #";
    case 'i':
      return "  #         ##    #    #    #   ###";
    case 'p':
      return "          #### #   ##### #    #    ";
    case 'r':
      return "          # ## ##   #    #    #    ";
    case 's':
      return "           #####     ###     ##### ";
    case 't':
      return " #    #   ###  #    #    #  #  ##  ";
    case 'u':
      return "          #   ##   ##   ##  ## ## #";
    case 'a':
      return "           ###     # #####   # ####";
    case 'd':
      return "    #    # ## ##   ##   ##   # ####";
    case 'c':
      return "           ### #    #    #   # ### ";
    case 'o':
      return "           ### #   ##   ##   # ### ";
    case 'l':
      return " ##    #    #    #    #    #   ### ";
    case 'x':
      return "          #   # # #   #   # # #   #";
    case 'I':
      return " ###   #    #    #    #    #   ### ";
    case 'g':
      return "           ####   ## #### #   # ###";
    default:
      return nullptr;
  }
}

struct Canvas {
  int width, height;
  std::vector<std::uint8_t>& rgb;
  void set(int x, int y, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
    if (x < 0 || y < 0 || x >= width || y >= height) return;
    const std::size_t i = 3 * (std::size_t(y) * std::size_t(width) + std::size_t(x));
    rgb[i] = r;
    rgb[i + 1] = g;
    rgb[i + 2] = b;
  }
  void text(int x, int y, const std::string& s) {
    for (char c : s) {
      if (const char* g = glyph(c))
        for (int row = 0; row < kGlyphH; ++row)
          for (int col = 0; col < kGlyphW; ++col)
            if (std::size_t(row * kGlyphW + col) < std::char_traits<char>::length(g) && g[row * kGlyphW + col] == '#')
              set(x + col, y + row, 230, 230, 230);
      x += kAdvance;
    }
  }
};

double luminance(const Vec3& p) { return 0.2126 * p.x + 0.7152 * p.y + 0.0722 * p.z; }

// The tone map's grey (0..1) for a luminance already multiplied by the exposure scale, and back.
double display_of(double scaled) { return scaled > 0 ? std::pow(scaled / (1 + scaled), 1 / 2.2) : 0.0; }
double scaled_of(double display) {
  const double r = std::pow(display, 2.2);
  return r / (1 - r);
}

std::string tick_label(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.2g", value);
  return text;
}

}  // namespace

int bar_text_width(const std::string& text) { return int(text.size()) * kAdvance; }

ColourBarImage with_colour_bar(const RadianceImage& image, double value_factor, const std::string& caption) {
  const double scale = tone_scale(image);
  double brightest = 0;
  for (const Vec3& p : image.pixels)
    if (std::isfinite(luminance(p))) brightest = std::max(brightest, luminance(p));
  // An all-black image gets a black bar labelled 0 (a top grey of 1 would stand for infinity).
  const double top_display = brightest > 0 ? display_of(brightest * scale) : 0.0;
  const int ticks = 5;
  int label_width = 0;
  std::vector<std::string> labels;
  for (int t = 0; t < ticks; ++t) {
    const double display = top_display * double(t) / double(ticks - 1);
    labels.push_back(tick_label(value_factor * scaled_of(display) / scale));
    label_width = std::max(label_width, bar_text_width(labels.back()));
  }
  const int margin = 6, bar_w = 12, tick_w = 3;
  const int bar_left = image.width + margin;
  const int caption_h = kGlyphH + 2 * margin;
  ColourBarImage out;
  out.width = std::max(bar_left + bar_w + tick_w + 2 + label_width + margin, bar_text_width(caption) + 2 * margin);
  out.height = image.height + caption_h;
  out.rgb.assign(std::size_t(out.width) * std::size_t(out.height) * 3, 40);  // a dark grey ground
  Canvas canvas{out.width, out.height, out.rgb};
  const std::vector<std::uint8_t> picture = tone_map(image);
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const std::size_t i = 3 * (std::size_t(y) * std::size_t(image.width) + std::size_t(x));
      canvas.set(x, y, picture[i], picture[i + 1], picture[i + 2]);
    }
  const int bar_top = kGlyphH / 2 + 2, bar_bottom = image.height - kGlyphH / 2 - 2;
  for (int y = bar_top; y <= bar_bottom; ++y) {
    const double display = top_display * double(bar_bottom - y) / double(std::max(1, bar_bottom - bar_top));
    const auto grey = std::uint8_t(std::min(255.0, std::floor(display * 255.0 + 0.5)));
    for (int x = bar_left; x < bar_left + bar_w; ++x) canvas.set(x, y, grey, grey, grey);
  }
  for (int t = 0; t < ticks; ++t) {
    const int y = bar_bottom - int(std::lround(double(bar_bottom - bar_top) * double(t) / double(ticks - 1)));
    for (int x = bar_left + bar_w; x < bar_left + bar_w + tick_w; ++x) canvas.set(x, y, 230, 230, 230);
    canvas.text(bar_left + bar_w + tick_w + 2, y - kGlyphH / 2, labels[std::size_t(t)]);
  }
  canvas.text(margin, image.height + margin, caption);
  return out;
}

}  // namespace gisim
