// libFuzzer target for the light log's readers: track.json (pif build --near-light; the chain's
// light log) and a capture session's journal.jsonl and session.json: any bytes must give positions
// / a light log / a session or an InvalidInput status, never a crash, a hang or an exception; what
// is read is finite, directions unit.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "capture/light_log.h"
#include "capture/session_folder.h"
#include "tracker/track_report.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  std::map<std::string, Eigen::Vector3d> positions;
  if (pif::ParseTrackPositions(text, "fuzz", &positions).ok())
    for (const auto& [file, x] : positions)
      if (!x.allFinite()) __builtin_trap();
  const auto check = [](const pif::LightLog& log) {
    for (const pif::LightLogEntry& e : log.frames) {
      if (!e.dir_in_cam.allFinite() || std::abs(e.dir_in_cam.norm() - 1) > 1e-9) __builtin_trap();
      if (e.position_in_cam && !e.position_in_cam->allFinite()) __builtin_trap();
      if (!std::isfinite(e.exposure_s) || e.exposure_s < 0) __builtin_trap();
    }
  };
  pif::LightLog log;
  if (pif::ParseLightLog(text, "fuzz", &log).ok()) check(log);
  const std::string bytes(text);
  pif::JournalReadReport report;
  if (pif::ParseJournal(bytes, "fuzz", &log, &report).ok()) {
    check(log);
    if (report.accepted + static_cast<int>(log.frames.size()) < report.accepted) __builtin_trap();
  }
  pif::SessionInfo info;
  (void)pif::ParseSessionInfo(bytes, "fuzz", &info);
  return 0;
}
