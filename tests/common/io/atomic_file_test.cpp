#include "common/io/atomic_file.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <string>

#include "common/core/error.hpp"
#include "tests/common/io/temp_folder.hpp"

namespace valvesim::io {
namespace {

using AtomicFileTest = testing::TempFolderTest;

TEST_F(AtomicFileTest, TargetAppearsOnlyOnCommit) {
  const auto target = dir() / "result.txt";
  AtomicFile file(target);
  EXPECT_EQ(file.temp_path().parent_path(), target.parent_path());
  EXPECT_EQ(file.temp_path().filename().string().rfind(
                "result.txt.tmp." + std::to_string(::getpid()) + ".", 0),
            0u)
      << file.temp_path();
  spit(file.temp_path(), "complete\n");
  EXPECT_FALSE(std::filesystem::exists(target));
  EXPECT_TRUE(std::filesystem::exists(file.temp_path()));
  file.commit();
  EXPECT_TRUE(file.committed());
  EXPECT_EQ(slurp(target), "complete\n");
  EXPECT_FALSE(std::filesystem::exists(file.temp_path()));
  EXPECT_EQ(listing(), std::vector<std::string>{"result.txt"});
}

TEST_F(AtomicFileTest, TempNamesAreUnique) {
  const auto target = dir() / "x.dat";
  AtomicFile a(target);
  AtomicFile b(target);
  EXPECT_NE(a.temp_path(), b.temp_path());
}

TEST_F(AtomicFileTest, DestructorWithoutCommitRemovesTempAndKeepsOldTarget) {
  const auto target = dir() / "result.txt";
  spit(target, "old complete version\n");
  std::filesystem::path temp;
  {
    AtomicFile file(target);
    temp = file.temp_path();
    spit(temp, "half-writ");
    ASSERT_TRUE(std::filesystem::exists(temp));
  }
  EXPECT_FALSE(std::filesystem::exists(temp));
  EXPECT_EQ(slurp(target), "old complete version\n");
  EXPECT_EQ(listing(), std::vector<std::string>{"result.txt"});
}

TEST_F(AtomicFileTest, CreatesMissingFolders) {
  const auto target = dir() / "a" / "b" / "c.txt";
  write_text_atomic(target, "hello");
  EXPECT_EQ(slurp(target), "hello");
  EXPECT_EQ(listing(dir() / "a" / "b"), std::vector<std::string>{"c.txt"});
}

TEST_F(AtomicFileTest, WriteTextAtomicReplacesExistingFile) {
  const auto target = dir() / "t.txt";
  write_text_atomic(target, "first");
  write_text_atomic(target, "second");
  EXPECT_EQ(slurp(target), "second");
  EXPECT_EQ(listing(), std::vector<std::string>{"t.txt"});
}

TEST_F(AtomicFileTest, FolderUnderRegularFileIsAnErrorNamingThePath) {
  const auto target = blocker() / "sub" / "out.txt";
  try {
    write_text_atomic(target, "x");
    FAIL() << "expected valvesim::Error";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(target.string()), std::string::npos) << what;
    EXPECT_NE(what.find("Not a directory"), std::string::npos) << what;  // strerror(ENOTDIR)
    EXPECT_FALSE(e.fix().empty());
  }
}

TEST_F(AtomicFileTest, CommitWithoutTempFileIsAnError) {
  const auto target = dir() / "never_written.txt";
  AtomicFile file(target);
  try {
    file.commit();
    FAIL() << "expected valvesim::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(target.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("No such file"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(target));
}

// A staged folder appears only on commit, replaces an existing one as a whole, accepts a
// trailing slash, and leaves nothing behind when not committed.
TEST_F(AtomicFileTest, StagedFolderReplacesTheWholeFolder) {
  namespace fs = std::filesystem;
  const fs::path target = dir() / "patient";
  {
    StagedFolder staged(target.string() + "/");
    EXPECT_EQ(staged.target(), target);
    std::ofstream(staged.staging() / "a.txt") << "first";
    EXPECT_FALSE(fs::exists(target));
    staged.commit();
  }
  EXPECT_TRUE(fs::exists(target / "a.txt"));
  {
    StagedFolder staged(target);
    std::ofstream(staged.staging() / "b.txt") << "second";
    staged.commit();
  }
  EXPECT_FALSE(fs::exists(target / "a.txt"));  // replaced, not merged
  EXPECT_TRUE(fs::exists(target / "b.txt"));
  fs::path staging;
  {
    StagedFolder abandoned(target);
    staging = abandoned.staging();
    std::ofstream(staging / "c.txt") << "never committed";
  }
  EXPECT_FALSE(fs::exists(staging));
  EXPECT_TRUE(fs::exists(target / "b.txt"));
  for (const auto& entry : fs::directory_iterator(dir())) {
    EXPECT_EQ(entry.path().filename(), "patient") << entry.path();
  }
}

}  // namespace
}  // namespace valvesim::io
