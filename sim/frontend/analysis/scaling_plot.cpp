#include "frontend/analysis/scaling_plot.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

namespace gisim {

namespace {

constexpr double kWidth = 720, kHeight = 480, kLeft = 70, kRight = 170, kTop = 40, kBottom = 60;

// Maps a value on a log10 axis spanning [lo, hi] to [from, to] pixels.
double log_position(double v, double lo, double hi, double from, double to) {
  return from + (std::log10(v) - std::log10(lo)) / (std::log10(hi) - std::log10(lo)) * (to - from);
}

std::string escaped(const std::string& text) {
  std::string out;
  for (char c : text) out += c == '<' ? "&lt;" : c == '>' ? "&gt;" : c == '&' ? "&amp;" : std::string(1, c);
  return out;
}

}  // namespace

std::string scaling_svg(const ScalingAnalysis& a, const std::string& title) {
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << kWidth << "\" height=\"" << kHeight
    << "\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    << "<text x=\"" << kLeft << "\" y=\"24\" font-size=\"14\">" << escaped(title) << "</text>\n";
  if (a.points.empty()) return s.str() + "</svg>\n";
  double r_hi = 1, s_lo = 1, s_hi = 1;
  for (const auto& p : a.points) {
    const double r = double(p.slaves) / p.baseline_slaves;
    r_hi = std::max(r_hi, r);
    s_lo = std::min(s_lo, p.speedup);
    s_hi = std::max(s_hi, p.speedup);
  }
  r_hi = std::max(r_hi, 2.0);
  s_hi = std::max(s_hi * 1.2, 2.0);
  s_lo = std::min(s_lo / 1.2, 0.5);
  const double x0 = kLeft, x1 = kWidth - kRight, y0 = kHeight - kBottom, y1 = kTop;
  auto X = [&](double r) { return log_position(r, 1, r_hi, x0, x1); };
  auto Y = [&](double v) { return log_position(v, s_lo, s_hi, y0, y1); };
  s << "<rect x=\"" << x0 << "\" y=\"" << y1 << "\" width=\"" << x1 - x0 << "\" height=\"" << y0 - y1
    << "\" fill=\"none\" stroke=\"black\"/>\n";
  for (double r = 1; r <= r_hi * 1.0001; r *= 2)
    s << "<text x=\"" << X(r) << "\" y=\"" << y0 + 16 << "\" text-anchor=\"middle\">"
      << r * a.points.front().baseline_slaves << "</text>\n";
  for (double v = std::pow(10.0, std::floor(std::log10(s_lo))); v <= s_hi; v *= 10)
    if (v >= s_lo)
      s << "<text x=\"" << x0 - 6 << "\" y=\"" << Y(v) + 4 << "\" text-anchor=\"end\">" << v << "</text>\n";
  s << "<text x=\"" << (x0 + x1) / 2 << "\" y=\"" << kHeight - 20
    << "\" text-anchor=\"middle\">slaves (log scale)</text>\n"
    << "<text x=\"18\" y=\"" << (y0 + y1) / 2 << "\" transform=\"rotate(-90 18 " << (y0 + y1) / 2
    << ")\" text-anchor=\"middle\">speedup vs " << a.points.front().baseline_slaves << " slave(s), "
    << a.points.front().clock << " clock (log scale)</text>\n";
  const double ideal_hi = std::min(r_hi, s_hi);
  s << "<line x1=\"" << X(1) << "\" y1=\"" << Y(1) << "\" x2=\"" << X(ideal_hi) << "\" y2=\"" << Y(ideal_hi)
    << "\" stroke=\"gray\" stroke-dasharray=\"4 4\"/>\n";
  const char* colours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#17becf"};
  std::map<std::int64_t, std::string> lines;
  for (const auto& p : a.points)
    lines[p.photons] +=
        std::to_string(X(double(p.slaves) / p.baseline_slaves)) + "," + std::to_string(Y(p.speedup)) + " ";
  int i = 0;
  for (const auto& [photons, points] : lines) {
    const char* colour = colours[i % 8];
    s << "<polyline fill=\"none\" stroke=\"" << colour << "\" stroke-width=\"2\" points=\"" << points << "\"/>\n"
      << "<text x=\"" << x1 + 10 << "\" y=\"" << y1 + 16 + 18 * i << "\" fill=\"" << colour << "\">" << photons
      << " photons</text>\n";
    ++i;
  }
  s << "<text x=\"" << x1 + 10 << "\" y=\"" << y1 + 16 + 18 * i << "\" fill=\"gray\">ideal</text>\n</svg>\n";
  return s.str();
}

}  // namespace gisim
