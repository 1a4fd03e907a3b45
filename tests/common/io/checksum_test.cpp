#include "common/io/checksum.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "common/core/error.hpp"
#include "tests/common/io/temp_folder.hpp"

namespace valvesim::io {
namespace {

using ChecksumTest = testing::TempFolderTest;

// FNV-1a 64 reference values (Fowler, Noll, Vo; the published test vectors of the FNV page,
// http://www.isthe.com/chongo/tech/comp/fnv/: "" -> cbf29ce484222325, "a" -> af63dc4c8601ec8c,
// "foobar" -> 85944171f73967e8).
TEST_F(ChecksumTest, MatchesThePublishedFnv1aVectors) {
  spit(dir() / "empty", "");
  spit(dir() / "a", "a");
  spit(dir() / "foobar", "foobar");
  EXPECT_EQ(file_checksum(dir() / "empty"), 0xcbf29ce484222325ULL);
  EXPECT_EQ(file_checksum(dir() / "a"), 0xaf63dc4c8601ec8cULL);
  EXPECT_EQ(file_checksum(dir() / "foobar"), 0x85944171f73967e8ULL);
}

TEST_F(ChecksumTest, ManifestDetectsAChangedATruncatedAndAMissingFile) {
  const std::string content(100000, 'x');
  spit(dir() / "state.h5", content);
  spit(dir() / "state.coupling.h5", "coupled");
  const auto manifest = dir() / "state.checksums";
  write_checksums(manifest, {dir() / "state.h5", dir() / "state.coupling.h5"});
  EXPECT_EQ(verify_checksums(manifest), "");

  std::string changed = content;
  changed[54321] = 'y';
  spit(dir() / "state.h5", changed);
  EXPECT_NE(verify_checksums(manifest).find("state.h5: checksum"), std::string::npos)
      << verify_checksums(manifest);

  spit(dir() / "state.h5", content.substr(0, 5000));
  EXPECT_EQ(verify_checksums(manifest), "state.h5: 5000 bytes, the manifest says 100000");

  spit(dir() / "state.h5", content);
  EXPECT_EQ(verify_checksums(manifest), "");
  std::filesystem::remove(dir() / "state.coupling.h5");
  EXPECT_EQ(verify_checksums(manifest), "state.coupling.h5: missing");
}

TEST_F(ChecksumTest, MalformedManifestAndUnreadableFileAreReported) {
  spit(dir() / "bad.checksums", "sha1 1234 5 file\n");
  EXPECT_NE(verify_checksums(dir() / "bad.checksums").find("not a checksum line"),
            std::string::npos);
  EXPECT_THROW(verify_checksums(dir() / "none.checksums"), Error);
  EXPECT_THROW(file_checksum(dir() / "none"), Error);
}

}  // namespace
}  // namespace valvesim::io
