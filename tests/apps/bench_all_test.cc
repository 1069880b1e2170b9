// `pif bench all --quick`: the report's files and the keys scripts read, on small scenes.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/apps/cli_runner.h"

namespace pif {
namespace {

namespace fs = std::filesystem;

// On the quick glossy scene the per-block order (up to lmax 6) fits the glossy lobes and shadow
// edges that 25 coefficients cannot: measured 44.2 against 37.1 dB; a broken order choice or a
// codec that drops the higher bands falls to or below fixed 25.
constexpr double kAdaptiveOracleGainDb = 3.0;

TEST(BenchAll, QuickRunWritesTheReportAndItsKeys) {
  const fs::path dir = fs::temp_directory_path() / ("pif_bench_all_" + std::to_string(getpid()));
  fs::remove_all(dir);
  const Result r = RunCli({"bench", "all", "--out", dir.string(), "--quick"});
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"report.md", "results.json", "rd_glossy.png", "rd_matte.png",
                        "encode_glossy.png", "relight_glossy.png"})
    EXPECT_TRUE(fs::exists(dir / f) && fs::file_size(dir / f) > 0) << f;
  std::ifstream in(dir / "results.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  for (const char* k : {"adaptive_bytes_saving", "oracle_psnr_db", "adaptive_psnr_db",
                        "dome_loo_psnr_db", "baselines", "machine", "build_type", "command"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_TRUE(j["dome_loo_psnr_db"].is_null());  // --quick leaves the RTI capture out
  for (const char* b : {"fixed_9", "fixed_16", "fixed_25", "fixed_36", "nearest_sample", "ptm_6",
                        "hsh_9", "hsh_16"})
    EXPECT_TRUE(j["baselines"].contains(b)) << b;
  EXPECT_GT(j["adaptive_oracle_psnr_db"].get<double>(),
            j["oracle_psnr_db"].get<double>() + kAdaptiveOracleGainDb);
  EXPECT_EQ(j["stability"].size(), 5u);
  fs::remove_all(dir);
}

TEST(BenchAll, NoOutFolderIsOneLineExit2) {
  const Result r = RunCli({"bench", "all"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--out"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace pif
