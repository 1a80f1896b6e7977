#pragma once
/// The worker threads of one run: a oneTBB arena of a fixed size, static-partitioned parallel
/// loops over [0, n), and self-balancing loops cut into one part per thread. Loops over
/// particles or contacts write disjoint slots, so the results do not depend on the number of
/// threads or on where the parts are cut.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstddef>
#include <vector>

namespace sdem {

class Parallel {
 public:
  /// The loops of a step that cut their work into one part per thread, each with its own shares.
  enum class Loop { kick, pairs, gather };
  static constexpr int kLoops = 3;

  /// threads <= 0: all cores.
  explicit Parallel(int threads)
      : arena_(threads > 0 ? threads : tbb::task_arena::automatic), threads_(std::max(1, arena_.max_concurrency())) {
    for (Shares& s : shares_) s = Shares(threads_);
    part_result_.assign(static_cast<std::size_t>(threads_), 0.0);
    last_.assign(static_cast<std::size_t>(threads_), 0.0);
    busy_.assign(static_cast<std::size_t>(threads_), 0.0);
  }

  int threads() const noexcept { return threads_; }

  /// body(begin, end) over blocks of [0, n) of at least `grain` items.
  template <class F>
  void for_range(std::size_t n, std::size_t grain, F&& body) {
    arena_.execute([&] {
      tbb::parallel_for(
          tbb::blocked_range<std::size_t>(0, n, grain),
          [&](const tbb::blocked_range<std::size_t>& r) { body(r.begin(), r.end()); }, tbb::static_partitioner());
    });
  }

  /// The start of part t of [0, n) cut by the shares of `loop` (part t about share t of n; the
  /// inner cuts multiples of `align`). part_begin(loop, n, align, threads()) == n.
  std::size_t part_begin(Loop loop, std::size_t n, std::size_t align, int t) const noexcept {
    return shares_[static_cast<int>(loop)].begin(n, align, t);
  }

  /// body(t, cut[t], cut[t + 1]) for t < threads(), one task per part, timed (busy time per
  /// part, for balance). With the static partitioner part t runs on the same arena slot in every
  /// call, so measured speeds follow the threads: on a machine whose cores run at different
  /// speeds (a VM's vCPUs often do), the faster one can be given the larger part.
  /// One thread: body(0, cut[0], cut[1]) directly.
  template <class F>
  void for_cuts(const std::size_t* cut, F&& body) {
    if (threads_ == 1) {
      body(0, cut[0], cut[1]);
      return;
    }
    arena_.execute([&] {
      tbb::parallel_for(
          tbb::blocked_range<int>(0, threads_, 1),
          [&](const tbb::blocked_range<int>& r) {
            for (int t = r.begin(); t != r.end(); ++t) {
              const auto start = std::chrono::steady_clock::now();
              body(t, cut[t], cut[t + 1]);
              const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
              last_[t] = s;
              busy_[t] += s;
            }
          },
          tbb::static_partitioner());
    });
  }

  /// for_cuts over [0, n) cut by the shares of `loop` (part_begin), which then follow the parts'
  /// measured speeds in this call.
  template <class F>
  void for_parts(Loop loop, std::size_t n, std::size_t align, F&& body) {
    cut_.resize(static_cast<std::size_t>(threads_) + 1);
    for (int t = 0; t <= threads_; ++t) cut_[t] = part_begin(loop, n, align, t);
    for_cuts(cut_.data(), body);
    if (threads_ > 1) shares_[static_cast<int>(loop)].observe(cut_.data(), last_.data());
  }

  /// The shares of `loop` follow the speeds of parts cut at `cut` that kept the threads busy for
  /// their busy time since the last balance or forget_busy (every for_cuts since: the parts of
  /// several loops, each thread's items in proportion, e.g. a step's pairs and the spheres they
  /// start with).
  void balance(Loop loop, const std::size_t* cut) {
    if (threads_ > 1) shares_[static_cast<int>(loop)].observe(cut, busy_.data());
    forget_busy();
  }
  void forget_busy() noexcept { std::fill(busy_.begin(), busy_.end(), 0.0); }

  /// One value per part for the loops' results (sized threads()).
  std::vector<double>& part_results() noexcept { return part_result_; }

 private:
  // One loop's shares of the work [-], equal at first, then following the parts' measured speeds:
  // a running mean of items per second, each sample clipped to within 25 % of it (one
  // pre-empted step does not throw the split off).
  struct Shares {
    Shares() = default;
    explicit Shares(int parts) : end(static_cast<std::size_t>(parts)), speed(static_cast<std::size_t>(parts), 0.0) {
      for (int t = 0; t < parts; ++t) end[t] = static_cast<double>(t + 1) / parts;
    }
    std::size_t begin(std::size_t n, std::size_t align, int t) const noexcept {
      if (t <= 0) return 0;
      if (t >= static_cast<int>(end.size())) return n;
      const std::size_t at = static_cast<std::size_t>(end[t - 1] * static_cast<double>(n));
      return std::min(n, at / align * align);
    }
    void observe(const std::size_t* cut, const double* seconds) noexcept {
      const std::size_t parts = end.size();
      for (std::size_t t = 0; t < parts; ++t) {
        if (!(seconds[t] > 0.0) || cut[t + 1] <= cut[t]) return;  // an empty part: keep the shares
      }
      double total = 0.0;
      for (std::size_t t = 0; t < parts; ++t) {
        const double sample = static_cast<double>(cut[t + 1] - cut[t]) / seconds[t];
        double& s = speed[t];
        s = s == 0.0 ? sample : 0.8 * s + 0.2 * std::clamp(sample, 0.75 * s, 1.25 * s);
        total += s;
      }
      double sum = 0.0;
      for (std::size_t t = 0; t < parts; ++t) end[t] = (sum += speed[t] / total);
      end[parts - 1] = 1.0;
    }
    std::vector<double> end;    // cumulative shares [-]: part t ends at end[t] of n
    std::vector<double> speed;  // running mean of each part's items per second [1/s]
  };

  tbb::task_arena arena_;
  int threads_;
  std::array<Shares, kLoops> shares_;
  std::vector<std::size_t> cut_;
  std::vector<double> part_result_;
  std::vector<double> last_;  // each part's time in the last for_cuts [s]
  std::vector<double> busy_;  // and summed since the last balance [s]
};

}  // namespace sdem
