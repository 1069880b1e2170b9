// `pif bench relight` runs end to end on a small problem and prints the documented JSON keys.
#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <sstream>

#include "apps/command.h"

namespace pif {
namespace {

TEST(BenchRelight, PrintsTheDocumentedKeys) {
  std::ostringstream out, err;
  const int code = RunPif({"pif", "bench", "relight", "--json", "--width", "64", "--height", "8",
                           "--repeats", "2", "--fit-width", "16", "--fit-height", "4"},
                          out, err);
  ASSERT_EQ(code, 0) << err.str();
  const nlohmann::json j = nlohmann::json::parse(out.str());
  for (const char* key : {"width", "height", "coeffs", "lights", "relight_ms", "stream_ms",
                          "relight_over_stream", "relight_ms_threads", "relight_scaling",
                          "relight_max_abs_err", "fit_pixels_per_s", "fit_summary"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["coeffs"], 25);
  EXPECT_LT(j["relight_max_abs_err"].get<double>(), 1e-4);
}

TEST(BenchRelight, BadOptionIsOneLineExitTwo) {
  std::ostringstream out, err;
  EXPECT_EQ(RunPif({"pif", "bench", "relight", "--lmax", "12"}, out, err), 2);
  const std::string e = err.str();
  EXPECT_NE(e.find("--lmax"), std::string::npos) << e;
  EXPECT_EQ(std::count(e.begin(), e.end(), '\n'), 1);
}

}  // namespace
}  // namespace pif
