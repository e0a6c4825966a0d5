#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>

#include "debias/pipeline/dataset.hpp"
#include "test_tmpdir.hpp"

namespace fs = std::filesystem;
using debias::pipeline::content_identity;
using debias::pipeline::file_identity;

namespace {
void write(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }
}  // namespace

// A poses file copied to a new machine (or a fresh checkout of the shared data) has a new mtime
// and the same content: the stages that read it must stay current, or every store of a suite is
// recomputed for nothing. A change of content, even of the same size, must show.
TEST(InputIdentity, SmallTextFilesAreKnownByTheirContentNotTheirTime) {
  TempDir dir;
  const fs::path poses = dir.path() / "poses" / "07.txt";
  fs::create_directories(poses.parent_path());
  write(poses, "1 0 0 0 0 1 0 0 0 0 1 0\n");
  const std::string before = content_identity(poses, dir.path());
  const std::string stamp_before = file_identity(poses, dir.path());
  fs::last_write_time(poses, fs::last_write_time(poses) + std::chrono::hours(24));
  EXPECT_EQ(content_identity(poses, dir.path()), before);
  EXPECT_NE(file_identity(poses, dir.path()), stamp_before);  // what scans are still keyed by
  write(poses, "1 0 0 0 0 1 0 0 0 0 1 5\n");                  // the same size, another pose
  EXPECT_NE(content_identity(poses, dir.path()), before);
  EXPECT_EQ(before.rfind("poses/07.txt ", 0), 0U) << before;  // named relative to the root
  EXPECT_EQ(content_identity(dir.path() / "none.txt", dir.path()), "none.txt missing");
}
