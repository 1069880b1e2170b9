#include "pif/io/atomic_file.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

namespace pif {
namespace {

namespace fs = std::filesystem;

class AtomicFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("pif_atomic_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  // Number of entries in the folder (temporaries included).
  int EntryCount() const {
    int n = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir_)) ++n;
    return n;
  }
  fs::path dir_;
};

TEST_F(AtomicFileTest, WritesAndReadsBack) {
  const std::string path = (dir_ / "a.bin").string();
  ASSERT_TRUE(WriteFileAtomically(path, "hello").ok());
  std::string back;
  ASSERT_TRUE(ReadFile(path, &back).ok());
  EXPECT_EQ(back, "hello");
  EXPECT_EQ(EntryCount(), 1);
}

TEST_F(AtomicFileTest, AbortLeavesOldFileAndNoTemporary) {
  const std::string path = (dir_ / "a.bin").string();
  ASSERT_TRUE(WriteFileAtomically(path, "old").ok());
  {
    AtomicFileWriter w;
    ASSERT_TRUE(w.Open(path).ok());
    ASSERT_TRUE(w.Write("new, but never committed").ok());
    EXPECT_EQ(EntryCount(), 2);  // the target and the temporary
  }
  std::string back;
  ASSERT_TRUE(ReadFile(path, &back).ok());
  EXPECT_EQ(back, "old");
  EXPECT_EQ(EntryCount(), 1);
}

TEST_F(AtomicFileTest, MissingFolderIsNotFound) {
  const Status s = WriteFileAtomically((dir_ / "nope" / "a.bin").string(), "x");
  EXPECT_EQ(s.code(), StatusCode::kNotFound);
  EXPECT_NE(s.message().find("does not exist"), std::string::npos);
}

TEST_F(AtomicFileTest, UnwritableFolderIsIoError) {
  if (geteuid() == 0) GTEST_SKIP() << "root can write into read-only folders";
  fs::permissions(dir_, fs::perms::owner_read | fs::perms::owner_exec);
  const Status s = WriteFileAtomically((dir_ / "a.bin").string(), "x");
  fs::permissions(dir_, fs::perms::owner_all);
  EXPECT_EQ(s.code(), StatusCode::kIoError);
}

TEST_F(AtomicFileTest, ProcFolderIsUnwritableEvenForRoot) {
  const Status s = WriteFileAtomically("/proc/pif_atomic_test.bin", "x");
  EXPECT_EQ(s.code(), StatusCode::kIoError) << s.message();
  EXPECT_NE(s.message().find("cannot write"), std::string::npos) << s.message();
}

TEST_F(AtomicFileTest, ReadMissingFileNamesIt) {
  std::string bytes;
  const Status s = ReadFile((dir_ / "missing.txt").string(), &bytes);
  EXPECT_EQ(s.code(), StatusCode::kNotFound);
  EXPECT_NE(s.message().find("missing.txt"), std::string::npos);
}

}  // namespace
}  // namespace pif
