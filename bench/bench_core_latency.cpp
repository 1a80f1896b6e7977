// The round trip of one cache line between two CPUs: two threads pinned to them pass a counter
// back and forth. On a VM the figure depends on where the host has put the vCPUs (measured here
// 115-120 ns in one state, 468 ns in another), and the two-thread step follows it
// (docs/notes/performance-journal.md, "Issue 15, seventh part").
// Usage: bench_core_latency [cpu_a=0] [cpu_b=1] [round_trips=200000]; prints {"round_trip_ns": ...}.
#include <pthread.h>
#include <sched.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>

namespace {

bool pin(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  return pthread_setaffinity_np(pthread_self(), sizeof set, &set) == 0;
}

alignas(64) std::atomic<long> ball{0};

}  // namespace

int main(int argc, char** argv) {
  const int a = argc > 1 ? std::atoi(argv[1]) : 0, b = argc > 2 ? std::atoi(argv[2]) : 1;
  const long trips = argc > 3 ? std::atol(argv[3]) : 200000;
  if (trips <= 0) {
    std::fprintf(stderr, "bench_core_latency: round_trips must be > 0\n");
    return 2;
  }
  bool pinned_b = true;
  std::thread other([&] {
    pinned_b = pin(b);
    for (long i = 1; i < 2 * trips; i += 2) {
      while (ball.load(std::memory_order_acquire) != i) {}
      ball.store(i + 1, std::memory_order_release);
    }
  });
  const bool pinned_a = pin(a);
  const auto start = std::chrono::steady_clock::now();
  for (long i = 0; i < 2 * trips; i += 2) {
    ball.store(i + 1, std::memory_order_release);
    while (ball.load(std::memory_order_acquire) != i + 2) {}
  }
  const double ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - start).count();
  other.join();
  if (!pinned_a || !pinned_b) {
    std::fprintf(stderr, "bench_core_latency: cannot pin to CPUs %d and %d\n", a, b);
    return 1;
  }
  std::printf("{\"cpu_a\": %d, \"cpu_b\": %d, \"round_trip_ns\": %.1f}\n", a, b, ns / static_cast<double>(trips));
}
