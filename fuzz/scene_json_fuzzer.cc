// libFuzzer target for the scene JSON reader (`pif render SCENE`, `--scene`): any bytes must give
// a Scene or an InvalidInput status, never a crash, a hang or an exception; a scene read writes
// and reads back.
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "synth/scene_json.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const nlohmann::json j =
      nlohmann::json::parse(std::string(reinterpret_cast<const char*>(data), size), nullptr,
                            /*allow_exceptions=*/false);
  if (j.is_discarded()) return 0;  // not JSON: LoadScene's own line
  pif::Scene scene;
  if (!pif::SceneFromJson(j, &scene).ok()) return 0;
  pif::Scene again;
  if (!pif::SceneFromJson(pif::SceneToJson(scene), &again).ok()) __builtin_trap();
  return 0;
}
