// A reduced `pif run` (few frames, few board views): every artefact the issue names exists and
// summary.json holds its keys with sane values, so a stage that stops writing its part fails CI.
// The figures themselves are the bench's business (pif bench pipeline); here they only have to be
// measured (not the -1 of "not measured") and within physical ranges.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/apps/cli_runner.h"

namespace pif {
namespace {

namespace fs = std::filesystem;

TEST(RunReport, AReducedRunWritesEveryArtefactAndTheSummary) {
  const fs::path dir = fs::temp_directory_path() / "pif_run_report_test";
  fs::remove_all(dir);
  const Result r =
      RunCli({"--quiet", "run", "--out", dir.string(), "--frames", "30", "--board-views", "6"});
  ASSERT_EQ(r.code, 0) << r.err << r.out;
  for (const char* f :
       {"scene.pif", "coverage.png", "relit.png", "relit_point.png", "relit_spot.png",
        "relit_environment.png", "truth_point.png", "truth_spot.png", "summary.json", "report.html",
        "exports/scene.exr", "exports/scene.rti", "exports/scene.ptm", "exports/relight/info.json",
        "exports/lp/lights.lp"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  std::ifstream in(dir / "summary.json");
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  ASSERT_TRUE(j.is_object());
  for (const char* key : {"tracker_median_deg", "tracker_p95_deg", "coverage_max_gap_deg",
                          "relit_psnr_db", "oracle_psnr_db", "dataset_bytes", "frames_accepted",
                          "frames_rejected", "stage_s", "total_s"})
    ASSERT_TRUE(j.contains(key)) << key;
  EXPECT_GT(j["tracker_median_deg"].get<double>(), 0.0);
  EXPECT_LT(j["tracker_median_deg"].get<double>(), 10.0);
  EXPECT_GT(j["coverage_max_gap_deg"].get<double>(), 0.0);
  EXPECT_GT(j["relit_psnr_db"].get<double>(), 5.0);
  EXPECT_GT(j["oracle_psnr_db"].get<double>(), 5.0);
  EXPECT_GT(j["dataset_bytes"].get<int64_t>(), 1000);
  EXPECT_EQ(j["frames_accepted"].get<int>() + j["frames_rejected"].get<int>(), 30);
  EXPECT_TRUE(j["stage_s"].contains("report") || j["stage_s"].contains("export"));
  std::ifstream html(dir / "report.html");
  const std::string page((std::istreambuf_iterator<char>(html)), {});
  EXPECT_NE(page.find("data:image/png;base64,"), std::string::npos);  // images embedded
  EXPECT_EQ(page.find("http://"), std::string::npos);                 // no network
  EXPECT_EQ(page.find("https://"), std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace pif
