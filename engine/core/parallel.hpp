#pragma once
/// The worker threads of one run: a oneTBB arena of a fixed size, and a static-partitioned
/// parallel loop over [0, n). Loops over particles or contacts write disjoint slots, so the
/// results do not depend on the number of threads.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cstddef>

namespace sdem {

class Parallel {
 public:
  /// threads <= 0: all cores.
  explicit Parallel(int threads) : arena_(threads > 0 ? threads : tbb::task_arena::automatic) {}

  int threads() { return arena_.max_concurrency(); }

  /// body(begin, end) over blocks of [0, n) of at least `grain` items.
  template <class F>
  void for_range(std::size_t n, std::size_t grain, F&& body) {
    arena_.execute([&] {
      tbb::parallel_for(
          tbb::blocked_range<std::size_t>(0, n, grain),
          [&](const tbb::blocked_range<std::size_t>& r) { body(r.begin(), r.end()); }, tbb::static_partitioner());
    });
  }

  /// The maximum of body(begin, end, acc) over blocks of [0, n) (max is order-independent).
  template <class F>
  double max_over(std::size_t n, std::size_t grain, F&& body) {
    return arena_.execute([&] {
      return tbb::parallel_reduce(
          tbb::blocked_range<std::size_t>(0, n, grain), 0.0,
          [&](const tbb::blocked_range<std::size_t>& r, double acc) { return body(r.begin(), r.end(), acc); },
          [](double a, double b) { return std::max(a, b); });
    });
  }

 private:
  tbb::task_arena arena_;
};

}  // namespace sdem
