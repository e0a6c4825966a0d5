#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <functional>

#include "debias/base/error.hpp"
#include "debias/io/store.hpp"
#include "test_tmpdir.hpp"

using namespace debias;
using namespace debias::io;
namespace fs = std::filesystem;

TEST(Store, RoundTripsMatricesVectorsPosesAndAttributes) {
  TempDir tmp;
  const auto file = tmp.path() / "store" / "00.h5";
  RowMatrixXd m(300, 6);
  m.setRandom();
  RowMatrixXf f(5000, 8);
  f.setRandom();
  geometry::Trajectory poses = {geometry::Mat4::Identity(),
                                geometry::se3_exp((geometry::Vec6() << 1, 2, 3, .1, .2, .3).finished())};
  {
    H5Store s(file, H5Store::Mode::kWrite);
    s.begin_group("errors", "errors", "abc123");
    s.write("errors/xi", m, {"m|rad", "velodyne", "xi = ln(T_gt T_odom^-1)^vee, [rho; phi]"});
    s.write("errors/big", f, {"m", "sensor", ""});
    s.write("errors/poses", poses, {"m", "world<-sensor", "T_w_s"});
    s.write("errors/ids", std::vector<std::int64_t>{1, 2, 3}, {});
    s.set_attribute("errors", "kappa", std::int64_t{5});
    s.commit_group("errors");
  }
  H5Store s(file, H5Store::Mode::kRead);
  EXPECT_TRUE(s.is_complete("errors", "abc123"));
  EXPECT_FALSE(s.is_complete("errors", "other-job"));
  EXPECT_EQ(s.read_matrix("errors/xi"), m);
  EXPECT_EQ(s.read_matrix_f("errors/big"), f);
  const auto back = s.read_poses("errors/poses");
  ASSERT_EQ(back.size(), 2U);
  EXPECT_EQ(back[1], poses[1]);
  EXPECT_EQ(s.read_int64("errors/ids"), (std::vector<std::int64_t>{1, 2, 3}));
  EXPECT_EQ(s.int_attribute("errors", "kappa"), 5);
  EXPECT_EQ(s.string_attribute("errors/xi", "units"), "m|rad");
  EXPECT_EQ(s.string_attribute("errors", "stage"), "errors");
  EXPECT_TRUE(s.has_attribute("/", "software_version"));
  EXPECT_NE(describe_store(file).find("xi  [300 x 6]"), std::string::npos);
}

TEST(Store, InterruptedWriteLeavesThePublishedFileAsItWas) {
  TempDir tmp;
  const auto file = tmp.path() / "odometry.h5";
  {
    H5Store s(file, H5Store::Mode::kWrite);
    s.begin_group("odometry", "odometry", "h1");
    s.write("odometry/t", std::vector<double>{1, 2, 3}, {});
    s.commit_group("odometry");
  }
  {
    H5Store s(file, H5Store::Mode::kWrite);
    s.begin_group("odometry", "odometry", "h2");
    s.write("odometry/t", std::vector<double>{4, 5}, {});
    s.flush();
    // Destroyed without commit_group: what a failed or killed run leaves behind.
  }
  EXPECT_FALSE(fs::exists(tmp.path() / "odometry.h5.writing"));
  {
    H5Store s(file, H5Store::Mode::kRead);
    EXPECT_TRUE(s.is_complete("odometry", "h1"));
    EXPECT_FALSE(s.is_complete("odometry", "h2"));
    EXPECT_EQ(s.read_vector("odometry/t"), (std::vector<double>{1, 2, 3}));
  }
  // A stale temporary file from a killed process (here: garbage) does not stop the next writer.
  std::ofstream(tmp.path() / "odometry.h5.writing") << "half a file";
  {
    H5Store s(file, H5Store::Mode::kWrite);
    s.begin_group("odometry", "odometry", "h3");
    s.write("odometry/t", std::vector<double>{7}, {});
    s.commit_group("odometry");
    EXPECT_THROW(s.write("odometry/u", std::vector<double>{1}, {}), std::logic_error);  // published
  }
  H5Store s(file, H5Store::Mode::kRead);
  EXPECT_TRUE(s.is_complete("odometry", "h3"));
  EXPECT_EQ(s.read_vector("odometry/t"), (std::vector<double>{7}));
}

TEST(Store, CorruptOrMissingFileGivesOneClearError) {
  TempDir tmp;
  const auto file = tmp.path() / "corrupt.h5";
  std::ofstream(file) << "this is not hdf5";
  try {
    H5Store s(file, H5Store::Mode::kRead);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("corrupt.h5"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("corrupt"), std::string::npos);
  }
  EXPECT_THROW(H5Store(tmp.path() / "missing.h5", H5Store::Mode::kRead), InputError);
  H5Store s(tmp.path() / "ok.h5", H5Store::Mode::kWrite);
  EXPECT_THROW((void)s.read_matrix("nothing/here"), InputError);
}

TEST(Store, DamagedMetadataIsAnInputErrorNamingFileAndAdvice) {
  TempDir tmp;
  const auto file = tmp.path() / "s00.h5";
  {
    H5Store s(file, H5Store::Mode::kWrite);
    s.begin_group("odometry", "odometry", "h");
    for (int i = 0; i < 20; ++i) s.write("odometry/d" + std::to_string(i), std::vector<double>{1.0 * i}, {});
    s.commit_group("odometry");
  }
  {
    // What the trial did: 256 zero bytes over the metadata of a finished store.
    std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(2000);
    const std::string zeros(256, '\0');
    f.write(zeros.data(), static_cast<std::streamsize>(zeros.size()));
  }
  auto expect_clean = [&](const std::function<void()>& use) {
    try {
      use();
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("s00.h5"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("delete it"), std::string::npos) << e.what();
    }  // anything else (an H5::Exception, a crash) fails the test
  };
  expect_clean([&] { (void)describe_store(file); });
  expect_clean([&] {
    H5Store s(file, H5Store::Mode::kRead);
    (void)s.is_complete("odometry", "h");
    for (int i = 0; i < 20; ++i) (void)s.read_vector("odometry/d" + std::to_string(i));
  });
  {
    // A writer never reads the old file: recomputing the stage replaces the damaged one.
    H5Store s(file, H5Store::Mode::kWrite);
    s.begin_group("odometry", "odometry", "h");
    s.write("odometry/d0", std::vector<double>{1}, {});
    s.commit_group("odometry");
  }
  EXPECT_FALSE(fs::exists(tmp.path() / "s00.h5.writing"));
  EXPECT_EQ(H5Store(file, H5Store::Mode::kRead).read_vector("odometry/d0"), (std::vector<double>{1}));
}

TEST(Store, CopiesCompressedDatasetsWithTheirAttributesIntoAPartialGroup) {
  TempDir tmp;
  RowMatrixXf big(20000, 7);  // large enough to be chunked and compressed
  big.setRandom();
  {
    H5Store src(tmp.path() / "src.h5", H5Store::Mode::kWrite);
    src.write("keypoints/000003", big, {"m", "sensor", "x y z"});
    src.set_attribute("keypoints/000003", "has_times", std::int64_t{1});
    src.commit_file();
  }
  const H5Store src(tmp.path() / "src.h5", H5Store::Mode::kRead);
  {
    H5Store dst(tmp.path() / "dst.h5", H5Store::Mode::kWrite);
    dst.begin_group("extract", "extract", "h");
    dst.write("extract/keypoints/000003", RowMatrixXf(RowMatrixXf::Zero(2, 2)), {});  // replaced by the copy
    dst.copy_from(src, "keypoints/000003", "extract/keypoints/000003");
    EXPECT_THROW(dst.copy_from(src, "keypoints/000004", "extract/keypoints/000004"), InputError);
    dst.commit_group("extract");
  }
  const H5Store dst(tmp.path() / "dst.h5", H5Store::Mode::kRead);
  EXPECT_EQ(dst.read_matrix_f("extract/keypoints/000003"), big);
  EXPECT_EQ(dst.int_attribute("extract/keypoints/000003", "has_times"), 1);
  EXPECT_EQ(dst.string_attribute("extract/keypoints/000003", "units"), "m");
  EXPECT_FALSE(dst.exists("extract/keypoints/000004"));
}

TEST(Store, RewritingAFileTenTimesLeavesItNoLarger) {
  TempDir tmp;
  const auto file = tmp.path() / "errors.h5";
  auto write = [&](const std::string& hash) {
    H5Store s(file, H5Store::Mode::kWrite);
    s.begin_group("errors", "errors", hash);
    s.write("errors/xi", RowMatrixXd(RowMatrixXd::Random(2000, 6)), {});
    s.commit_group("errors");
  };
  write("h0");
  const auto before = fs::last_write_time(file);
  const auto one = fs::file_size(file);
  {
    H5Store s(file, H5Store::Mode::kWrite);
    s.begin_group("errors", "errors", "h1");
    EXPECT_EQ(fs::last_write_time(file), before);  // nothing published until the commit
  }
  for (int i = 1; i <= 10; ++i) write(std::to_string(i));  // (a "h" + prefix trips GCC 12's -Wrestrict)
  EXPECT_LE(fs::file_size(file), one);
  EXPECT_TRUE(H5Store(file, H5Store::Mode::kRead).is_complete("errors", "10"));
}

TEST(Store, ExternalLinksMakeOneEntryPointToSeveralFiles) {
  TempDir tmp;
  for (const std::string g : {"extract", "odometry"}) {
    H5Store s(tmp.path() / "00" / (g + ".h5"), H5Store::Mode::kWrite);
    s.begin_group(g, g, "h");
    s.write(g + "/v", std::vector<double>{g == "extract" ? 1.0 : 2.0}, {});
    s.commit_group(g);
  }
  {
    H5Store index(tmp.path() / "00.h5", H5Store::Mode::kWrite);
    index.link_external("extract", "00/extract.h5", "/extract");
    index.link_external("odometry", "00/odometry.h5", "/odometry");
    index.commit_file();
  }
  const H5Store index(tmp.path() / "00.h5", H5Store::Mode::kRead);
  EXPECT_TRUE(index.is_complete("odometry", "h"));
  EXPECT_EQ(index.read_vector("odometry/v"), (std::vector<double>{2.0}));
  EXPECT_TRUE(index.exists("extract/v"));
  EXPECT_EQ(index.external_target("extract"), "00/extract.h5:/extract");
  EXPECT_EQ(index.external_target("extract/v"), "");
  EXPECT_NE(describe_store(tmp.path() / "00.h5").find("odometry/  -> 00/odometry.h5:/odometry"), std::string::npos);
}

namespace {
// A store like extract.h5: per-frame keypoints (many datasets alike), features and stats.
fs::path write_extract_like(const fs::path& dir) {
  const fs::path file = dir / "extract.h5";
  H5Store s(file, H5Store::Mode::kWrite);
  s.begin_group("extract", "extract", "abc123");
  for (int k = 0; k < 20; ++k) {
    char name[16];
    std::snprintf(name, sizeof name, "%06d", k);
    RowMatrixXf kp = RowMatrixXf::Constant(5 + k, 4, 1.0F);
    s.write(std::string("extract/keypoints/") + name, kp, {"m", "sensor", ""});
  }
  const RowMatrixXd normals = RowMatrixXd::Zero(2000, 3);
  s.write("extract/features/normals3", normals, {"1", "sensor", ""});
  s.write("extract/stats", std::vector<std::int64_t>{1, 2, 3}, {});
  s.commit_group("extract");
  return file;
}
}  // namespace

// The default listing is a summary: a group of many per-frame datasets is one line with their
// count, names and shape range; --all lists each; a group argument lists only that group.
TEST(Store, InspectSummarisesManyDatasetsAndListsAllOnRequest) {
  TempDir tmp;
  const fs::path file = write_extract_like(tmp.path());
  const std::string summary = describe_store(file);
  EXPECT_NE(summary.find("keypoints/  20 datasets 000000 .. 000019, [5..24 x 4], float32, none, units m\n"),
            std::string::npos)
      << summary;
  EXPECT_NE(summary.find("normals3  [2000 x 3]  float64, shuffle + gzip 1, units 1\n"), std::string::npos) << summary;
  EXPECT_NE(summary.find("stats  [3]  int64, none, units 1\n"), std::string::npos) << summary;
  EXPECT_EQ(summary.find("000007"), std::string::npos) << summary;
  EXPECT_EQ(summary.find('@'), std::string::npos) << summary;

  const std::string all = describe_store(file, {true, "/"});
  EXPECT_NE(all.find("000007  [12 x 4]\n"), std::string::npos) << all;
  EXPECT_NE(all.find("@software_version = "), std::string::npos) << all;
  EXPECT_GT(std::count(all.begin(), all.end(), '\n'), 20 * 4);

  const std::string one = describe_store(file, {false, "/extract/features"});
  EXPECT_EQ(one, file.string() + ":/extract/features\nnormals3  [2000 x 3]  float64, shuffle + gzip 1, units 1\n");
  EXPECT_THROW((void)describe_store(file, {false, "/extract/nothing"}), InputError);
  EXPECT_THROW((void)describe_store(file, {false, "/extract/stats"}), InputError);
}
