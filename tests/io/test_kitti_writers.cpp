#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <string>

#include "debias/base/error.hpp"
#include "debias/io/kitti.hpp"
#include "test_tmpdir.hpp"

namespace fs = std::filesystem;
namespace io = debias::io;

namespace {

// Every KITTI writer, as a call that writes one small file at `path`.
const std::vector<std::pair<std::string, std::function<void(const fs::path&)>>>& writers() {
  static const std::vector<std::pair<std::string, std::function<void(const fs::path&)>>> w = {
      {"scan",
       [](const fs::path& p) {
         io::Scan scan;
         scan.points.push_back({1.0F, 2.0F, 3.0F, 0.5F});
         io::write_velodyne_bin(p, scan);
       }},
      {"point times",
       [](const fs::path& p) {
         io::write_point_times(p, {0.01F, -0.02F});
       }},
      {"calibration", [](const fs::path& p) { io::write_calib(p, io::Calibration{}); }},
      {"times",
       [](const fs::path& p) {
         io::write_times(p, {0.0, 0.1});
       }},
  };
  return w;
}

}  // namespace

// An output path the user gave that cannot be written is bad input (exit 2), named in the message.
TEST(KittiWriters, AFileInPlaceOfTheFolderIsBadInputNamingThePath) {
  TempDir tmp;
  std::ofstream(tmp.path() / "sequence") << "not a folder";
  for (const auto& [what, write] : writers()) {
    const fs::path target = tmp.path() / "sequence" / "out";
    try {
      write(target);
      ADD_FAILURE() << what << ": no error for " << target;
    } catch (const debias::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(target.string()), std::string::npos) << what << ": " << e.what();
    }
  }
}

// Like every result file: replaced by a rename, so a hard-linked copy keeps the old content.
TEST(KittiWriters, ReplaceByRenameSoHardLinksKeepTheOldFile) {
  TempDir tmp;
  for (const auto& [what, write] : writers()) {
    const fs::path file = tmp.path() / "seq" / what;
    write(file);
    const std::string first = file_bytes(file);
    ASSERT_FALSE(first.empty()) << what;
    fs::create_hard_link(file, tmp.path() / (what + ".link"));
    write(file);
    EXPECT_EQ(file_bytes(file), first) << what;
    EXPECT_EQ(fs::hard_link_count(file), 1U) << what;
    EXPECT_EQ(file_bytes(tmp.path() / (what + ".link")), first) << what;
    EXPECT_FALSE(fs::exists(file.string() + ".tmp")) << what;
  }
}

TEST(KittiWriters, TextFormatsAreUnchanged) {
  TempDir tmp;
  io::write_times(tmp.path() / "times.txt", {0.0, 0.103526});
  EXPECT_EQ(file_bytes(tmp.path() / "times.txt"), "0.000000e+00\n1.035260e-01\n");
  io::Calibration calib;
  calib.projection_names = {"P0"};
  calib.projections = {Eigen::Matrix<double, 3, 4>::Zero()};
  calib.projections[0](0, 0) = 718.856;
  io::write_calib(tmp.path() / "calib.txt", calib);
  const std::string zero = " 0.000000000000e+00", one = " 1.000000000000e+00";
  EXPECT_EQ(file_bytes(tmp.path() / "calib.txt"),
            "P0: 7.188560000000e+02" + zero + zero + zero + zero + zero + zero + zero + zero + zero + zero + zero +
                "\nTr:" + one + zero + zero + zero + zero + one + zero + zero + zero + zero + one + zero + "\n");
  const auto back = io::read_calib(tmp.path() / "calib.txt");
  EXPECT_EQ(back.projections[0](0, 0), 718.856);
}
