// `pif info` and `pif bench codec` in-process.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "apps/command.h"
#include "pif/io/atomic_file.h"
#include "pif/io/exr_maps.h"
#include "pif/io/pif_file.h"
#include "tests/apps/cli_runner.h"
#include "tests/pif/codec_test_util.h"

namespace pif {
namespace {

std::string WriteSample(const std::string& name) {
  const std::string path = (std::filesystem::temp_directory_path() / name).string();
  CodecOptions opt;
  opt.peak = 1.0;
  PifDataset ds =
      MakePifDataset(testing::SmoothMaps(20, 10, 3, 1, 61), {}, opt, nullptr, nullptr, nullptr);
  ds.metadata_json = R"({"rig":"test"})";
  EXPECT_TRUE(WritePifFile(path, ds).ok());
  return path;
}

TEST(InfoCommand, DescribesADataset) {
  const std::string path = WriteSample("codec_cli_test_info.pif");
  Result r = RunCli({"info", path, "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["width"], 20);
  EXPECT_EQ(j["maps"], 12);
  EXPECT_EQ(j["chunks"]["TILE"]["count"], 12);
  EXPECT_EQ(j["encoder"]["mode"], "quality");
  EXPECT_TRUE(j["encoder"]["psnr_db"].is_number());
  EXPECT_EQ(j["metadata_keys"][0], "rig");
  r = RunCli({"info", path});
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("psnr_db"), std::string::npos) << r.out;
  std::filesystem::remove(path);
}

TEST(InfoCommand, DamagedFileIsOneLineExit2) {
  const std::string path = WriteSample("codec_cli_test_bad.pif");
  std::string bytes;
  ASSERT_TRUE(ReadFile(path, &bytes).ok());
  bytes[bytes.size() / 2] ^= 0x40;
  ASSERT_TRUE(WriteFileAtomically(path, bytes).ok());
  const Result r = RunCli({"info", path});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("chunk #"), std::string::npos) << r.err;
  std::filesystem::remove(path);
  EXPECT_NE(RunCli({"info", path}).code, 0);
}

TEST(EncodeDecodeCommands, ExrToPifAndBack) {
  const auto tmp = std::filesystem::temp_directory_path();
  const std::string exr = (tmp / "codec_cli_test_in.exr").string();
  const std::string pif = (tmp / "codec_cli_test_enc.pif").string();
  const std::string back = (tmp / "codec_cli_test_out.exr").string();
  const ShMaps maps = testing::SmoothMaps(30, 20, 3, 2, 62);
  ASSERT_TRUE(WriteShMapsExr(exr, maps).ok());
  Result r = RunCli({"encode", exr, "-o", pif, "--target-psnr", "45"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("target_psnr"), std::string::npos) << r.out;
  r = RunCli({"info", pif, "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_GE(nlohmann::json::parse(r.out)["encoder"]["psnr_db"].get<double>(), 45.0);
  r = RunCli({"decode", pif, "-o", back});
  ASSERT_EQ(r.code, 0) << r.err;
  ShMaps decoded;
  ASSERT_TRUE(ReadShMapsExr(back, &decoded).ok());
  EXPECT_EQ(decoded.coeffs.data().size(), maps.coeffs.data().size());
  EXPECT_EQ(RunCli({"encode", exr, "-o", pif, "--quality", "0"}).code, 2);
  EXPECT_EQ(RunCli({"encode", (tmp / "missing.exr").string(), "-o", pif}).code, 2);
  for (const std::string& f : {exr, pif, back}) std::filesystem::remove(f);
}

TEST(BenchCodec, SmallTablePrintsTheIssueKeys) {
  const Result r = RunCli({"bench", "codec", "--width", "64", "--height", "32", "--lights", "60",
                           "--lmax", "2", "--qualities", "40,60", "--target-bytes", "0", "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  // 2 qualities, target PSNR, the same without whitening / without KLT, 2 step rules at its bytes.
  ASSERT_EQ(j["rows"].size(), 7u);
  for (const auto& row : j["rows"])
    for (const char* key :
         {"bytes", "psnr_db", "encode_s", "decode_s", "lights", "width", "height"})
      EXPECT_TRUE(row.contains(key)) << key;
  EXPECT_GT(j["rows"][1]["psnr_db"].get<double>(), j["rows"][0]["psnr_db"].get<double>());
  EXPECT_EQ(RunCli({"bench", "codec", "--lmax", "20"}).code, 2);
}

}  // namespace
}  // namespace pif
