#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <sstream>

#include "debias/base/error.hpp"
#include "debias/io/kitti.hpp"
#include "test_tmpdir.hpp"

namespace fs = std::filesystem;

// Pose files are results like the reports: replaced by a rename, so a hard-linked copy of
// results/ keeps its trajectory, and a failed write is bad input naming the file.
TEST(WritePoses, ReplacesByRenameSoHardLinksKeepTheOldTrajectory) {
  TempDir tmp;
  const fs::path file = tmp.path() / "poses" / "00.txt";
  debias::io::Trajectory one{debias::io::Mat4::Identity()};
  debias::io::write_poses(file, one);
  const std::string first = file_bytes(file);
  EXPECT_EQ(first,
            "1.00000000000000000e+00 0.00000000000000000e+00 0.00000000000000000e+00 0.00000000000000000e+00 "
            "0.00000000000000000e+00 1.00000000000000000e+00 0.00000000000000000e+00 0.00000000000000000e+00 "
            "0.00000000000000000e+00 0.00000000000000000e+00 1.00000000000000000e+00 0.00000000000000000e+00\n");
  fs::create_hard_link(file, tmp.path() / "copy.txt");
  one.push_back(debias::io::Mat4::Identity());
  one.back()(0, 3) = -1.0 / 3.0;
  debias::io::write_poses(file, one);
  EXPECT_EQ(file_bytes(tmp.path() / "copy.txt"), first);
  const auto back = debias::io::read_poses(file);
  ASSERT_EQ(back.size(), 2U);
  EXPECT_EQ(back[1](0, 3), -1.0 / 3.0);  // %.17e round-trips a double
  EXPECT_FALSE(fs::exists(file.string() + ".tmp"));
}

TEST(WritePoses, AnUnwritableFolderIsBadInput) {
  if (geteuid() == 0) GTEST_SKIP() << "root writes into read-only folders";
  TempDir tmp;
  fs::permissions(tmp.path(), fs::perms::owner_read | fs::perms::owner_exec);
  EXPECT_THROW(debias::io::write_poses(tmp.path() / "00.txt", {debias::io::Mat4::Identity()}), debias::InputError);
  fs::permissions(tmp.path(), fs::perms::owner_all);
}

TEST(WritePoses, AFileInPlaceOfTheFolderIsBadInput) {
  TempDir tmp;
  std::ofstream(tmp.path() / "poses") << "not a folder";
  EXPECT_THROW(debias::io::write_poses(tmp.path() / "poses" / "00.txt", {debias::io::Mat4::Identity()}),
               debias::InputError);
}
