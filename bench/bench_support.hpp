#pragma once
// Small helpers shared by the pipeline benchmarks.
#include <algorithm>
#include <cmath>
#include <vector>

namespace eigengrasp::bench {

/// The p-quantile (p ∈ [0, 1]) by linear interpolation between order statistics; NaN for no values.
inline double percentile(std::vector<double> v, double p) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double idx = p * static_cast<double>(v.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(idx), hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (idx - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

}  // namespace eigengrasp::bench
