// The .pif container: writer, safe parser and random access (format: docs/pif-format.md).
#include "pif/io/pif_file.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "pif/io/atomic_file.h"
#include "pif/io/crc32.h"
#include "pif/io/pif_bytes.h"
#include "pif/io/pif_tile_coding.h"
#include "pif/util/parallel_for.h"

namespace pif {
namespace {

constexpr char kSignature[8] = {'\x89', 'P', 'I', 'F', '\r', '\n', '\x1a', '\n'};
constexpr int kMaxSide = 65535;  // px, the u16-free sanity bound of HEAD
constexpr int kMaxChannels = 4;
constexpr int kMaxLmax = 15;        // 256 coefficients per channel
constexpr int kMaxTileBlocks = 64;  // 512 px tiles
constexpr uint32_t kMaxChunkBytes = 1u << 30;
constexpr size_t kHeadBytes = 24;

// Writes one chunk: type, length, payload, CRC32 of type and payload.
void PutChunk(const char* type, std::string_view payload, std::string* out) {
  bytes::Writer w(out);
  if (payload.size() > kMaxChunkBytes) throw std::invalid_argument("pif: chunk too large");
  w.Raw(std::string_view(type, 4));
  w.U32(static_cast<uint32_t>(payload.size()));
  w.Raw(payload);
  w.U32(Crc32(payload.data(), payload.size(), Crc32(type, 4)));
}

// HEAD payload; minor version 1 when the file has per-block orders (the ORDR chunk).
std::string HeadPayload(const PifHeader& h, bool has_orders) {
  std::string p;
  bytes::Writer w(&p);
  w.U16(kPifVersionMajor), w.U16(has_orders ? kPifVersionMinorOrders : kPifVersionMinor);
  w.U32(h.width), w.U32(h.height);
  w.U16(h.channels), w.U16(h.lmax);
  w.U8(static_cast<uint8_t>(h.basis)), w.U8(static_cast<uint8_t>(h.light_frame));
  w.U8(static_cast<uint8_t>(h.colour_space)), w.U8(static_cast<uint8_t>(h.units));
  w.U16(8), w.U16(h.tile_blocks);  // DCT block side, tile side in blocks
  return p;
}

// Coded-block flags from a pixel mask (a block is coded if any of its pixels is scene).
std::vector<uint8_t> CodedBlocks(int width, int height, const PixelMask& mask) {
  const int bx = (width + 7) / 8, by = (height + 7) / 8;
  std::vector<uint8_t> coded(static_cast<size_t>(bx) * by, mask.empty() ? 1 : 0);
  if (!mask.empty())
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x)
        if (mask[static_cast<size_t>(y) * width + x]) coded[(y / 8) * bx + x / 8] = 1;
  return coded;
}

// All TILE chunks of the maps, in map-major, tile raster order.
std::vector<std::string> TileChunks(const QuantisedMaps& q, int tile_blocks,
                                    const PifWriteOptions& opt) {
  const int tx = (q.blocks_x() + tile_blocks - 1) / tile_blocks;
  const int ty = (q.blocks_y() + tile_blocks - 1) / tile_blocks;
  const int tiles = tx * ty;
  std::vector<std::string> chunks(static_cast<size_t>(q.map_count()) * tiles);
  ParallelFor(static_cast<int>(chunks.size()), opt.threads, [&](int i) {
    const int map = i / tiles, t = i % tiles;
    std::string payload;
    bytes::Writer w(&payload);
    w.U16(map), w.U16(t % tx), w.U16(t / tx), w.U16(0);
    w.Raw(EncodeTile(q, map, TileCodedBlocks(q, tile_blocks, t % tx, t / tx, map), opt.zstd_level));
    PutChunk("TILE", payload, &chunks[i]);
  });
  return chunks;
}

// The ORDR chunk: the per-block orders, one byte per 8x8 block in raster order, zstd-compressed.
std::string OrderPayload(const QuantisedMaps& q, int zstd_level) {
  return ZstdCompress(
      std::string_view(reinterpret_cast<const char*>(q.block_lmax.data()), q.block_lmax.size()),
      zstd_level);
}

std::string CodePayload(const QuantisedMaps& q, const std::string& encoder_json) {
  std::string p;
  bytes::Writer w(&p);
  w.U32(q.map_count());
  w.U32(static_cast<uint32_t>(q.colour_matrix.size()));
  for (float m : q.colour_matrix) w.F32(m);
  w.U32(static_cast<uint32_t>(q.coeff_matrix.size()));
  for (float m : q.coeff_matrix) w.F32(m);
  for (float s : q.steps) w.F32(s);
  w.Raw(encoder_json);
  return p;
}

}  // namespace

int PifHeader::tiles_x() const { return ((width + 7) / 8 + tile_blocks - 1) / tile_blocks; }
int PifHeader::tiles_y() const { return ((height + 7) / 8 + tile_blocks - 1) / tile_blocks; }

const char* PifBasisName(PifBasis v) {
  if (v == PifBasis::kHemisphereSh) return "hemisphere_sh";
  return v == PifBasis::kShRealOrthonormal ? "sh_real_orthonormal" : "unknown";
}
const char* PifLightFrameName(PifLightFrame v) {
  switch (v) {
    case PifLightFrame::kCamera:
      return "camera";
    case PifLightFrame::kTable:
      return "table";
    case PifLightFrame::kRtiImage:
      return "rti_image";
  }
  return "unknown";
}
const char* PifColourSpaceName(PifColourSpace v) {
  switch (v) {
    case PifColourSpace::kLinearGrey:
      return "linear_grey";
    case PifColourSpace::kLinearRec709:
      return "linear_rec709";
    case PifColourSpace::kCameraRawLinear:
      return "camera_raw_linear";
    case PifColourSpace::kSrgbGrey:
      return "srgb_grey";
    case PifColourSpace::kSrgbRec709:
      return "srgb_rec709";
  }
  return "unknown";
}
const char* PifUnitsName(PifUnits v) {
  switch (v) {
    case PifUnits::kRelative:
      return "relative";
    case PifUnits::kRadiance:
      return "W/sr/m2";
  }
  return "unknown";
}
bool IsSrgbColourSpace(PifColourSpace space) {
  return space == PifColourSpace::kSrgbGrey || space == PifColourSpace::kSrgbRec709;
}

bool PifWriteOptions::Check(std::string* why) const {
  if (zstd_level < 1 || zstd_level > 19) return *why = "zstd_level must be in [1, 19]", false;
  if (threads < 1 || threads > 256) return *why = "threads must be in [1, 256]", false;
  return true;
}

std::string CodecReportJson(const CodecReport& r) {
  nlohmann::ordered_json j;
  j["mode"] = r.mode, j["step_rule"] = r.step_rule, j["step"] = r.step, j["peak"] = r.peak;
  j["mse"] = r.mse;
  j["psnr_db"] = std::isfinite(r.psnr_db) ? nlohmann::json(r.psnr_db) : nlohmann::json("inf");
  j["nonzero_fraction"] = r.nonzero_fraction, j["bytes"] = r.bytes;
  j["iterations"] = r.iterations, j["target_reached"] = r.target_reached;
  j["test_lights"] = r.test_lights;
  return j.dump();
}

int64_t PifCodedSize(const QuantisedMaps& maps, const PifWriteOptions& write, int tile_blocks) {
  // Signature, HEAD, CODE (steps + report reserve), INDX, IEND, then the TILE chunks.
  const std::vector<std::string> tiles = TileChunks(maps, tile_blocks, write);
  int64_t size =
      sizeof(kSignature) + (12 + kHeadBytes) +
      (12 + 12 + 4 * (maps.colour_matrix.size() + maps.coeff_matrix.size() + maps.map_count())) +
      kPifReportReserve + (12 + 4 + 14 * tiles.size()) + 12;
  if (!maps.block_lmax.empty()) size += 12 + OrderPayload(maps, write.zstd_level).size();
  for (const std::string& c : tiles) size += c.size();
  return size;
}

PifDataset MakePifDataset(const ShMaps& maps, const PifHeader& header, const CodecOptions& options,
                          const Eigen::MatrixXd* test_basis, const PixelMask* mask,
                          CodecReport* report, const PifWriteOptions& write) {
  PifDataset ds;
  ds.header = header;
  ds.header.width = maps.width(), ds.header.height = maps.height();
  ds.header.channels = maps.channels, ds.header.lmax = maps.lmax;
  ds.header.basis = maps.basis == ShBasisKind::kHemisphereSh ? PifBasis::kHemisphereSh
                                                             : PifBasis::kShRealOrthonormal;
  int64_t mask_bytes = 0;  // the MASK chunk counts towards --target-bytes too
  if (mask != nullptr) {
    std::string bits(mask->size(), '\0');
    for (size_t i = 0; i < bits.size(); ++i) bits[i] = (*mask)[i] ? 1 : 0;
    mask_bytes = 12 + ZstdCompress(bits, write.zstd_level).size();
  }
  const SizeFunction size_fn = [&](const QuantisedMaps& q) {
    return PifCodedSize(q, write, header.tile_blocks) + mask_bytes;
  };
  CodecReport rep;
  // The size function compresses every tile: only the byte target needs it.
  ds.maps = EncodeShMaps(maps, options, test_basis, mask,
                         options.target_bytes > 0 ? size_fn : SizeFunction(), &rep);
  if (mask != nullptr) ds.mask = *mask;
  ds.encoder_json = CodecReportJson(rep);
  if (ds.encoder_json.size() > kPifReportReserve)
    throw std::logic_error("pif: encoder report longer than its size reserve");
  if (report) *report = rep;
  return ds;
}

std::string SerializePif(const PifDataset& ds, const PifWriteOptions& write) {
  std::string why;
  if (!write.Check(&why)) throw std::invalid_argument("pif write options: " + why);
  const PifHeader& h = ds.header;
  const QuantisedMaps& q = ds.maps;
  const size_t pixels = static_cast<size_t>(h.width) * h.height;
  if (q.width != h.width || q.height != h.height || q.channels != h.channels || q.lmax != h.lmax ||
      q.steps.size() != size_t(q.map_count()) || q.maps.size() != size_t(q.map_count()) ||
      (!q.colour_matrix.empty() && q.colour_matrix.size() != size_t(q.channels * q.channels)) ||
      (!q.coeff_matrix.empty() &&
       q.coeff_matrix.size() != size_t(ShCount(q.lmax) * ShCount(q.lmax))))
    throw std::invalid_argument("pif: the coded maps do not match the header");
  if (h.width < 1 || h.height < 1 || h.width > kMaxSide || h.height > kMaxSide || h.channels < 1 ||
      h.channels > kMaxChannels || h.lmax < 0 || h.lmax > kMaxLmax || h.tile_blocks < 1 ||
      h.tile_blocks > kMaxTileBlocks)
    throw std::invalid_argument("pif: header sizes outside the format's limits");
  if ((!ds.mask.empty() && ds.mask.size() != pixels) ||
      (!ds.depth_m.empty() && ds.depth_m.size() != pixels))
    throw std::invalid_argument("pif: mask or depth size differs from width * height");
  if (q.coded_blocks != CodedBlocks(h.width, h.height, ds.mask))
    throw std::invalid_argument("pif: the coded blocks do not follow the mask");
  if (!q.block_lmax.empty()) {
    if (q.block_lmax.size() != static_cast<size_t>(q.block_count()))
      throw std::invalid_argument("pif: one order per 8x8 block is needed");
    for (uint8_t l : q.block_lmax)
      if (l > h.lmax) throw std::invalid_argument("pif: a block order exceeds the header's lmax");
  }
  std::string out(kSignature, sizeof(kSignature));
  PutChunk("HEAD", HeadPayload(h, !q.block_lmax.empty()), &out);
  PutChunk("CODE", CodePayload(q, ds.encoder_json), &out);
  if (!ds.mask.empty()) {
    std::string bits(ds.mask.size(), '\0');
    for (size_t i = 0; i < pixels; ++i) bits[i] = ds.mask[i] ? 1 : 0;
    PutChunk("MASK", ZstdCompress(bits, write.zstd_level), &out);
  }
  if (!ds.depth_m.empty()) {
    std::string raw;
    bytes::Writer w(&raw);
    for (float d : ds.depth_m) w.F32(d);
    PutChunk("DPTH", ZstdCompress(raw, write.zstd_level), &out);
  }
  if (!ds.metadata_json.empty()) PutChunk("META", ds.metadata_json, &out);
  if (!q.block_lmax.empty()) PutChunk("ORDR", OrderPayload(q, write.zstd_level), &out);
  const std::vector<std::string> tiles = TileChunks(q, h.tile_blocks, write);
  std::string index;
  bytes::Writer iw(&index);
  iw.U32(static_cast<uint32_t>(tiles.size()));
  for (const std::string& c : tiles) {
    iw.U64(out.size());
    iw.Raw(std::string_view(c).substr(8, 6));  // map, tile_x, tile_y as in the chunk
    out += c;
  }
  PutChunk("INDX", index, &out);
  PutChunk("IEND", "", &out);
  return out;
}

Status WritePifFile(const std::string& path, const PifDataset& ds, const PifWriteOptions& write) {
  return WriteFileAtomically(path, SerializePif(ds, write));
}

ShMaps DecodePifMaps(const PifDataset& ds, int threads) {
  ShMaps maps = DecodeShMaps(ds.maps, ds.mask.empty() ? nullptr : &ds.mask, threads);
  maps.basis =
      ds.header.basis == PifBasis::kHemisphereSh ? ShBasisKind::kHemisphereSh : ShBasisKind::kSh;
  return maps;
}

}  // namespace pif
