#pragma once
/// The worker threads of one run: loops over [0, n) cut into one part per thread, equal or
/// self-balancing (each loop its own shares), run by a team of threads that stays awake between
/// the loops of a step (Team). Loops over particles or contacts write disjoint slots, so
/// the results do not depend on the number of threads or on where the parts are cut.
#include "engine/core/team.hpp"

#include <tbb/info.h>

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
      : threads_(threads > 0 ? threads : std::max(1, tbb::info::default_concurrency())), team_(threads_) {
    for (Shares& s : shares_) s = Shares(threads_);
    part_result_.assign(static_cast<std::size_t>(threads_), 0.0);
    last_.assign(static_cast<std::size_t>(threads_), 0.0);
  }

  int threads() const noexcept { return threads_; }

  /// body(begin, end) over one part per thread of [0, n), each of at least `grain` items (fewer
  /// parts when n is small).
  template <class F>
  void for_range(std::size_t n, std::size_t grain, F&& body) {
    const std::size_t parts = std::clamp<std::size_t>(n / std::max<std::size_t>(grain, 1), 1, threads_);
    if (parts == 1) {
      if (n > 0) body(std::size_t{0}, n);
      return;
    }
    auto part = [&](int t) {
      const std::size_t u = static_cast<std::size_t>(t);
      if (u < parts) body(n * u / parts, n * (u + 1) / parts);
    };
    team_.run(part);
  }

  /// The start of part t of [0, n) cut by the shares of `loop` (part t about share t of n; the
  /// inner cuts multiples of `align`). part_begin(loop, n, align, threads()) == n.
  std::size_t part_begin(Loop loop, std::size_t n, std::size_t align, int t) const noexcept {
    return shares_[static_cast<int>(loop)].begin(n, align, t);
  }

  /// body(t, cut[t], cut[t + 1]) for t < threads(), part t on the team's thread t, timed (for
  /// balance). Part t runs on the same thread in every call (unless that thread is held up:
  /// Team), so measured speeds follow the threads: on a machine whose cores run at different
  /// speeds (a VM's vCPUs often do), the faster one can be given the larger part.
  /// One thread: body(0, cut[0], cut[1]) directly.
  template <class F>
  void for_cuts(const std::size_t* cut, F&& body) {
    if (threads_ == 1) {
      body(0, cut[0], cut[1]);
      return;
    }
    auto part = [&](int t) {
      const auto start = std::chrono::steady_clock::now();
      body(t, cut[t], cut[t + 1]);
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      last_[t] = s;
    };
    team_.run(part);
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

  /// The shares of `loop` follow the speeds of the parts of the last for_cuts, cut at `cut` (for
  /// loops whose cuts the caller keeps, e.g. the pair ranges, planned at these shares).
  void observe(Loop loop, const std::size_t* cut) {
    if (threads_ > 1) shares_[static_cast<int>(loop)].observe(cut, last_.data());
  }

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

  int threads_;
  Team team_;
  std::array<Shares, kLoops> shares_;
  std::vector<std::size_t> cut_;
  std::vector<double> part_result_;
  std::vector<double> last_;  // each part's time in the last for_cuts [s]
};

}  // namespace sdem
