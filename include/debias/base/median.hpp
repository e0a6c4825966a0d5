#pragma once
// The median of a sample, the mean of the middle two for an even count (0 for none).
#include <algorithm>
#include <vector>

namespace debias::base {

inline double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t h = v.size() / 2;
  return v.size() % 2 ? v[h] : 0.5 * (v[h - 1] + v[h]);
}

}  // namespace debias::base
