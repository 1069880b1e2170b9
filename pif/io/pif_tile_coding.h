#pragma once
// Entropy coding of one map tile of quantised DCT values (internal to pif_io): the coded blocks of
// the tile in raster order, values in frequency-major order (all blocks' zig-zag index 0, then 1,
// ...), the DC delta-coded from block to block, each value zig-zag-mapped to unsigned and written
// as a LEB128 varint, the whole compressed as one zstd frame.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "pif/codec.h"

namespace pif {

// Geometry of one tile: the block indices (into the map's block raster) of its coded blocks;
// with map >= 0 only those that carry that map (CarriesMap: a per-block order may drop it).
std::vector<int> TileCodedBlocks(const QuantisedMaps& q, int tile_blocks, int tile_x, int tile_y,
                                 int map = -1);

// Compresses the values of map `map` at `blocks` into a zstd frame.
std::string EncodeTile(const QuantisedMaps& q, int map, const std::vector<int>& blocks,
                       int zstd_level);

// Decodes a zstd frame into blocks.size() * 64 values (tile order: block, then zig-zag index).
// Returns "" on success or what is wrong (size, varint, range) in one phrase.
std::string DecodeTile(std::string_view frame, size_t block_count, std::vector<int32_t>* values);

// A nonzero value of a tile: its map, block (index into the tile's coded blocks), zig-zag index.
struct TileValue {
  uint32_t block = 0;
  uint16_t map = 0;
  uint8_t zigzag = 0;
  int32_t value = 0;
};

// Decodes a zstd frame of map `map` as DecodeTile does, appending only its nonzero values
// (frequency-major order) to *nonzero; *symbols is a buffer the caller may reuse.
std::string DecodeTileNonzero(std::string_view frame, size_t block_count, int map,
                              std::string* symbols, std::vector<TileValue>* nonzero);

// zstd helpers: compress; decompress a frame whose declared content size must be exactly
// `expected` bytes (returns "" or the problem).
std::string ZstdCompress(std::string_view in, int level);
std::string ZstdDecompressExact(std::string_view frame, size_t expected, std::string* out);

}  // namespace pif
