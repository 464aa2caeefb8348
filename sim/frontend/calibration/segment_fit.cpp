#include "frontend/calibration/segment_fit.hpp"

#include <gsl/gsl_fit.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace gisim {

LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y, std::size_t first, std::size_t last) {
  const std::size_t n = last - first + 1;
  std::vector<double> w(n);
  for (std::size_t i = 0; i < n; ++i) w[i] = 1.0 / (y[first + i] * y[first + i]);
  LineFit f;
  double c00, c01, c11, chisq;
  if (n >= 2) {
    gsl_fit_wlinear(&x[first], 1, w.data(), 1, &y[first], 1, n, &f.intercept, &f.slope, &c00, &c01, &c11, &chisq);
  } else {
    f.intercept = y[first];
  }
  if (f.slope <= 0) {
    double sw = 0, swy = 0;
    for (std::size_t i = 0; i < n; ++i) sw += w[i], swy += w[i] * y[first + i];
    f.intercept = swy / sw;
    f.slope = 0;
  } else if (f.intercept < 0) {
    gsl_fit_wmul(&x[first], 1, w.data(), 1, &y[first], 1, n, &f.slope, &c11, &chisq);
    f.intercept = 0;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const double r = (f.intercept + f.slope * x[first + i] - y[first + i]) / y[first + i];
    f.relative_rss += r * r;
  }
  return f;
}

std::vector<std::pair<std::size_t, std::size_t>> best_segments(const std::vector<double>& x,
                                                               const std::vector<double>& y, std::size_t first,
                                                               std::size_t last, int max_segments) {
  const std::size_t n = last - first + 1;
  const std::size_t min_len = std::min<std::size_t>(kMinSizesPerSegment, n);
  const std::size_t max_k = std::max<std::size_t>(1, std::min<std::size_t>(std::size_t(max_segments), n / min_len));
  const double inf = std::numeric_limits<double>::infinity();
  // cost[i][j]: one segment over local sizes i..j
  std::vector<std::vector<double>> cost(n, std::vector<double>(n, inf));
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + min_len - 1; j < n; ++j) cost[i][j] = fit_line(x, y, first + i, first + j).relative_rss;
  // best[k][j]: k+1 segments over local sizes 0..j; from[k][j]: where the last one starts
  std::vector<std::vector<double>> best(max_k, std::vector<double>(n, inf));
  std::vector<std::vector<std::size_t>> from(max_k, std::vector<std::size_t>(n, 0));
  for (std::size_t j = 0; j < n; ++j) best[0][j] = cost[0][j];
  for (std::size_t k = 1; k < max_k; ++k)
    for (std::size_t j = 0; j < n; ++j)
      for (std::size_t i = 1; i <= j; ++i)
        if (best[k - 1][i - 1] + cost[i][j] < best[k][j]) best[k][j] = best[k - 1][i - 1] + cost[i][j], from[k][j] = i;
  std::size_t chosen = 0;
  double chosen_bic = inf;
  for (std::size_t k = 0; k < max_k; ++k) {
    if (!std::isfinite(best[k][n - 1])) continue;
    // parameters: two per segment and one per breakpoint; the floor keeps exact data finite
    const double bic =
        double(n) * std::log(best[k][n - 1] / double(n) + 1e-10) + double(3 * k + 2) * std::log(double(n));
    if (bic < chosen_bic - 1e-9) chosen_bic = bic, chosen = k;
  }
  std::vector<std::pair<std::size_t, std::size_t>> out;
  std::size_t j = n - 1;
  for (std::size_t k = chosen + 1; k-- > 0;) {
    const std::size_t i = k == 0 ? 0 : from[k][j];
    out.emplace_back(first + i, first + j);
    if (i == 0) break;
    j = i - 1;
  }
  std::reverse(out.begin(), out.end());
  return out;
}

}  // namespace gisim
