#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <cstddef>
#include <numeric>
#include <vector>

#include "debias/base/for_blocks.hpp"

namespace {

// A sum whose rounding depends on the order of the additions: per-block partial sums combined in
// block order.
double blocked_sum(const std::vector<double>& v, std::size_t block) {
  std::vector<double> parts(debias::base::block_count(v.size(), block), 0.0);
  debias::base::for_blocks(v.size(), block, [&](std::size_t begin, std::size_t end, std::size_t b) {
    for (std::size_t i = begin; i < end; ++i) parts[b] += v[i];
  });
  return std::accumulate(parts.begin(), parts.end(), 0.0);
}

}  // namespace

TEST(ForBlocks, CoversEveryIndexOnceInBlocksOfTheGivenSize) {
  for (std::ptrdiff_t n : {0, 1, 7, 8, 9, 100}) {
    std::vector<int> seen(static_cast<std::size_t>(n), 0);
    debias::base::for_blocks(n, std::ptrdiff_t{8}, [&](std::ptrdiff_t begin, std::ptrdiff_t end) {
      EXPECT_EQ(begin % 8, 0);
      EXPECT_LE(end - begin, 8);
      EXPECT_TRUE(end == n || end - begin == 8);
      for (std::ptrdiff_t i = begin; i < end; ++i) ++seen[static_cast<std::size_t>(i)];
    });
    for (int s : seen) EXPECT_EQ(s, 1);
    EXPECT_EQ(debias::base::block_count(n, 8), (n + 7) / 8);
  }
}

TEST(ForBlocks, SumsDoNotDependOnTheThreadCount) {
  std::vector<double> v(100003);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = 1.0 / static_cast<double>(i + 1) * (i % 2 == 0 ? 1e8 : 1e-8);
  double one_thread = 0.0;
  tbb::task_arena(1).execute([&] { one_thread = blocked_sum(v, 1000); });
  for (int threads : {2, 4, 8}) {
    double many = 0.0;
    tbb::task_arena(threads).execute([&] { many = blocked_sum(v, 1000); });
    EXPECT_EQ(many, one_thread) << threads << " threads";
  }
}
