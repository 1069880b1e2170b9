// The safe .pif parser: every length, count and index is checked before it is used, allocations are
// bounded by the file's size and fixed limits, and a bad file gives one message naming the chunk.
#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <tuple>

#include "pif/io/atomic_file.h"
#include "pif/io/crc32.h"
#include "pif/io/pif_bytes.h"
#include "pif/io/pif_file.h"
#include "pif/io/pif_tile_coding.h"
#include "pif/util/parallel_for.h"

namespace pif {
namespace {

constexpr char kSignature[8] = {'\x89', 'P', 'I', 'F', '\r', '\n', '\x1a', '\n'};
constexpr int kMaxSide = 65535;
constexpr int64_t kMaxPixels = int64_t{1} << 27;
constexpr int kMaxChannels = 4;
constexpr int kMaxLmax = 15;
constexpr int kMaxTileBlocks = 64;
constexpr int64_t kMaxValues = int64_t{1} << 31;
constexpr int64_t kMaxValuesPerFileByte = 1 << 14;
constexpr uint32_t kMaxChunkBytes = 1u << 30;
constexpr size_t kHeadBytes = 24;
constexpr size_t kIndexEntryBytes = 14;
constexpr float kMaxCoeffMatrixEntry = 1e12f;  // finite; whitening gains are ~1e2 in practice
constexpr double kOrthonormalTol = 1e-4;       // float32 eigenvectors are orthonormal to ~1e-7

// A chunk found by the scan, with its payload.
struct Chunk {
  PifChunkInfo info;
  std::string_view payload;
  int number = 0;  // position in the file, 0 = first chunk
};

// Builds the one-line error of chunk `c`.
Status ChunkError(const std::string& name, const Chunk& c, const std::string& what) {
  return Status::InvalidInput("'" + name + "': chunk #" + std::to_string(c.number) + " '" +
                              c.info.type + "' at byte " + std::to_string(c.info.offset) + ": " +
                              what + " (the file is damaged; re-export it)");
}

Status FileError(const std::string& name, const std::string& what) {
  return Status::InvalidInput("'" + name + "': " + what + " (the file is damaged or not a .pif)");
}

// Parses one chunk at `pos`; on success advances pos.
Status ReadChunk(std::string_view bytes, const std::string& name, size_t* pos, int number,
                 Chunk* c) {
  c->number = number;
  c->info.offset = *pos;
  c->info.type = "?";
  bytes::Reader r(bytes.substr(*pos));
  std::string_view type;
  uint32_t length = 0;
  if (!r.Raw(4, &type) || !r.U32(&length))
    return FileError(name, "truncated chunk header at byte " + std::to_string(*pos));
  for (char ch : type)
    if (!std::isalpha(static_cast<unsigned char>(ch)))
      return FileError(name, "no chunk type at byte " + std::to_string(*pos));
  c->info.type = std::string(type);
  c->info.length = length;
  uint32_t crc = 0;
  if (length > kMaxChunkBytes || !r.Raw(length, &c->payload) || !r.U32(&crc))
    return ChunkError(name, *c,
                      "truncated: needs " + std::to_string(uint64_t{length} + 12) + " bytes, " +
                          std::to_string(bytes.size() - *pos) + " left");
  if (crc != Crc32(c->payload.data(), c->payload.size(), Crc32(type.data(), 4)))
    return ChunkError(name, *c, "CRC32 mismatch");
  if (c->info.type == "TILE") {
    bytes::Reader t(c->payload);
    uint16_t map, tx, ty;
    if (!t.U16(&map) || !t.U16(&tx) || !t.U16(&ty))
      return ChunkError(name, *c, "payload shorter than its 8-byte tile header");
    c->info.map = map, c->info.tile_x = tx, c->info.tile_y = ty;
  }
  *pos += r.pos();
  return Status::Ok();
}

// Splits the file into CRC-checked chunks, up to and including IEND.
Status ScanChunks(std::string_view bytes, const std::string& name, std::vector<Chunk>* chunks) {
  if (bytes.size() < sizeof(kSignature) ||
      bytes.substr(0, sizeof(kSignature)) != std::string_view(kSignature, sizeof(kSignature)))
    return Status::InvalidInput("'" + name + "': not a .pif file (bad signature)");
  size_t pos = sizeof(kSignature);
  while (true) {
    if (pos == bytes.size()) return FileError(name, "missing IEND chunk: the file is truncated");
    Chunk c;
    Status s = ReadChunk(bytes, name, &pos, static_cast<int>(chunks->size()), &c);
    if (!s.ok()) return s;
    chunks->push_back(c);
    if (c.info.type == "IEND") break;
  }
  if (pos != bytes.size())
    return FileError(name, std::to_string(bytes.size() - pos) + " bytes after the IEND chunk");
  return Status::Ok();
}

// Decodes and checks HEAD.
Status ParseHead(const std::string& name, const Chunk& c, PifHeader* h) {
  bytes::Reader r(c.payload);
  uint16_t vmaj, vmin, channels, lmax, block, tile_blocks;
  uint32_t width, height;
  uint8_t basis, frame, colour, units;
  if (c.payload.size() < kHeadBytes) return ChunkError(name, c, "shorter than 24 bytes");
  r.U16(&vmaj), r.U16(&vmin), r.U32(&width), r.U32(&height), r.U16(&channels), r.U16(&lmax);
  r.U8(&basis), r.U8(&frame), r.U8(&colour), r.U8(&units), r.U16(&block), r.U16(&tile_blocks);
  if (vmaj != kPifVersionMajor)
    return ChunkError(name, c, "format version " + std::to_string(vmaj) + " is not supported");
  if (width < 1 || height < 1 || width > kMaxSide || height > kMaxSide ||
      int64_t{width} * height > kMaxPixels)
    return ChunkError(name, c, "image size outside 1..65535 px per side or 2^27 px");
  if (channels < 1 || channels > kMaxChannels) return ChunkError(name, c, "channels not in 1..4");
  if (lmax > kMaxLmax) return ChunkError(name, c, "lmax above 15");
  if (block != 8) return ChunkError(name, c, "DCT block size is not 8");
  if (tile_blocks < 1 || tile_blocks > kMaxTileBlocks)
    return ChunkError(name, c, "tile size not in 1..64 blocks");
  if (basis < 1 || basis > 2 || frame < 1 || frame > 3 || colour < 1 || colour > 5 || units < 1 ||
      units > 2)
    return ChunkError(name, c, "unknown basis, light frame, colour space or units code");
  *h = PifHeader{int(width),
                 int(height),
                 channels,
                 lmax,
                 PifBasis(basis),
                 PifLightFrame(frame),
                 PifColourSpace(colour),
                 PifUnits(units),
                 tile_blocks,
                 vmaj,
                 vmin};
  return Status::Ok();
}

Status ParseCode(const std::string& name, const Chunk& c, PifDataset* ds) {
  bytes::Reader r(c.payload);
  uint32_t count = 0;
  if (!r.U32(&count) || count != static_cast<uint32_t>(ds->maps.map_count()))
    return ChunkError(name, c, "map count differs from channels * (lmax+1)^2");
  uint32_t colour = 0;
  const uint32_t channels = ds->maps.channels;
  if (!r.U32(&colour) || (colour != 0 && colour != channels * channels))
    return ChunkError(name, c, "colour matrix size is neither 0 nor channels^2");
  ds->maps.colour_matrix.resize(colour);
  for (float& m : ds->maps.colour_matrix)
    if (!r.F32(&m) || !(std::abs(m) <= 1.001f))
      return ChunkError(name, c, "colour matrix entry missing or not in [-1, 1]");
  // Orthonormal within float rounding: the decoder's M^T must invert M without amplifying error.
  const std::vector<float>& m = ds->maps.colour_matrix;
  for (uint32_t a = 0; colour && a < channels; ++a)
    for (uint32_t b = 0; b < channels; ++b) {
      double dot = 0;
      for (uint32_t k = 0; k < channels; ++k)
        dot += double(m[a * channels + k]) * m[b * channels + k];
      if (std::abs(dot - (a == b)) > kOrthonormalTol)
        return ChunkError(name, c, "colour matrix is not orthonormal");
    }
  uint32_t coeff = 0;
  const uint32_t k = ShCount(ds->maps.lmax);
  if (!r.U32(&coeff) || (coeff != 0 && coeff != k * k))
    return ChunkError(name, c, "coefficient matrix size is neither 0 nor K^2");
  ds->maps.coeff_matrix.resize(coeff);
  for (float& v : ds->maps.coeff_matrix)
    if (!r.F32(&v) || !(std::abs(v) <= kMaxCoeffMatrixEntry))
      return ChunkError(name, c, "coefficient matrix entry missing or not finite");
  ds->maps.steps.resize(count);
  for (float& s : ds->maps.steps)
    if (!r.F32(&s) || !(s > 0.0f) || !(s < 1e30f))
      return ChunkError(name, c, "missing or non-positive quantisation step");
  ds->encoder_json = std::string(r.rest());
  if (!ds->encoder_json.empty() && !nlohmann::json::accept(ds->encoder_json))
    return ChunkError(name, c, "encoder report is not valid JSON");
  return Status::Ok();
}

Status ParseMask(const std::string& name, const Chunk& c, size_t pixels, PixelMask* mask) {
  std::string raw;
  const std::string err = ZstdDecompressExact(c.payload, pixels, &raw);
  if (!err.empty()) return ChunkError(name, c, err);
  mask->resize(pixels);
  for (size_t i = 0; i < pixels; ++i) {
    if (static_cast<uint8_t>(raw[i]) > 1) return ChunkError(name, c, "mask value not 0 or 1");
    (*mask)[i] = static_cast<uint8_t>(raw[i]);
  }
  return Status::Ok();
}

Status ParseDepth(const std::string& name, const Chunk& c, size_t pixels, std::vector<float>* d) {
  std::string raw;
  const std::string err = ZstdDecompressExact(c.payload, pixels * 4, &raw);
  if (!err.empty()) return ChunkError(name, c, err);
  bytes::Reader r(raw);
  d->resize(pixels);
  for (float& v : *d) r.F32(&v);
  return Status::Ok();
}

// Checks that INDX lists exactly the TILE chunks, at their offsets.
Status ParseIndex(const std::string& name, const Chunk& c, const std::vector<Chunk>& tiles) {
  bytes::Reader r(c.payload);
  uint32_t count = 0;
  if (!r.U32(&count) || count != tiles.size() || r.remaining() != count * kIndexEntryBytes)
    return ChunkError(name, c, "entry count differs from the TILE chunks");
  for (const Chunk& t : tiles) {
    uint64_t offset = 0;
    uint16_t map = 0, tx = 0, ty = 0;
    r.U64(&offset), r.U16(&map), r.U16(&tx), r.U16(&ty);
    if (offset != t.info.offset || map != t.info.map || tx != t.info.tile_x || ty != t.info.tile_y)
      return ChunkError(name, c, "entry does not match TILE chunk #" + std::to_string(t.number));
  }
  return Status::Ok();
}

// The ORDR chunk: one order per 8x8 block, none above the header's lmax.
Status ParseOrders(const std::string& name, const Chunk& c, QuantisedMaps* q) {
  std::string raw;
  const std::string err = ZstdDecompressExact(c.payload, q->block_count(), &raw);
  if (!err.empty()) return ChunkError(name, c, err);
  q->block_lmax.assign(raw.begin(), raw.end());
  for (uint8_t l : q->block_lmax)
    if (l > q->lmax) return ChunkError(name, c, "a block order exceeds the header's lmax");
  if (!q->coeff_matrix.empty()) {  // per-block orders need an upper-triangular decode matrix
    const int k = ShCount(q->lmax);
    for (int r = 1; r < k; ++r)
      for (int col = 0; col < r; ++col)
        if (q->coeff_matrix[static_cast<size_t>(r) * k + col] != 0.0f)
          return ChunkError(name, c, "per-block orders with a coefficient matrix that mixes bands");
  }
  return Status::Ok();
}

// Decodes one TILE chunk into the dataset's maps.
Status DecodeTileChunk(const std::string& name, const Chunk& c, PifDataset* ds) {
  const std::vector<int> blocks =
      TileCodedBlocks(ds->maps, ds->header.tile_blocks, c.info.tile_x, c.info.tile_y, c.info.map);
  std::vector<int32_t> values;
  const std::string err = DecodeTile(c.payload.substr(8), blocks.size(), &values);
  if (!err.empty()) return ChunkError(name, c, err);
  std::vector<int32_t>& map = ds->maps.maps[c.info.map];
  for (size_t j = 0; j < blocks.size(); ++j)
    std::copy_n(values.begin() + j * 64, 64, map.begin() + static_cast<size_t>(blocks[j]) * 64);
  return Status::Ok();
}

// Coded-block flags from the mask (every block when there is none).
void SetCodedBlocks(PifDataset* ds) {
  QuantisedMaps& q = ds->maps;
  q.coded_blocks.assign(q.block_count(), ds->mask.empty() ? 1 : 0);
  if (ds->mask.empty()) return;
  for (int y = 0; y < q.height; ++y)
    for (int x = 0; x < q.width; ++x)
      if (ds->mask[static_cast<size_t>(y) * q.width + x])
        q.coded_blocks[(y / 8) * q.blocks_x() + x / 8] = 1;
}

// Everything of a parse except the tile payloads: header, singletons, tile set and index.
Status ParseStructure(std::string_view bytes, const std::string& name,
                      const std::vector<Chunk>& chunks, PifDataset* ds, std::vector<Chunk>* tiles) {
  if (chunks.front().info.type != "HEAD")
    return ChunkError(name, chunks.front(), "HEAD must be first");
  Status s = ParseHead(name, chunks.front(), &ds->header);
  if (!s.ok()) return s;
  const PifHeader& h = ds->header;
  QuantisedMaps& q = ds->maps;
  q.width = h.width, q.height = h.height, q.channels = h.channels, q.lmax = h.lmax;
  const int64_t values = int64_t{q.map_count()} * q.block_count() * 64;
  if (values > kMaxValues || values > int64_t(bytes.size()) * kMaxValuesPerFileByte)
    return ChunkError(name, chunks.front(), "declares more maps than a file this size can hold");
  const size_t pixels = static_cast<size_t>(h.width) * h.height;
  std::map<std::string, const Chunk*> single;
  std::set<std::tuple<int, int, int>> seen;
  for (size_t i = 1; i + 1 < chunks.size(); ++i) {
    const Chunk& c = chunks[i];
    if (c.info.type == "TILE") {
      if (c.info.map >= q.map_count() || c.info.tile_x >= h.tiles_x() ||
          c.info.tile_y >= h.tiles_y())
        return ChunkError(name, c, "map or tile index out of range");
      if (!seen.insert({c.info.map, c.info.tile_x, c.info.tile_y}).second)
        return ChunkError(name, c, "duplicate tile");
      tiles->push_back(c);
    } else if (c.info.type == "CODE" || c.info.type == "MASK" || c.info.type == "DPTH" ||
               c.info.type == "META" || c.info.type == "INDX" || c.info.type == "ORDR") {
      if (!single.emplace(c.info.type, &c).second) return ChunkError(name, c, "duplicate chunk");
    } else if (!std::islower(static_cast<unsigned char>(c.info.type[0]))) {
      return ChunkError(name, c, "unknown critical chunk type");  // lower-case: ancillary, skipped
    }
  }
  if (!single.count("CODE")) return FileError(name, "missing CODE chunk");
  if (!single.count("INDX")) return FileError(name, "missing INDX chunk");
  if (tiles->size() != static_cast<size_t>(q.map_count()) * h.tiles_x() * h.tiles_y())
    return FileError(name, "TILE chunks missing: " + std::to_string(tiles->size()) + " of " +
                               std::to_string(q.map_count() * h.tiles_x() * h.tiles_y()));
  if (!(s = ParseCode(name, *single["CODE"], ds)).ok()) return s;
  if (single.count("ORDR") && !(s = ParseOrders(name, *single["ORDR"], &ds->maps)).ok()) return s;
  if (single.count("MASK") && !(s = ParseMask(name, *single["MASK"], pixels, &ds->mask)).ok())
    return s;
  if (single.count("DPTH") && !(s = ParseDepth(name, *single["DPTH"], pixels, &ds->depth_m)).ok())
    return s;
  if (single.count("META")) {
    ds->metadata_json = std::string(single["META"]->payload);
    if (!nlohmann::json::accept(ds->metadata_json))
      return ChunkError(name, *single["META"], "metadata is not valid JSON");
  }
  if (!(s = ParseIndex(name, *single["INDX"], *tiles)).ok()) return s;
  SetCodedBlocks(ds);
  return Status::Ok();
}

// Decodes the tiles of every map at one tile position straight into the float maps: their nonzero
// values, sorted by block (stably: map, then zig-zag order), through the block decoder.
Status DecodeTilePosition(const std::string& name, const PifDataset& ds,
                          const std::vector<const Chunk*>& by_map, const BlockDecoder& decoder,
                          ShMaps* maps) {
  const QuantisedMaps& q = ds.maps;
  const std::vector<int> blocks =
      TileCodedBlocks(q, ds.header.tile_blocks, by_map[0]->info.tile_x, by_map[0]->info.tile_y);
  std::string symbols;
  std::vector<TileValue> nonzero;
  std::vector<uint32_t> carrying;  // per map: index into `blocks` of each block carrying it
  for (int p = 0; p < q.map_count(); ++p) {
    carrying.clear();
    for (size_t j = 0; j < blocks.size(); ++j)
      if (CarriesMap(q, blocks[j], p)) carrying.push_back(static_cast<uint32_t>(j));
    const size_t first = nonzero.size();
    const std::string err =
        DecodeTileNonzero(by_map[p]->payload.substr(8), carrying.size(), p, &symbols, &nonzero);
    if (!err.empty()) return ChunkError(name, *by_map[p], err);
    if (carrying.size() != blocks.size())
      for (size_t i = first; i < nonzero.size(); ++i) nonzero[i].block = carrying[nonzero[i].block];
  }
  std::vector<size_t> start(blocks.size() + 1, 0);
  for (const TileValue& v : nonzero) ++start[v.block + 1];
  for (size_t j = 0; j < blocks.size(); ++j) start[j + 1] += start[j];
  std::vector<size_t> next(start.begin(), start.end() - 1);
  std::vector<BlockValue> sorted(nonzero.size());
  for (const TileValue& v : nonzero) sorted[next[v.block]++] = {v.map, v.zigzag, v.value};
  for (size_t j = 0; j < blocks.size(); ++j)
    decoder.Decode(blocks[j] % q.blocks_x(), blocks[j] / q.blocks_x(), sorted.data() + start[j],
                   start[j + 1] - start[j], maps);
  return Status::Ok();
}

}  // namespace

Status ParseAndDecodePif(std::string_view bytes, const std::string& name, PifDataset* head,
                         ShMaps* maps, int threads) {
  std::vector<Chunk> chunks;
  Status s = ScanChunks(bytes, name, &chunks);
  if (!s.ok()) return s;
  PifDataset ds;
  std::vector<Chunk> tiles;
  if (!(s = ParseStructure(bytes, name, chunks, &ds, &tiles)).ok()) return s;
  const int positions = ds.header.tiles_x() * ds.header.tiles_y();
  std::vector<std::vector<const Chunk*>> by_position(
      positions, std::vector<const Chunk*>(ds.maps.map_count()));
  for (const Chunk& t : tiles)
    by_position[t.info.tile_y * ds.header.tiles_x() + t.info.tile_x][t.info.map] = &t;
  const BlockDecoder decoder(ds.maps, ds.mask.empty() ? nullptr : &ds.mask);
  ShMaps out(ds.header.width, ds.header.height, ds.header.channels, ds.header.lmax);
  std::vector<Status> results(positions);
  ParallelFor(positions, threads, [&](int i) {
    results[i] = DecodeTilePosition(name, ds, by_position[i], decoder, &out);
  });
  for (const Status& r : results)
    if (!r.ok()) return r;
  out.basis =
      ds.header.basis == PifBasis::kHemisphereSh ? ShBasisKind::kHemisphereSh : ShBasisKind::kSh;
  *head = std::move(ds);
  *maps = std::move(out);
  return Status::Ok();
}

Status ParsePif(std::string_view bytes, const std::string& name, PifDataset* out,
                std::vector<PifChunkInfo>* chunk_infos, int threads) {
  std::vector<Chunk> chunks;
  Status s = ScanChunks(bytes, name, &chunks);
  if (!s.ok()) return s;
  if (chunk_infos) {
    chunk_infos->clear();
    for (const Chunk& c : chunks) chunk_infos->push_back(c.info);
  }
  PifDataset ds;
  std::vector<Chunk> tiles;
  if (!(s = ParseStructure(bytes, name, chunks, &ds, &tiles)).ok()) return s;
  ds.maps.maps.assign(ds.maps.map_count(),
                      std::vector<int32_t>(static_cast<size_t>(ds.maps.block_count()) * 64, 0));
  std::vector<Status> results(tiles.size());
  ParallelFor(static_cast<int>(tiles.size()), threads,
              [&](int i) { results[i] = DecodeTileChunk(name, tiles[i], &ds); });
  for (const Status& r : results)
    if (!r.ok()) return r;
  *out = std::move(ds);
  return Status::Ok();
}

Status ReadPifFile(const std::string& path, PifDataset* out, std::vector<PifChunkInfo>* chunks,
                   int threads) {
  std::string bytes;
  Status s = ReadFile(path, &bytes);
  if (!s.ok()) return s;
  return ParsePif(bytes, path, out, chunks, threads);
}

Status ReadAndDecodePifFile(const std::string& path, PifDataset* head, ShMaps* maps, int threads) {
  std::string bytes;
  if (Status s = ReadFile(path, &bytes); !s.ok()) return s;
  return ParseAndDecodePif(bytes, path, head, maps, threads);
}

Status ReadPifTile(std::string_view bytes, const std::string& name, const PifDataset& head,
                   const PifChunkInfo& tile, std::vector<int32_t>* values) {
  if (tile.offset >= bytes.size()) return FileError(name, "tile offset beyond the end of the file");
  size_t pos = tile.offset;
  Chunk c;
  Status s = ReadChunk(bytes, name, &pos, 0, &c);
  if (!s.ok()) return s;
  if (c.info.type != "TILE" || c.info.map != tile.map || c.info.tile_x != tile.tile_x ||
      c.info.tile_y != tile.tile_y)
    return ChunkError(name, c, "is not the TILE chunk the index names");
  if (tile.map < 0 || tile.map >= head.maps.map_count() || tile.tile_x >= head.header.tiles_x() ||
      tile.tile_y >= head.header.tiles_y() ||
      head.maps.coded_blocks.size() != static_cast<size_t>(head.maps.block_count()))
    return ChunkError(name, c, "map or tile index out of range");
  const std::vector<int> blocks =
      TileCodedBlocks(head.maps, head.header.tile_blocks, tile.tile_x, tile.tile_y, tile.map);
  const std::string err = DecodeTile(c.payload.substr(8), blocks.size(), values);
  if (!err.empty()) return ChunkError(name, c, err);
  return Status::Ok();
}

}  // namespace pif
