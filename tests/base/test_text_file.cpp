#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "debias/base/text_file.hpp"
#include "test_tmpdir.hpp"

namespace fs = std::filesystem;

TEST(TextFile, ReplacesByRenameSoHardLinksKeepTheOldContent) {
  TempDir tmp;
  const fs::path report = tmp.path() / "results" / "report.md";  // parent folders created
  debias::base::write_file_atomically(report, "first\n");
  EXPECT_EQ(file_bytes(report), "first\n");
  const fs::path copy = tmp.path() / "copy.md";
  fs::create_hard_link(report, copy);  // what `cp -al results/ backup/` makes
  debias::base::write_file_atomically(report, std::string("second\0binary", 13));
  EXPECT_EQ(file_bytes(report), std::string("second\0binary", 13));
  EXPECT_EQ(file_bytes(copy), "first\n");
  EXPECT_FALSE(fs::exists(report.string() + ".tmp"));
}

TEST(TextFile, UnwritablePlaceGivesAnErrorNamingTheFile) {
  TempDir tmp;
  const fs::path blocker = tmp.path() / "not_a_dir";
  debias::base::write_file_atomically(blocker, "x");
  try {
    debias::base::write_file_atomically(blocker / "report.md", "y");
    FAIL() << "expected an error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("not_a_dir"), std::string::npos) << e.what();
  }
}
