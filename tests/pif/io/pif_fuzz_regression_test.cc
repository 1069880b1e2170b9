// The .pif reader fuzzer's seed corpus must parse and decode, and every truncation of it must be
// refused. (The fuzzer has flagged no input so far; a finding becomes a case here, with its bytes.)
#include <gtest/gtest.h>

#include <filesystem>

#include "pif/io/atomic_file.h"
#include "pif/io/crc32.h"
#include "pif/io/pif_file.h"

namespace pif {
namespace {

std::vector<std::string> FilesIn(const std::string& dir) {
  std::vector<std::string> files;
  if (!std::filesystem::exists(dir)) return files;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.is_regular_file()) files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  return files;
}

TEST(PifFuzzRegression, SeedCorpusParsesAndDecodes) {
  const auto files = FilesIn(std::string(PIF_SOURCE_DIR) + "/fuzz/corpus/pif_reader");
  ASSERT_GE(files.size(), 3u);
  for (const std::string& path : files) {
    PifDataset ds;
    const Status s = ReadPifFile(path, &ds);
    ASSERT_TRUE(s.ok()) << s.message() << " (regenerate the corpus: fuzz/README.md)";
    EXPECT_EQ(DecodePifMaps(ds).width(), ds.header.width);
  }
}

// Every proper prefix of a valid file is rejected (a truncated download never parses).
TEST(PifFuzzRegression, EveryPrefixIsRejected) {
  const auto files = FilesIn(std::string(PIF_SOURCE_DIR) + "/fuzz/corpus/pif_reader");
  ASSERT_FALSE(files.empty());
  std::string bytes;
  ASSERT_TRUE(ReadFile(files.front(), &bytes).ok());
  for (size_t cut = 0; cut < bytes.size(); ++cut) {
    PifDataset ds;
    EXPECT_FALSE(ParsePif(std::string_view(bytes).substr(0, cut), "prefix.pif", &ds).ok()) << cut;
  }
}

}  // namespace
}  // namespace pif
