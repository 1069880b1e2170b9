#include "pif/io/pif_file.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "pif/io/crc32.h"
#include "tests/pif/codec_test_util.h"

namespace pif {
namespace {

using testing::OrthonormalBasis;
using testing::SmoothMaps;

int Lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

// A small dataset with every optional chunk: 27x19 px (edge blocks), RGB, lmax 1, a mask, depth
// and metadata; tiles of 2x2 blocks so there are several tiles per map.
PifDataset SmallDataset(double quality = 60) {
  const ShMaps maps = SmoothMaps(27, 19, 3, 1, 31);
  PixelMask mask(27 * 19, 1);
  for (int y = 0; y < 19; ++y)
    for (int x = 17; x < 27; ++x) mask[y * 27 + x] = y < 9;  // blocks of the lower right uncoded
  const Eigen::MatrixXd basis = OrthonormalBasis(20, maps.coeff_count(), 32);
  PifHeader h;
  h.tile_blocks = 2;
  CodecOptions opt;
  opt.quality = quality;
  PifDataset ds = MakePifDataset(maps, h, opt, &basis, &mask, nullptr);
  ds.depth_m.assign(27 * 19, 0.0f);
  for (size_t i = 0; i < ds.depth_m.size(); ++i) ds.depth_m[i] = 0.5f + 0.001f * i;
  ds.metadata_json = R"({"capture":{"frames":300},"source":"pif_file_test"})";
  return ds;
}

TEST(Crc32, CheckValue) {
  EXPECT_EQ(Crc32("123456789", 9), 0xCBF43926u);
  EXPECT_EQ(Crc32("6789", 4, Crc32("12345", 5)), 0xCBF43926u);  // continuation
  EXPECT_EQ(Crc32("", 0), 0u);
}

TEST(PifFile, RoundTripIsLossless) {
  const PifDataset ds = SmallDataset();
  const std::string bytes = SerializePif(ds);
  PifDataset back;
  std::vector<PifChunkInfo> chunks;
  const Status s = ParsePif(bytes, "mem.pif", &back, &chunks);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(back.header.width, 27);
  EXPECT_EQ(back.header.height, 19);
  EXPECT_EQ(back.header.channels, 3);
  EXPECT_EQ(back.header.lmax, 1);
  EXPECT_EQ(back.header.tile_blocks, 2);
  EXPECT_EQ(back.maps.steps, ds.maps.steps);
  EXPECT_EQ(back.maps.coded_blocks, ds.maps.coded_blocks);
  EXPECT_EQ(back.maps.maps, ds.maps.maps);
  EXPECT_EQ(back.mask, ds.mask);
  EXPECT_EQ(back.depth_m, ds.depth_m);
  EXPECT_EQ(back.metadata_json, ds.metadata_json);
  EXPECT_EQ(back.encoder_json, ds.encoder_json);
  EXPECT_EQ(DecodePifMaps(back).coeffs.data(), DecodePifMaps(ds).coeffs.data());
  // 12 maps x 2x2 tiles (4x3 blocks in tiles of 2x2), plus HEAD CODE MASK DPTH META INDX IEND.
  EXPECT_EQ(chunks.size(), 12u * 4 + 7);
}

TEST(PifFile, ParseAndDecodeEqualsParseThenDecode) {
  for (double quality : {30.0, 60.0, 90.0}) {
    const std::string bytes = SerializePif(SmallDataset(quality));
    PifDataset parsed, head;
    ASSERT_TRUE(ParsePif(bytes, "mem.pif", &parsed).ok());
    ShMaps maps;
    const Status s = ParseAndDecodePif(bytes, "mem.pif", &head, &maps);
    ASSERT_TRUE(s.ok()) << s.message();
    EXPECT_EQ(maps.coeffs.data(), DecodePifMaps(parsed).coeffs.data());  // the same sums
    EXPECT_EQ(head.mask, parsed.mask);
    EXPECT_EQ(head.depth_m, parsed.depth_m);
    EXPECT_EQ(head.maps.steps, parsed.maps.steps);
    EXPECT_TRUE(head.maps.maps.empty());
  }
  // A damaged tile is reported as ParsePif reports it.
  std::string bytes = SerializePif(SmallDataset());
  PifDataset ds;
  std::vector<PifChunkInfo> chunks;
  ASSERT_TRUE(ParsePif(bytes, "mem.pif", &ds, &chunks).ok());
  for (const PifChunkInfo& c : chunks)
    if (c.type == "TILE") {
      bytes[c.offset + 8 + 10] ^= 0x40;
      break;
    }
  ShMaps maps;
  const Status bad = ParseAndDecodePif(bytes, "mem.pif", &ds, &maps);
  EXPECT_FALSE(bad.ok());
  EXPECT_EQ(bad.message(), ParsePif(bytes, "mem.pif", &ds).message());
}

TEST(PifFile, WriteAndReadAFile) {
  const std::string path =
      (std::filesystem::temp_directory_path() / "pif_file_test_roundtrip.pif").string();
  const PifDataset ds = SmallDataset();
  ASSERT_TRUE(WritePifFile(path, ds).ok());
  PifDataset back;
  const Status s = ReadPifFile(path, &back);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(back.maps.maps, ds.maps.maps);
  std::filesystem::remove(path);
  EXPECT_EQ(ReadPifFile(path, &back).code(), StatusCode::kNotFound);
}

TEST(PifFile, RandomAccessByMapAndTile) {
  const PifDataset ds = SmallDataset();
  const std::string bytes = SerializePif(ds);
  PifDataset head;
  std::vector<PifChunkInfo> chunks;
  ASSERT_TRUE(ParsePif(bytes, "mem.pif", &head, &chunks).ok());
  int tiles = 0;
  for (const PifChunkInfo& c : chunks) {
    if (c.type != "TILE") continue;
    std::vector<int32_t> values;
    const Status s = ReadPifTile(bytes, "mem.pif", head, c, &values);
    ASSERT_TRUE(s.ok()) << s.message();
    // Compare with the same blocks of the full decode.
    size_t j = 0;
    for (int by = c.tile_y * 2; by < std::min(head.maps.blocks_y(), c.tile_y * 2 + 2); ++by)
      for (int bx = c.tile_x * 2; bx < std::min(head.maps.blocks_x(), c.tile_x * 2 + 2); ++bx) {
        const int b = by * head.maps.blocks_x() + bx;
        if (!head.maps.coded_blocks[b]) continue;
        for (int i = 0; i < 64; ++i) ASSERT_EQ(values[j * 64 + i], ds.maps.maps[c.map][b * 64 + i]);
        ++j;
      }
    EXPECT_EQ(values.size(), j * 64);
    ++tiles;
  }
  EXPECT_EQ(tiles, 12 * 4);
}

TEST(PifFile, TargetBytesCountsRealBytes) {
  const ShMaps maps = SmoothMaps(64, 48, 3, 2, 33);
  const Eigen::MatrixXd basis = OrthonormalBasis(30, maps.coeff_count(), 34);
  CodecOptions opt;
  opt.target_bytes = 6000;
  CodecReport rep;
  const PifDataset ds = MakePifDataset(maps, PifHeader{}, opt, &basis, nullptr, &rep);
  EXPECT_TRUE(rep.target_reached);
  EXPECT_LE(static_cast<int64_t>(SerializePif(ds).size()), opt.target_bytes);
  EXPECT_LE(static_cast<int64_t>(SerializePif(ds).size()), rep.bytes);  // report < its reserve
  EXPECT_LE(rep.bytes, opt.target_bytes);
  EXPECT_GT(rep.bytes, opt.target_bytes * 0.95);  // and it uses the budget
  // The rate model takes at most 8 real sizes (the empty file, the first step and 6 checks; 4 on
  // `pif bench codec`'s 2 MB row), where the reference bisection takes 15; both fit, the model
  // within 5 % of the reference's bytes.
  EXPECT_LE(rep.iterations, 8);
  CodecOptions ref = opt;
  ref.rate_search = RateSearch::kBisection;
  CodecReport bisect;
  MakePifDataset(maps, PifHeader{}, ref, &basis, nullptr, &bisect);
  EXPECT_EQ(bisect.iterations, 15);
  EXPECT_LE(bisect.bytes, opt.target_bytes);
  EXPECT_GT(rep.bytes, 0.95 * bisect.bytes);
}

// Every chunk, cut in its middle: the error names that chunk.
TEST(PifFileCorruption, EachChunkTruncated) {
  const std::string bytes = SerializePif(SmallDataset());
  std::vector<PifChunkInfo> chunks;
  PifDataset ds;
  ASSERT_TRUE(ParsePif(bytes, "mem.pif", &ds, &chunks).ok());
  for (const PifChunkInfo& c : chunks) {
    for (size_t cut : {c.offset + 6, c.offset + 8 + c.length / 2, c.offset + 10 + c.length}) {
      const Status s = ParsePif(std::string_view(bytes).substr(0, cut), "mem.pif", &ds);
      ASSERT_FALSE(s.ok()) << c.type << " cut at " << cut;
      EXPECT_EQ(Lines(s.message()), 0) << s.message();
      if (cut >= c.offset + 8) {
        EXPECT_NE(s.message().find("'" + c.type + "'"), std::string::npos) << s.message();
      }
    }
  }
  // Cut exactly between chunks: the file ends without IEND.
  const Status s = ParsePif(std::string_view(bytes).substr(0, chunks[3].offset), "mem.pif", &ds);
  EXPECT_NE(s.message().find("IEND"), std::string::npos) << s.message();
}

// Every chunk with one bit flipped in its payload, its length and its CRC: an error naming it.
TEST(PifFileCorruption, EachChunkBitFlipped) {
  const std::string bytes = SerializePif(SmallDataset());
  std::vector<PifChunkInfo> chunks;
  PifDataset ds;
  ASSERT_TRUE(ParsePif(bytes, "mem.pif", &ds, &chunks).ok());
  for (const PifChunkInfo& c : chunks) {
    std::vector<size_t> where = {c.offset + 4, c.offset + 8 + c.length};  // length, CRC
    if (c.length > 0) where.push_back(c.offset + 8 + c.length / 2);       // payload
    for (size_t pos : where) {
      std::string bad = bytes;
      bad[pos] ^= 0x10;
      const Status s = ParsePif(bad, "mem.pif", &ds);
      ASSERT_FALSE(s.ok()) << c.type << " flipped at " << pos;
      EXPECT_NE(s.message().find("'" + c.type + "'"), std::string::npos) << s.message();
    }
  }
}

// Exhaustive: every single-bit error anywhere in a small file is detected (CRC32 catches all).
TEST(PifFileCorruption, EverySingleBitFlipIsDetected) {
  const ShMaps maps = SmoothMaps(9, 9, 1, 0, 35);
  CodecOptions opt;
  opt.peak = 1;
  const std::string bytes = SerializePif(MakePifDataset(maps, {}, opt, nullptr, nullptr, nullptr));
  PifDataset ds;
  ASSERT_TRUE(ParsePif(bytes, "mem.pif", &ds).ok());
  for (size_t i = 0; i < bytes.size(); ++i)
    for (int bit = 0; bit < 8; ++bit) {
      std::string bad = bytes;
      bad[i] ^= static_cast<char>(1 << bit);
      ASSERT_FALSE(ParsePif(bad, "mem.pif", &ds).ok()) << "byte " << i << " bit " << bit;
    }
}

// Builds a chunk with a valid CRC (to craft hostile but well-formed files).
std::string Chunk(const std::string& type, const std::string& payload) {
  std::string out = type;
  auto le = [&](uint32_t v) {
    for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>(v >> (8 * i)));
  };
  le(static_cast<uint32_t>(payload.size()));
  out += payload;
  le(Crc32(payload.data(), payload.size(), Crc32(type.data(), 4)));
  return out;
}

TEST(PifFileCorruption, HugeDeclaredSizesAreRejectedWithoutAllocating) {
  const std::string sig("\x89PIF\r\n\x1a\n", 8);
  // HEAD: v1.0, 65535 x 2048 px, 4 channels, lmax 15, codes 1/1/2/1, block 8, tiles of 64 blocks.
  std::string head;
  for (int v : {1, 0}) head += std::string{char(v), 0};
  head += std::string("\xff\xff\0\0", 4) + std::string("\0\x08\0\0", 4);
  head += std::string("\x04\0\x0f\0", 4) + std::string("\x01\x01\x02\x01", 4);
  head += std::string("\x08\0\x40\0", 4);
  const std::string file = sig + Chunk("HEAD", head) + Chunk("IEND", "");
  PifDataset ds;
  const Status s = ParsePif(file, "hostile.pif", &ds);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("'HEAD'"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("more maps than a file this size"), std::string::npos);
}

TEST(PifFileCorruption, NotAPifFile) {
  PifDataset ds;
  for (std::string junk : {std::string(), std::string("hello"), std::string(100, 'x')}) {
    const Status s = ParsePif(junk, "junk.pif", &ds);
    EXPECT_FALSE(s.ok());
    EXPECT_NE(s.message().find("signature"), std::string::npos) << s.message();
  }
}

}  // namespace
}  // namespace pif
