// libFuzzer target for the `.lp` reader: any bytes must parse or fail with a status, never crash.
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <vector>

#include "pif/io/lp_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::vector<pif::LpLight> lights;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const pif::Status s = pif::ParseLp(text, "fuzz.lp", &lights);
  if (s.ok()) {
    for (const pif::LpLight& l : lights) {
      if (!(l.dir_lp.norm() > 0.999 && l.dir_lp.norm() < 1.001)) __builtin_trap();
      (void)pif::LightDirFromLp(l.dir_lp);
    }
    std::vector<pif::LpLight> again;
    if (!pif::ParseLp(pif::FormatLp(lights), "again.lp", &again).ok()) __builtin_trap();
    if (again.size() != lights.size()) __builtin_trap();
  }
  return 0;
}
