#pragma once
// CRC-32 (IEEE 802.3 / PNG / zlib polynomial 0xEDB88320, reflected, init and final xor 0xFFFFFFFF),
// table-driven. Check value: Crc32("123456789") == 0xCBF43926.

#include <cstddef>
#include <cstdint>

namespace pif {

// Continues a CRC over `size` bytes; start with crc = 0 (Crc32(a+b) == Crc32(b, Crc32(a))).
uint32_t Crc32(const void* data, size_t size, uint32_t crc = 0);

}  // namespace pif
