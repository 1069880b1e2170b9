#include "apps/calibrate_parts.h"

#include <filesystem>

namespace pif {

Status LoadRig(const std::string& path, bool must_exist, Rig* rig) {
  if (std::filesystem::exists(path)) return ReadRig(path, rig);
  if (must_exist) {
    return Status::NotFound(path + " not found; run 'pif calibrate camera --rig " + path +
                            " ...' first");
  }
  *rig = Rig();
  return Status::Ok();
}

}  // namespace pif
