#include "pif/io/pif_tile_coding.h"

#include <zstd.h>

#include <algorithm>
#include <cstring>
#include <memory>
#include <stdexcept>

namespace pif {
namespace {

constexpr int64_t kMaxAbsValue = 1 << 30;  // the codec's quantum clamp (pif/codec.cc)
constexpr size_t kMaxVarintBytes = 5;      // a 32-bit value in LEB128

void PutVarint(uint32_t v, std::string* out) {
  while (v >= 0x80) {
    out->push_back(static_cast<char>((v & 0x7F) | 0x80));
    v >>= 7;
  }
  out->push_back(static_cast<char>(v));
}

uint32_t ZigZag(int64_t v) { return static_cast<uint32_t>(v < 0 ? -2 * v - 1 : 2 * v); }
int64_t UnZigZag(uint32_t u) { return (u & 1) ? -static_cast<int64_t>(u >> 1) - 1 : u >> 1; }

// The decoder context of this thread, made once (ZSTD_decompress would make one per frame).
ZSTD_DCtx* ThreadContext() {
  thread_local const std::unique_ptr<ZSTD_DCtx, size_t (*)(ZSTD_DCtx*)> ctx(ZSTD_createDCtx(),
                                                                            ZSTD_freeDCtx);
  return ctx.get();
}

// Checks a tile frame's declared size against its block count and decompresses it.
std::string DecompressTile(std::string_view frame, size_t block_count, std::string* symbols) {
  const size_t count = block_count * 64;
  const unsigned long long declared = ZSTD_getFrameContentSize(frame.data(), frame.size());
  if (declared == ZSTD_CONTENTSIZE_ERROR) return "not a zstd frame";
  if (declared == ZSTD_CONTENTSIZE_UNKNOWN) return "zstd frame without a content size";
  if (declared < count || declared > count * kMaxVarintBytes)
    return "zstd content size " + std::to_string(declared) + " does not fit " +
           std::to_string(count) + " values";
  return ZstdDecompressExact(frame, static_cast<size_t>(declared), symbols);
}

// Parses the varints of a tile (frequency-major, DC delta-coded), calling put(block, zig-zag
// index, value) for each nonzero value. Runs of 8 zero bytes outside the DC are 8 zeros at once.
template <typename Put>
std::string DecodeSymbols(std::string_view symbols, size_t block_count, Put&& put) {
  const auto* s = reinterpret_cast<const unsigned char*>(symbols.data());
  const size_t n = symbols.size();
  size_t pos = 0;
  for (size_t f = 0; f < 64; ++f) {
    int64_t prev_dc = 0;
    for (size_t b = 0; b < block_count;) {
      uint64_t word = 1;
      if (f != 0 && b + 8 <= block_count && pos + 8 <= n) std::memcpy(&word, s + pos, 8);
      if (word == 0) {
        pos += 8, b += 8;
        continue;
      }
      uint32_t u = 0;
      for (int shift = 0;; shift += 7) {
        if (pos >= n) return "symbols end early";
        const unsigned byte = s[pos++];
        if (shift == 28 && byte > 0x0F) return "varint overflows 32 bits";
        u |= static_cast<uint32_t>(byte & 0x7F) << shift;
        if (!(byte & 0x80)) break;
      }
      int64_t v = UnZigZag(u);
      if (f == 0) v += prev_dc, prev_dc = v;
      if (std::abs(v) > kMaxAbsValue) return "quantised value out of range";
      if (v != 0) put(b, f, static_cast<int32_t>(v));
      ++b;
    }
  }
  if (pos != n) return "trailing bytes after the last value";
  return "";
}

}  // namespace

std::vector<int> TileCodedBlocks(const QuantisedMaps& q, int tile_blocks, int tile_x, int tile_y,
                                 int map) {
  std::vector<int> blocks;
  const int y1 = std::min(q.blocks_y(), (tile_y + 1) * tile_blocks);
  const int x1 = std::min(q.blocks_x(), (tile_x + 1) * tile_blocks);
  for (int by = tile_y * tile_blocks; by < y1; ++by)
    for (int bx = tile_x * tile_blocks; bx < x1; ++bx) {
      const int b = by * q.blocks_x() + bx;
      if (map < 0 ? q.coded_blocks[b] != 0 : CarriesMap(q, b, map)) blocks.push_back(b);
    }
  return blocks;
}

std::string EncodeTile(const QuantisedMaps& q, int map, const std::vector<int>& blocks,
                       int zstd_level) {
  std::string symbols;
  symbols.reserve(blocks.size() * 64 * 2);
  const std::vector<int32_t>& values = q.maps[map];
  for (int f = 0; f < 64; ++f) {
    int64_t prev_dc = 0;
    for (int b : blocks) {
      const int64_t v = values[static_cast<size_t>(b) * 64 + f];
      if (std::abs(v) > kMaxAbsValue) throw std::invalid_argument("pif: quantised value too large");
      PutVarint(ZigZag(f == 0 ? v - prev_dc : v), &symbols);
      if (f == 0) prev_dc = v;
    }
  }
  return ZstdCompress(symbols, zstd_level);
}

std::string DecodeTile(std::string_view frame, size_t block_count, std::vector<int32_t>* values) {
  std::string symbols;
  std::string err = DecompressTile(frame, block_count, &symbols);
  if (!err.empty()) return err;
  values->assign(block_count * 64, 0);
  return DecodeSymbols(symbols, block_count,
                       [&](size_t b, size_t f, int32_t v) { (*values)[b * 64 + f] = v; });
}

std::string DecodeTileNonzero(std::string_view frame, size_t block_count, int map,
                              std::string* symbols, std::vector<TileValue>* nonzero) {
  std::string err = DecompressTile(frame, block_count, symbols);
  if (!err.empty()) return err;
  return DecodeSymbols(*symbols, block_count, [&](size_t b, size_t f, int32_t v) {
    nonzero->push_back(
        {static_cast<uint32_t>(b), static_cast<uint16_t>(map), static_cast<uint8_t>(f), v});
  });
}

std::string ZstdCompress(std::string_view in, int level) {
  std::string out(ZSTD_compressBound(in.size()), '\0');
  const size_t n = ZSTD_compress(out.data(), out.size(), in.data(), in.size(), level);
  if (ZSTD_isError(n)) throw std::runtime_error(std::string("zstd: ") + ZSTD_getErrorName(n));
  out.resize(n);
  return out;
}

std::string ZstdDecompressExact(std::string_view frame, size_t expected, std::string* out) {
  const unsigned long long declared = ZSTD_getFrameContentSize(frame.data(), frame.size());
  if (declared == ZSTD_CONTENTSIZE_ERROR) return "not a zstd frame";
  if (declared != expected) return "zstd content size differs from the expected size";
  const size_t frame_size = ZSTD_findFrameCompressedSize(frame.data(), frame.size());
  if (ZSTD_isError(frame_size) || frame_size != frame.size())
    return "zstd frame truncated or followed by extra bytes";
  out->resize(expected);
  const size_t n =
      ZSTD_decompressDCtx(ThreadContext(), out->data(), out->size(), frame.data(), frame.size());
  if (ZSTD_isError(n)) return std::string("zstd: ") + ZSTD_getErrorName(n);
  if (n != expected) return "zstd frame decodes to fewer bytes than declared";
  return "";
}

}  // namespace pif
