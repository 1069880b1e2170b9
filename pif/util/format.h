#pragma once
// Numbers in the one-line messages users read ("rms 0.42 px", not "rms 0.419820 px").

#include <cstdio>
#include <string>

namespace pif {

// `value` with `decimals` digits after the point.
inline std::string FormatFixed(double value, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, value);
  return buf;
}

}  // namespace pif
