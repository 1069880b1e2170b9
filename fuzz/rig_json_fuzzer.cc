// libFuzzer target for the rig.json reader: any bytes must give a Rig or an InvalidInput status,
// never a crash, a hang or an exception.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "calibration/rig.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  pif::Rig rig;
  const pif::Status st =
      pif::ParseRigJson(std::string_view(reinterpret_cast<const char*>(data), size), &rig);
  if (st.ok()) {
    pif::Rig again;  // what was read must write and read back
    if (!pif::ParseRigJson(pif::RigToJson(rig), &again).ok()) __builtin_trap();
  }
  return 0;
}
