#pragma once
/// A team of threads for the loops of one run: the calling thread posts a job of one part per
/// thread and runs part 0; worker t runs part t. Between jobs the workers wait spinning for a
/// while (kSpin), then asleep. A step posts three jobs a few microseconds apart.
///
/// A part is claimed before it runs: when its worker has not taken it by the time the calling
/// thread has finished part 0, the calling thread runs it itself. A virtual machine's vCPU is now
/// and then taken away for milliseconds, and a part waiting for it would hold up the step
/// (docs/notes/performance-journal.md, "Issue 15, seventh part"). Which thread runs a part never
/// changes what it computes, so the results stay the same bits. Parts must not post jobs.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <exception>
#include <thread>
#include <utility>
#include <vector>

namespace sdem {

class Team {
 public:
  /// How long a worker spins for the next job before sleeping [us] (a step's serial sections are
  /// shorter; between runs the workers sleep).
  static constexpr std::chrono::microseconds kSpin{200};
  /// How long the calling thread spins for the workers' parts before it yields its core between
  /// checks [us] (more threads than cores).
  static constexpr std::chrono::microseconds kYield{1000};

  explicit Team(int threads) : threads_(std::max(1, threads)), claimed_(static_cast<std::size_t>(threads_)) {
    workers_.reserve(static_cast<std::size_t>(threads_ - 1));
    for (int t = 1; t < threads_; ++t) workers_.emplace_back([this, t] { serve(t); });
  }
  Team(const Team&) = delete;
  Team& operator=(const Team&) = delete;
  ~Team() {
    stop_.store(true, std::memory_order_relaxed);
    post();
    for (std::thread& w : workers_) w.join();
  }

  int threads() const noexcept { return threads_; }

  /// part(t) once for every t < threads(); returns when all have run. The first exception of a
  /// part is rethrown here.
  template <class F>
  void run(F& part) {
    if (threads_ == 1) {
      part(0);
      return;
    }
    job_ = &part;
    invoke_ = [](void* f, int t) { (*static_cast<F*>(f))(t); };
    pending_.store(threads_ - 1, std::memory_order_relaxed);
    const std::uint64_t job = post();
    attempt(part, 0);
    for (int t = 1; t < threads_; ++t) {
      if (claim(t, job)) {
        attempt(part, t);
        pending_.fetch_sub(1, std::memory_order_release);
      }
    }
    wait_until([&] { return pending_.load(std::memory_order_acquire) == 0; });
    if (error_) {
      std::exception_ptr e = std::exchange(error_, nullptr);
      error_taken_.store(false, std::memory_order_relaxed);
      std::rethrow_exception(e);
    }
  }

 private:
  // One atomic per part on its own cache line: the last job it was claimed for.
  struct alignas(64) Claim {
    std::atomic<std::uint64_t> job{0};
  };

  std::uint64_t post() {
    const std::uint64_t job = epoch_.fetch_add(1, std::memory_order_seq_cst) + 1;
    if (sleeping_.load(std::memory_order_seq_cst) > 0) epoch_.notify_all();
    return job;
  }

  // Part t of `job` for the caller, unless another thread took it.
  bool claim(int t, std::uint64_t job) noexcept {
    std::atomic<std::uint64_t>& c = claimed_[static_cast<std::size_t>(t)].job;
    std::uint64_t last = c.load(std::memory_order_relaxed);
    while (last < job) {
      if (c.compare_exchange_weak(last, job, std::memory_order_acq_rel, std::memory_order_relaxed)) return true;
    }
    return false;
  }

  template <class F>
  void attempt(F& part, int t) {
    try {
      part(t);
    } catch (...) {
      bool expected = false;
      if (error_taken_.compare_exchange_strong(expected, true)) error_ = std::current_exception();
    }
  }

  // Waits for done(), spinning; after kYield, yielding the core between checks.
  template <class Done>
  static void wait_until(Done done) {
    std::chrono::steady_clock::time_point until{};
    for (unsigned spins = 1; !done(); ++spins) {
      if (spins % 1024 != 0) continue;
      const auto now = std::chrono::steady_clock::now();
      if (until == std::chrono::steady_clock::time_point{})
        until = now + kYield;
      else if (now > until)
        std::this_thread::yield();
    }
  }

  void serve(int t) {
    std::uint64_t seen = 0;
    for (;;) {
      // The next job: spin for kSpin, then sleep until post() moves the epoch on.
      const auto until = std::chrono::steady_clock::now() + kSpin;
      std::uint64_t job = epoch_.load(std::memory_order_acquire);
      for (unsigned spins = 1; job == seen; ++spins) {
        if (spins % 1024 == 0 && std::chrono::steady_clock::now() > until) {
          sleeping_.fetch_add(1, std::memory_order_seq_cst);
          epoch_.wait(seen, std::memory_order_seq_cst);
          sleeping_.fetch_sub(1, std::memory_order_relaxed);
        }
        job = epoch_.load(std::memory_order_acquire);
      }
      seen = job;
      if (stop_.load(std::memory_order_relaxed)) return;
      // Claimed: the job cannot end before this part has run, so job_ is still this job's.
      if (!claim(t, job)) continue;
      attempt(*this, t);
      pending_.fetch_sub(1, std::memory_order_release);
    }
  }

  void operator()(int t) { invoke_(job_, t); }

  int threads_;
  std::vector<Claim> claimed_;
  std::vector<std::thread> workers_;
  void* job_ = nullptr;
  void (*invoke_)(void*, int) = nullptr;
  alignas(64) std::atomic<std::uint64_t> epoch_{0};  // the last job posted
  alignas(64) std::atomic<int> pending_{0};          // parts 1.. of this job not yet run
  std::atomic<int> sleeping_{0};
  std::atomic<bool> stop_{false};
  std::atomic<bool> error_taken_{false};
  std::exception_ptr error_;
};

}  // namespace sdem
