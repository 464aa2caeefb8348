#pragma once
// Piecewise-linear fits of a time against a message size, shared by the ping-pong's one-way times
// and the streams' arrival gaps (network_fit.hpp, train_fit.hpp).
#include <cstddef>
#include <utility>
#include <vector>

namespace gisim {

// Each segment needs this many sizes.
constexpr int kMinSizesPerSegment = 3;

struct LineFit {
  double intercept = 0, slope = 0, relative_rss = 0;
};

// Weighted least squares of y on x over [first, last] with weights 1/y^2, so each size counts by
// its relative error. A physical segment has a positive slope and a non-negative intercept; where
// the free fit breaks that, the broken coefficient is pinned (slope 0, or a line through the origin).
LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y, std::size_t first, std::size_t last);

// Best split of [first, last] into at most `max_segments` segments (dynamic programming on the
// relative squared error, the count chosen by BIC): the index ranges, in order.
std::vector<std::pair<std::size_t, std::size_t>> best_segments(const std::vector<double>& x,
                                                               const std::vector<double>& y, std::size_t first,
                                                               std::size_t last, int max_segments);

}  // namespace gisim
