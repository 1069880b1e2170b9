// libFuzzer target for the track.json reader (pif build --near-light): any bytes must give
// positions or an InvalidInput status, never a crash, a hang or an exception; positions are finite.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "tracker/track_report.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::map<std::string, Eigen::Vector3d> positions;
  const pif::Status st = pif::ParseTrackPositions(
      std::string_view(reinterpret_cast<const char*>(data), size), "fuzz", &positions);
  if (st.ok())
    for (const auto& [file, x] : positions)
      if (!x.allFinite()) __builtin_trap();
  return 0;
}
