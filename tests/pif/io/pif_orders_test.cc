// Per-block SH orders (CodecOptions::block_lmax, the ORDR chunk): what a block does not use is not
// coded, decodes to exactly 0, and every reader agrees with the reference decoder.
#include <gtest/gtest.h>

#include "pif/codec.h"
#include "pif/io/crc32.h"
#include "pif/io/pif_bytes.h"
#include "pif/io/pif_file.h"
#include "pif/io/pif_tile_coding.h"
#include "pif/sh.h"
#include "tests/pif/codec_test_util.h"

namespace pif {
namespace {

using testing::OrthonormalBasis;
using testing::SmoothMaps;

constexpr int kW = 45, kH = 29, kLmax = 3;  // 6 x 4 blocks with partial edge blocks
// The fast decoder applies the matrices before the inverse DCT, the reference after: float sums
// in another order (as in codec_decode_test), relative to the largest decoded magnitude.
constexpr double kFastRelTol = 2e-5;

double MaxRelativeDifference(const ShMaps& a, const ShMaps& b) {
  double diff = 0, top = 1e-30;
  for (size_t i = 0; i < a.coeffs.data().size(); ++i) {
    diff = std::max(diff, double(std::abs(a.coeffs.data()[i] - b.coeffs.data()[i])));
    top = std::max(top, double(std::abs(b.coeffs.data()[i])));
  }
  return diff / top;
}

// Orders 0..kLmax spread over the blocks (seeded pattern).
std::vector<uint8_t> Orders() {
  std::vector<uint8_t> o(((kW + 7) / 8) * ((kH + 7) / 8));
  for (size_t b = 0; b < o.size(); ++b) o[b] = static_cast<uint8_t>((b * 7 + b / 3) % (kLmax + 1));
  return o;
}

PifDataset OrderedDataset(bool with_orders, ShMaps* maps_out) {
  ShMaps maps = SmoothMaps(kW, kH, 3, kLmax, 41);
  TruncateBlockOrders(Orders(), &maps);
  const Eigen::MatrixXd basis = OrthonormalBasis(40, maps.coeff_count(), 42);
  PifHeader h;
  h.tile_blocks = 2;
  CodecOptions opt;
  opt.quality = 70;
  if (with_orders) opt.block_lmax = Orders();
  if (maps_out) *maps_out = maps;
  return MakePifDataset(maps, h, opt, &basis, nullptr, nullptr);
}

TEST(TriangularWhitening, FactorsTheGramAndStaysUpperTriangular) {
  const Eigen::MatrixXd b =
      OrthonormalBasis(60, 16, 5) * Eigen::VectorXd::LinSpaced(16, 0.2, 2.0).asDiagonal();
  const Eigen::MatrixXd gram = b.transpose() * b / 60.0;
  std::vector<float> decode;
  Eigen::MatrixXd encode;
  TriangularWhiteningMatrices(gram, 1e-6, &decode, &encode);
  const Eigen::MatrixXd d =
      Eigen::Map<const Eigen::Matrix<float, -1, -1, Eigen::RowMajor>>(decode.data(), 16, 16)
          .cast<double>();
  for (int r = 0; r < 16; ++r)
    for (int c = 0; c < r; ++c) {
      EXPECT_EQ(d(r, c), 0.0) << r << "," << c;
      EXPECT_EQ(encode(r, c), 0.0) << r << "," << c;
    }
  EXPECT_LT((encode * d - Eigen::MatrixXd::Identity(16, 16)).cwiseAbs().maxCoeff(), 1e-9);
  // Float rounding of D (1e-7 relative) and the floor bound how far D^T G D is from I.
  EXPECT_LT((d.transpose() * gram * d - Eigen::MatrixXd::Identity(16, 16)).cwiseAbs().maxCoeff(),
            1e-4);
}

TEST(BlockOrders, DroppedBandsDecodeToZeroAndCostNothing) {
  ShMaps truth;
  const PifDataset ordered = OrderedDataset(true, &truth);
  const PifDataset plain = OrderedDataset(false, nullptr);
  const ShMaps fast = DecodeShMaps(ordered.maps, nullptr, 2);
  const ShMaps slow = DecodeShMapsReference(ordered.maps, nullptr, 2);
  EXPECT_LT(MaxRelativeDifference(fast, slow), kFastRelTol);
  const std::vector<uint8_t> orders = Orders();
  const int bx = (kW + 7) / 8;
  for (int c = 0; c < 3; ++c)
    for (int k = 0; k < fast.coeff_count(); ++k)
      for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
          if (ShBand(k) > orders[(y / 8) * bx + x / 8])
            ASSERT_EQ(fast.map(c, k)[y * kW + x], 0.0f) << c << " " << k << " " << x << "," << y;
        }
  // Same input, same quality: the ordered file codes strictly fewer values, in fewer bytes.
  EXPECT_LT(SerializePif(ordered).size(), SerializePif(plain).size());
  // The decoded maps stay close to the truncated input (quality 70: about 45 dB at the lights).
  const Eigen::MatrixXd basis = OrthonormalBasis(40, truth.coeff_count(), 42);
  const double mse = RelitMse(truth, fast, RelitGram(&basis, truth.coeff_count()), nullptr);
  EXPECT_LT(mse, 1e-4);
}

TEST(BlockOrders, EveryReaderAgreesWithTheReference) {
  const PifDataset ds = OrderedDataset(true, nullptr);
  const std::string bytes = SerializePif(ds);
  PifDataset back;
  std::vector<PifChunkInfo> chunks;
  ASSERT_TRUE(ParsePif(bytes, "mem.pif", &back, &chunks).ok());
  EXPECT_EQ(back.header.version_minor, kPifVersionMinorOrders);
  EXPECT_EQ(back.maps.block_lmax, ds.maps.block_lmax);
  EXPECT_EQ(back.maps.maps, ds.maps.maps);
  PifDataset head;
  ShMaps direct;
  ASSERT_TRUE(ParseAndDecodePif(bytes, "mem.pif", &head, &direct, 2).ok());
  EXPECT_EQ(direct.coeffs.data(), DecodeShMaps(ds.maps, nullptr, 2).coeffs.data());
  EXPECT_LT(MaxRelativeDifference(direct, DecodeShMapsReference(ds.maps, nullptr, 2)), kFastRelTol);
  // Random access: each tile holds 64 values per block that carries the map.
  for (const PifChunkInfo& c : chunks) {
    if (c.type != "TILE") continue;
    std::vector<int32_t> values;
    ASSERT_TRUE(ReadPifTile(bytes, "mem.pif", back, c, &values).ok());
    int carried = 0, i = 0;
    for (int by = c.tile_y * 2; by < std::min(back.maps.blocks_y(), c.tile_y * 2 + 2); ++by)
      for (int bx = c.tile_x * 2; bx < std::min(back.maps.blocks_x(), c.tile_x * 2 + 2); ++bx) {
        const int b = by * back.maps.blocks_x() + bx;
        if (!CarriesMap(back.maps, b, c.map)) continue;
        ++carried;
        for (int z = 0; z < 64; ++z, ++i) ASSERT_EQ(values[i], ds.maps.maps[c.map][b * 64 + z]);
      }
    EXPECT_EQ(values.size(), static_cast<size_t>(carried) * 64);
  }
}

TEST(BlockOrders, AllBlocksAtOrderZeroLeaveTilesEmpty) {
  // Every map above k = 0 is carried by no block: its tiles hold an empty frame.
  ShMaps maps = SmoothMaps(kW, kH, 3, kLmax, 43);
  const std::vector<uint8_t> zeros(((kW + 7) / 8) * ((kH + 7) / 8), 0);
  TruncateBlockOrders(zeros, &maps);
  const Eigen::MatrixXd basis = OrthonormalBasis(40, maps.coeff_count(), 44);
  PifHeader h;
  h.tile_blocks = 2;
  CodecOptions opt;
  opt.block_lmax = zeros;
  const std::string bytes = SerializePif(MakePifDataset(maps, h, opt, &basis, nullptr, nullptr));
  PifDataset head;
  ShMaps decoded;
  const Status s = ParseAndDecodePif(bytes, "mem.pif", &head, &decoded, 2);
  ASSERT_TRUE(s.ok()) << s.message();
  for (int c = 0; c < 3; ++c)
    for (int k = 1; k < decoded.coeff_count(); ++k)
      for (size_t i = 0; i < decoded.coeffs.plane_size(); ++i)
        ASSERT_EQ(decoded.map(c, k)[i], 0.0f);
  EXPECT_GT(decoded.map(0, 0)[0], 0.5f);  // the DC survives (SmoothMaps' offset 1)
}

TEST(BlockOrders, ReaderRejectsAnOrderAboveLmax) {
  PifDataset ds = OrderedDataset(true, nullptr);
  const std::string bytes = SerializePif(ds);
  ds.maps.block_lmax[3] = kLmax + 1;
  EXPECT_THROW(SerializePif(ds), std::invalid_argument);  // the writer refuses it
  // A file whose ORDR chunk (valid CRC) holds an order above lmax: one line naming the chunk.
  const size_t at = bytes.find("ORDR");
  ASSERT_NE(at, std::string::npos);
  uint32_t length = 0;
  bytes::Reader(std::string_view(bytes).substr(at + 4, 4)).U32(&length);
  std::string payload =
      ZstdCompress(std::string(reinterpret_cast<const char*>(ds.maps.block_lmax.data()),
                               ds.maps.block_lmax.size()),
                   6);
  std::string chunk;
  bytes::Writer w(&chunk);
  w.Raw("ORDR"), w.U32(static_cast<uint32_t>(payload.size())), w.Raw(payload);
  w.U32(Crc32(payload.data(), payload.size(), Crc32("ORDR", 4)));
  const std::string bad = bytes.substr(0, at) + chunk + bytes.substr(at + 12 + length);
  PifDataset back;
  const Status s = ParsePif(bad, "bad.pif", &back);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("ORDR"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("exceeds the header's lmax"), std::string::npos) << s.message();
  EXPECT_EQ(std::count(s.message().begin(), s.message().end(), '\n'), 0);
}

}  // namespace
}  // namespace pif
