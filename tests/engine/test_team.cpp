// The team of threads behind Parallel (engine/core/team.hpp): every part of every job runs exactly
// once, whoever runs it; jobs after the workers have gone to sleep still run; a part's exception
// reaches the caller and the team goes on. Counted, not timed: nothing here depends on the
// machine's speed.
#include "engine/core/parallel.hpp"
#include "engine/core/team.hpp"

#include <catch2/catch.hpp>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>
#include <vector>

using namespace sdem;

TEST_CASE("A team runs every part of every job exactly once", "[parallel][team]") {
  // More threads than this machine's cores too: workers are then often late, and the caller
  // runs their parts itself.
  for (const int threads : {1, 2, 3, 8}) {
    INFO(threads << " threads");
    Team team(threads);
    REQUIRE(team.threads() == threads);
    const int jobs = 3000;
    std::vector<std::atomic<int>> runs(static_cast<std::size_t>(jobs * threads));
    std::atomic<int> out_of_range{0};
    for (int j = 0; j < jobs; ++j) {
      // (No assertions inside a part: Catch2's are for the test's own thread.)
      auto part = [&](int t) {
        if (t < 0 || t >= threads) {
          out_of_range.fetch_add(1);
          return;
        }
        runs[static_cast<std::size_t>(j * threads + t)].fetch_add(1);
        if (j % 7 == 0 && t == threads - 1) std::this_thread::yield();  // uneven parts
      };
      team.run(part);
      // All parts of this job have run when run() returns.
      for (int t = 0; t < threads; ++t) REQUIRE(runs[static_cast<std::size_t>(j * threads + t)].load() == 1);
    }
    CHECK(out_of_range.load() == 0);
  }
}

TEST_CASE("A team's workers wake up for a job after sleeping", "[parallel][team]") {
  Team team(2);
  std::atomic<int> count{0};
  for (int j = 0; j < 5; ++j) {
    // Longer than the workers spin: they are asleep when the next job is posted.
    std::this_thread::sleep_for(Team::kSpin * 5);
    auto part = [&](int) { count.fetch_add(1); };
    team.run(part);
  }
  CHECK(count.load() == 10);
}

TEST_CASE("A part's exception reaches the caller and the team runs on", "[parallel][team]") {
  for (const int thrower : {0, 1}) {
    INFO("part " << thrower << " throws");
    Team team(2);
    auto bad = [&](int t) {
      if (t == thrower) throw std::runtime_error("part failed");
    };
    CHECK_THROWS_WITH(team.run(bad), "part failed");
    std::atomic<int> count{0};
    auto good = [&](int) { count.fetch_add(1); };
    team.run(good);
    team.run(good);
    CHECK(count.load() == 4);
    CHECK_THROWS_WITH(team.run(bad), "part failed");  // and a second time
  }
}

TEST_CASE("Parallel::for_range covers each index once, in parts of at least the grain", "[parallel][team]") {
  for (const int threads : {1, 2, 3}) {
    Parallel parallel(threads);
    for (const std::size_t n : {std::size_t{0}, std::size_t{1}, std::size_t{100}, std::size_t{4095},
                                std::size_t{4096 * 2 + 17}, std::size_t{100000}}) {
      INFO(threads << " threads, n " << n);
      std::vector<int> hits(n, 0);  // each part writes its own slots
      std::atomic<int> parts{0}, bad{0};
      std::atomic<std::size_t> smallest{n};
      parallel.for_range(n, 4096, [&](std::size_t b, std::size_t e) {
        parts.fetch_add(1);
        if (!(b < e && e <= n)) {
          bad.fetch_add(1);
          return;
        }
        std::size_t s = smallest.load();
        while (e - b < s && !smallest.compare_exchange_weak(s, e - b)) {}
        for (std::size_t i = b; i < e; ++i) ++hits[i];
      });
      CHECK(bad.load() == 0);
      for (std::size_t i = 0; i < n; ++i) REQUIRE(hits[i] == 1);
      CHECK(parts.load() <= threads);
      if (parts.load() > 1) CHECK(smallest.load() >= 4096);  // several parts: each at least the grain
    }
  }
}
