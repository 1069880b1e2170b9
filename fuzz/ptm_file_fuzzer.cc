// libFuzzer target for the LRGB `.ptm` reader: any bytes must parse or fail with a status, never
// crash or allocate beyond the file size; what parses must write and parse again to the same size.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "pif/io/ptm_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  pif::PtmLrgbImage image;
  if (!pif::ParsePtm(bytes, "fuzz.ptm", &image).ok()) return 0;
  if (static_cast<size_t>(image.width()) * image.height() * 9 > size) __builtin_trap();
  std::string again;
  if (!pif::SerializePtm(image, &again).ok())
    return 0;  // e.g. coefficients beyond the writer's range
  pif::PtmLrgbImage back;
  if (!pif::ParsePtm(again, "again.ptm", &back).ok()) __builtin_trap();
  if (back.width() != image.width() || back.height() != image.height()) __builtin_trap();
  return 0;
}
