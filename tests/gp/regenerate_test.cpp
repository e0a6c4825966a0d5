// The committed fixtures must be what scripts/gp_fixtures.py produces: when Debian's sklearn is
// installed, regenerate the fixed-hyperparameter part into a temporary folder and compare.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "fixture.hpp"

namespace debias::gp {
namespace {

TEST(Fixtures, RegeneratedBySklearnMatchCommitted) {
  if (std::system("/usr/bin/python3 -c 'import sklearn' > /dev/null 2>&1") != 0) {
    GTEST_SKIP() << "scikit-learn not installed";
  }
  const auto dir = std::filesystem::temp_directory_path() / "debias_gp_fixtures";
  std::filesystem::remove_all(dir);
  const std::string cmd = std::string("/usr/bin/python3 ") + DEBIAS_SOURCE_DIR +
                          "/scripts/gp_fixtures.py --fixed-only " + dir.string() + " > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  for (const char* file : {"sklearn_d3.txt", "sklearn_d16.txt"}) {
    const auto fresh = test::load_fixture(file, dir.string());
    const auto committed = test::load_fixture(file);
    for (const char* key : {"X", "y", "lml_fixed", "grad_fixed", "mean_fixed", "std_fixed"}) {
      const Eigen::MatrixXd a = fresh[key], b = committed[key];
      ASSERT_EQ(a.rows(), b.rows()) << file << " " << key;
      EXPECT_LE((a - b).cwiseAbs().maxCoeff(), 1e-9 * std::max(1.0, b.cwiseAbs().maxCoeff())) << file << " " << key;
    }
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace debias::gp
