// libFuzzer target of the .pif reader: any input must parse to a dataset or to one error Status,
// never crash, hang or allocate without bound; a parsed dataset must also decode, and the fused
// reader (ParseAndDecodePif) must accept exactly what ParsePif accepts. Each input is
// tried twice: as it is (the CRC checks reject most mutations) and with every chunk's CRC32 made
// valid, so the fuzzer reaches the structure, zstd and varint checks behind the CRCs.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "pif/io/crc32.h"
#include "pif/io/pif_file.h"

namespace {

// Both readers: ParsePif then DecodePifMaps, and the fused ParseAndDecodePif (which must agree on
// whether the input is a dataset).
void ParseAndDecode(std::string_view bytes) {
  pif::PifDataset ds;
  const bool parsed = pif::ParsePif(bytes, "fuzz.pif", &ds, nullptr, 1).ok();
  if (parsed) {
    const pif::ShMaps maps = pif::DecodePifMaps(ds, 1);
    (void)maps;
  }
  pif::PifDataset head;
  pif::ShMaps fused;
  if (pif::ParseAndDecodePif(bytes, "fuzz.pif", &head, &fused, 1).ok() != parsed) __builtin_trap();
}

uint32_t Le32(const std::string& s, size_t pos) {
  uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= uint32_t(static_cast<unsigned char>(s[pos + i])) << (8 * i);
  return v;
}

// Rewrites the CRC of every complete chunk after the 8-byte signature.
std::string FixCrcs(std::string s) {
  size_t pos = 8;
  while (pos + 12 <= s.size()) {
    const uint32_t length = Le32(s, pos + 4);
    if (length > s.size() - pos - 12) break;
    const uint32_t crc = pif::Crc32(s.data() + pos + 8, length, pif::Crc32(s.data() + pos, 4));
    for (int i = 0; i < 4; ++i) s[pos + 8 + length + i] = static_cast<char>(crc >> (8 * i));
    pos += 12 + size_t{length};
  }
  return s;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  ParseAndDecode(bytes);
  ParseAndDecode(FixCrcs(bytes));
  return 0;
}
