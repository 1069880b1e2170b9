#pragma once
// What the `pif calibrate` subcommands share: their factories, "AxB" pairs, the rig file.

#include <memory>
#include <sstream>
#include <string>

#include "apps/command.h"
#include "calibration/rig.h"
#include "pif/util/status.h"

namespace pif {

// The subcommands of `pif calibrate` (cmd_calibrate_<name>.cc).
std::unique_ptr<Command> MakeCalibrateCameraCommand();
std::unique_ptr<Command> MakeCalibrateSpheresCommand();
std::unique_ptr<Command> MakeCalibrateResponseCommand();

// Parses "AxB" (e.g. "9x6", "36x24") into two numbers; false if malformed.
template <typename T>
bool ParsePair(const std::string& s, T* a, T* b) {
  const size_t x = s.find('x');
  if (x == std::string::npos) return false;
  std::istringstream sa(s.substr(0, x)), sb(s.substr(x + 1));
  return static_cast<bool>(sa >> *a) && sa.eof() && static_cast<bool>(sb >> *b) && sb.eof();
}

// Reads the rig when the file exists (else a fresh rig); `must_exist` makes a missing file an
// error.
Status LoadRig(const std::string& path, bool must_exist, Rig* rig);

}  // namespace pif
