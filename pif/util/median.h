#pragma once
// The median of a set of numbers, as robust statistics use it (scales, typical levels).

#include <algorithm>
#include <vector>

namespace pif {

// The upper median of `v` (its element of rank size / 2); 0 when `v` is empty.
inline double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

}  // namespace pif
