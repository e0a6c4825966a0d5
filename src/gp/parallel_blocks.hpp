#pragma once
// Fixed-size blocks for tbb::parallel_for: the split never depends on the thread count, so every
// block does the same arithmetic whether it runs on 1 or 16 threads.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstddef>

namespace debias::gp::detail {

/// Calls f(begin, end) for consecutive blocks [begin, end) of [0, n) of at most `block` items.
template <class F>
void for_blocks(std::ptrdiff_t n, std::ptrdiff_t block, F&& f) {
  if (n <= 0) return;
  const std::ptrdiff_t nblocks = (n + block - 1) / block;
  tbb::parallel_for(
      tbb::blocked_range<std::ptrdiff_t>(0, nblocks, 1),
      [&](const tbb::blocked_range<std::ptrdiff_t>& r) {
        for (std::ptrdiff_t b = r.begin(); b != r.end(); ++b) {
          f(b * block, std::min(n, (b + 1) * block));
        }
      },
      tbb::simple_partitioner());
}

}  // namespace debias::gp::detail
