// libFuzzer target for the HSH `.rti` reader: any bytes must parse or fail with a status, never
// crash or allocate beyond the file size; what parses must write and parse again to the same size.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "pif/io/rti_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  pif::RtiHshImage image;
  if (!pif::ParseRti(bytes, "fuzz.rti", &image).ok()) return 0;
  if (static_cast<size_t>(image.width()) * image.height() * 3 * image.terms > size)
    __builtin_trap();
  std::string again;
  if (!pif::SerializeRti(image, &again).ok()) return 0;  // e.g. a comment we cannot write back
  pif::RtiHshImage back;
  if (!pif::ParseRti(again, "again.rti", &back).ok()) __builtin_trap();
  if (back.width() != image.width() || back.height() != image.height()) __builtin_trap();
  return 0;
}
