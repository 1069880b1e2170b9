#pragma once
// The .pif dataset file (format: docs/pif-format.md): a versioned chunked container, each chunk
// with a length and a CRC32, holding the header, the DCT-coded SH maps (one zstd chunk per map and
// tile, so a viewer can stream or seek), an optional mask and depth map, optional per-block SH
// orders, and metadata JSON.
//
// Typical use (the `pif build` step):
//   CodecReport report;
//   PifDataset ds = MakePifDataset(maps, header, codec_options, &test_basis, &mask, &report);
//   ds.metadata_json = provenance.dump();
//   ThrowIfError(WritePifFile("scene.pif", ds));
// and to read:
//   PifDataset ds;  Status s = ReadPifFile("scene.pif", &ds);  ShMaps maps = DecodePifMaps(ds);
//
// Reading is safe on any input: every length, count and index is checked, allocations are bounded
// by the file's own size and fixed limits, and a bad file gives one Status naming the chunk.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "pif/codec.h"
#include "pif/image.h"
#include "pif/util/status.h"

namespace pif {

// Format version this code writes; it reads files of the same major version.
constexpr int kPifVersionMajor = 1;
constexpr int kPifVersionMinor = 0;
// Minor version of files with per-block SH orders (the ORDR chunk, docs/pif-format.md).
constexpr int kPifVersionMinorOrders = 1;

// SH basis convention of the coefficients (HEAD byte).
enum class PifBasis : uint8_t {
  kShRealOrthonormal = 1,  // real orthonormal SH with the (-1)^m phase, index ShIndex(l, m)
  kHemisphereSh = 2,       // that SH orthonormalised on the upper hemisphere (ShFromBasis, sh.h)
};
// Frame the light directions of the basis are expressed in.
enum class PifLightFrame : uint8_t {
  kCamera = 1,    // OpenCV camera frame: x right, y down, z forward
  kTable = 2,     // table frame: origin on the table, z up
  kRtiImage = 3,  // RTI .lp convention: x right, y up in the image, z towards the camera
};
// Colour space of the channels.
enum class PifColourSpace : uint8_t {
  kLinearGrey = 1,       // one linear luminance channel
  kLinearRec709 = 2,     // linear RGB, Rec.709/sRGB primaries, D65
  kCameraRawLinear = 3,  // linear camera RGB, no colour matrix applied
  kSrgbGrey = 4,         // one sRGB-encoded channel (maps fitted to sRGB code values)
  kSrgbRec709 = 5,       // sRGB-encoded RGB (maps fitted to code values; relit sums are not linear)
};
// Unit of the radiance the coefficients reconstruct.
enum class PifUnits : uint8_t {
  kRelative = 1,  // linear, arbitrary scale (1 = the capture's white reference)
  kRadiance = 2,  // W sr^-1 m^-2
};

// Names of the enum values as written in docs and `pif info` ("sh_real_orthonormal", ...);
// "unknown" for an unlisted value.
const char* PifBasisName(PifBasis v);
const char* PifLightFrameName(PifLightFrame v);
const char* PifColourSpaceName(PifColourSpace v);
const char* PifUnitsName(PifUnits v);

// Whether a header colour space holds sRGB-encoded maps (fitted to code values, not linear light).
bool IsSrgbColourSpace(PifColourSpace space);

// The HEAD chunk: what the dataset is.
struct PifHeader {
  int width = 0;     // px
  int height = 0;    // px
  int channels = 0;  // colour channels, 1..4
  int lmax = 0;      // highest SH band, 0..15
  PifBasis basis = PifBasis::kShRealOrthonormal;
  PifLightFrame light_frame = PifLightFrame::kCamera;
  PifColourSpace colour_space = PifColourSpace::kLinearRec709;
  PifUnits units = PifUnits::kRelative;
  int tile_blocks = 32;  // tile side in 8x8 blocks (32 = 256 px): the unit of random access
  int version_major = kPifVersionMajor;  // as read from the file
  int version_minor = kPifVersionMinor;

  int tiles_x() const;
  int tiles_y() const;
};

// A whole dataset as stored: header, coded maps, optional mask/depth, metadata.
struct PifDataset {
  PifHeader header;
  QuantisedMaps maps;          // quantised DCT maps and their steps (pif/codec.h)
  PixelMask mask;              // width*height, 1 = scene; empty = every pixel is scene
  std::vector<float> depth_m;  // width*height depth along the camera z axis (m); empty = none
  std::string metadata_json;   // calibration and capture provenance (JSON object); "" = none
  std::string encoder_json;    // what the encoder chose and reached (CodecReportJson); "" = none
};

// Options of the writer.
struct PifWriteOptions {
  int zstd_level = 6;  // zstd compression level of the chunks, 1..19
  int threads = 2;     // worker threads over tiles

  // False with the violated rule in *why.
  bool Check(std::string* why) const;
};

// One chunk as found in a file (for `pif info` and random access).
struct PifChunkInfo {
  std::string type;                        // four ASCII letters, e.g. "TILE"
  uint64_t offset = 0;                     // byte offset of the chunk's type field in the file
  uint32_t length = 0;                     // payload bytes
  int map = -1, tile_x = -1, tile_y = -1;  // TILE chunks: which map and tile
};

// The encoder's report as a JSON object (the CODE chunk keeps it, `pif info` prints it).
std::string CodecReportJson(const CodecReport& report);

// Encodes maps for a .pif file: EncodeShMaps (pif/codec.h) with the size function of this format
// (so --target-bytes counts real bytes), filling header size fields from the maps.
PifDataset MakePifDataset(const ShMaps& maps, const PifHeader& header, const CodecOptions& options,
                          const Eigen::MatrixXd* test_basis, const PixelMask* mask,
                          CodecReport* report, const PifWriteOptions& write = {});

// Bytes reserved for the encoder report JSON in the CODE chunk when sizes are predicted.
constexpr size_t kPifReportReserve = 512;

// Bytes the maps take in a .pif file: signature, HEAD, CODE (with kPifReportReserve for the
// report), TILE, INDX and IEND chunks; MASK, DPTH and META not included. A file without those is at
// most this size. MakePifDataset's size function (for target_bytes) adds the MASK chunk.
int64_t PifCodedSize(const QuantisedMaps& maps, const PifWriteOptions& write = {},
                     int tile_blocks = 32);

// Serialises a dataset; throws std::invalid_argument if its parts disagree in size.
std::string SerializePif(const PifDataset& dataset, const PifWriteOptions& write = {});
// Writes a dataset atomically (pif/io/atomic_file.h).
Status WritePifFile(const std::string& path, const PifDataset& dataset,
                    const PifWriteOptions& write = {});

// Parses a whole file held in memory. `name` (the path) prefixes error messages. On failure the
// status (kInvalidInput) names the chunk and what is wrong; *out is unspecified.
Status ParsePif(std::string_view bytes, const std::string& name, PifDataset* out,
                std::vector<PifChunkInfo>* chunks = nullptr, int threads = 2);
// Reads and parses a file.
Status ReadPifFile(const std::string& path, PifDataset* out,
                   std::vector<PifChunkInfo>* chunks = nullptr, int threads = 2);

// Random access: decodes the quantised values of one map and tile from a file in memory, given the
// header and mask from a ParsePif of the same file (or of its HEAD/MASK chunks) and the chunk's
// entry. `values` receives 64 values for each block of the tile that carries the map (coded, and
// of an order that includes the map's band: TileCodedBlocks with the map), in raster order.
Status ReadPifTile(std::string_view bytes, const std::string& name, const PifDataset& head,
                   const PifChunkInfo& tile, std::vector<int32_t>* values);

// Dequantises and inverse-transforms the maps of a dataset (pixels outside the mask are 0).
ShMaps DecodePifMaps(const PifDataset& dataset, int threads = 2);

// ParsePif and DecodePifMaps in one pass, without the quantised maps: each tile position's tiles
// are entropy-decoded straight into the float maps (tile positions in parallel). *head is the
// dataset with head->maps.maps empty; the status is ParsePif's.
Status ParseAndDecodePif(std::string_view bytes, const std::string& name, PifDataset* head,
                         ShMaps* maps, int threads = 2);
// Reads a .pif file with ParseAndDecodePif: what relighting, export and the viewer need.
Status ReadAndDecodePifFile(const std::string& path, PifDataset* head, ShMaps* maps,
                            int threads = 2);

}  // namespace pif
