#pragma once
// Fixed-size blocks for tbb::parallel_for: the split never depends on the thread count, so every
// block does the same arithmetic, and a reduction that fills one slot per block and combines the
// slots in block order gives the same sums on 1 or 16 threads.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <concepts>
#include <type_traits>

namespace debias::base {

/// Number of blocks of at most `block` items that cover [0, n).
template <std::integral I>
[[nodiscard]] constexpr I block_count(I n, std::type_identity_t<I> block) {
  return n <= 0 ? I{0} : (n + block - 1) / block;
}

/// Calls f(begin, end, block_index), or f(begin, end), for consecutive blocks [begin, end) of
/// [0, n) of at most `block` items, in parallel; block_index is the slot of a per-block result.
template <std::integral I, class F>
void for_blocks(I n, std::type_identity_t<I> block, F&& f) {
  const I nblocks = block_count(n, block);
  if (nblocks == 0) return;
  tbb::parallel_for(
      tbb::blocked_range<I>(0, nblocks, 1),
      [&](const tbb::blocked_range<I>& r) {
        for (I b = r.begin(); b != r.end(); ++b) {
          const I begin = b * block, end = std::min(n, (b + 1) * block);
          if constexpr (std::is_invocable_v<F&, I, I, I>) {
            f(begin, end, b);
          } else {
            f(begin, end);
          }
        }
      },
      tbb::simple_partitioner());
}

}  // namespace debias::base
