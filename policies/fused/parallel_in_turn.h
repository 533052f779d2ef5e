#pragma once

#include <ATen/Parallel.h>

#include <algorithm>
#include <atomic>
#include <cstdint>

namespace guidedrl::dense {

// f(first, last) over [0, count), on the ATen threads when count > grain, in chunks that the
// threads take in turn as they come free, instead of a fixed share each: a thread that the VM
// slows, or that leaves libgomp's wait late, then does less. Each chunk is a share of what is
// left (guided scheduling), and at least `min_chunk` (at least 1): 43 row blocks take 14 claims
// on two threads, where claiming them one at a time made a quiet two-thread update up to 2 %
// slower. Where the chunks are independent (a product's row blocks) the results do not depend on
// which thread took which.
template <class F>
void parallel_in_turn(int64_t count, int64_t grain, int64_t min_chunk, const F& f) {
  const int64_t threads = at::get_num_threads();
  if (count <= grain || threads <= 1 || at::in_parallel_region()) {
    f(0, count);
    return;
  }
  std::atomic<int64_t> next{0};
  at::parallel_for(0, threads, 1, [&](int64_t, int64_t) {
    int64_t first = next.load();
    while (first < count) {
      const int64_t size = std::max({int64_t{1}, min_chunk, (count - first) / (2 * threads)});
      // On failure `first` is reloaded with the current claim, and the size is taken again.
      if (next.compare_exchange_weak(first, first + size)) {
        f(first, std::min(count, first + size));
        first = next.load();
      }
    }
  });
}

}  // namespace guidedrl::dense
