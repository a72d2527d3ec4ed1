#include "gaitlift/core/atomic_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace gaitlift {
namespace {

namespace fs = std::filesystem;

std::string Slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class AtomicFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("gaitlift_atomic_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  size_t Entries() const { return static_cast<size_t>(std::distance(fs::directory_iterator(dir_), fs::directory_iterator())); }
  fs::path dir_;
};

TEST_F(AtomicFileTest, ReplacesContentAndLeavesNoTemporary) {
  const fs::path p = dir_ / "out.csv";
  ASSERT_TRUE(WriteFileAtomically(p.string(), "old\n").ok());
  ASSERT_TRUE(WriteFileAtomically(p.string(), "new content\n").ok());
  EXPECT_EQ(Slurp(p), "new content\n");
  EXPECT_EQ(Entries(), 1u);
}

TEST_F(AtomicFileTest, FailureKeepsTheOldFile) {
  const fs::path p = dir_ / "out.csv";
  ASSERT_TRUE(WriteFileAtomically(p.string(), "old\n").ok());
  // The second file's folder does not exist: nothing may change.
  const Status s = WriteFilesAtomically({{p.string(), "new\n"}, {(dir_ / "missing" / "x.csv").string(), "x"}});
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(Slurp(p), "old\n");
  EXPECT_EQ(Entries(), 1u);
}

TEST_F(AtomicFileTest, CheckOutputPathRefusesInputsAndFolders) {
  const fs::path in = dir_ / "in.csv";
  ASSERT_TRUE(WriteFileAtomically(in.string(), "x").ok());
  EXPECT_FALSE(CheckOutputPath(in.string(), {in.string()}, "-o").ok());
  EXPECT_FALSE(CheckOutputPath(dir_.string(), {}, "-o").ok());
  EXPECT_FALSE(CheckOutputPath((dir_ / "nope" / "a.csv").string(), {}, "-o").ok());
  EXPECT_TRUE(CheckOutputPath((dir_ / "a.csv").string(), {in.string()}, "-o").ok());
}

}  // namespace
}  // namespace gaitlift
