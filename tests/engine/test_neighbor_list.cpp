// Candidate pairs from linked cells equal an O(N^2) brute force: polydisperse spheres, periodic
// along every subset of axes, pairs across the boundary, and a per-pair reach (as the rough law's
// 3 sigma).
#include "engine/core/parallel.hpp"
#include "engine/neighbor/neighbor_list.hpp"
#include "tests/support.hpp"

#include <catch2/catch.hpp>

#include <set>
#include <utility>

using namespace sdem;

TEST_CASE("Linked-cell Verlet list equals brute force", "[neighbor]") {
  const int mask = GENERATE(range(0, 8));  // every subset of periodic axes
  Domain d;
  for (int q = 0; q < 3; ++q) d.periodic[q] = (mask >> q) & 1;
  const double box = 0.2;
  d.length = Vec3(box, 1.3 * box, 0.8 * box);
  RandomStream rs(11, mask, 0, StreamId::positions);
  std::vector<Vec3> x;
  std::vector<double> r, sigma;
  for (int i = 0; i < 1500; ++i) {
    x.emplace_back(d.length[0] * rs.uniform(), d.length[1] * rs.uniform(), d.length[2] * rs.uniform());
    r.push_back(0.002 + 0.006 * rs.uniform());  // polydisperse, 1:4
    sigma.push_back(0.0005 * rs.uniform());
  }
  const double skin = 0.001;
  auto cutoff = [&](Index a, Index b) {
    return r[a] + r[b] + 3.0 * std::sqrt(sigma[a] * sigma[a] + sigma[b] * sigma[b]) + skin;
  };
  const double max_cut = 2 * 0.008 + 3.0 * std::sqrt(2.0) * 0.0005 + skin;
  std::vector<Index> a, b;
  brute_force_pairs(x, d, cutoff, a, b);
  INFO("periodic mask " << mask << ": " << a.size() << " brute-force pairs");
  NeighborList list;
  // On teams of 1, 2 and 3 threads: the same list.
  for (const int threads : {1, 2, 3}) {
    INFO(threads << " threads");
    Parallel parallel(threads);
    list.build(x, d, max_cut, cutoff, parallel);
    REQUIRE(list.size() == a.size());
    CHECK(list.first() == a);  // same pairs, and sorted the same way: by (first, second)
    CHECK(list.second() == b);
  }
  // Pairs across a periodic boundary exist (the test covers them).
  if (mask != 0) {
    std::size_t across = 0;
    for (std::size_t k = 0; k < a.size(); ++k) {
      const Vec3 raw = x[a[k]] - x[b[k]];
      if ((d.minimum_image(raw) - raw).norm() > 0.0) ++across;
    }
    CHECK(across > 0);
  }
}

TEST_CASE("Neighbour list copes with very small periodic cells and sparse clouds", "[neighbor]") {
  Domain d;
  d.periodic = {true, true, false};
  d.length = Vec3(0.05, 0.05, 1.0);
  std::vector<Vec3> x = {Vec3(0.001, 0.001, 0.0), Vec3(0.049, 0.049, 0.0), Vec3(0.025, 0.025, 0.9)};
  auto cutoff = [](Index, Index) { return 0.012; };
  NeighborList list;
  Parallel one(1);
  list.build(x, d, 0.012, cutoff, one);
  std::vector<Index> a, b;
  brute_force_pairs(x, d, cutoff, a, b);
  CHECK(list.first() == a);
  CHECK(list.second() == b);
  CHECK(a.size() == 1);  // the pair across the corner
}

TEST_CASE("A periodic cell shorter than twice the cutoff is refused", "[neighbor][input]") {
  Domain d;
  d.periodic = {true, false, false};
  d.length = Vec3(0.01, 1.0, 1.0);
  std::vector<Vec3> x = {Vec3(0.0, 0.0, 0.0)};
  NeighborList list;
  Parallel one(1);
  CHECK_THROWS_WITH(list.build(
                        x, d, 0.006, [](Index, Index) { return 0.006; }, one),
                    Catch::Contains("periodic length along x") && Catch::Contains("twice the interaction cutoff"));
}

TEST_CASE("The simulation's contact list matches brute force after many rebuilds", "[neighbor][simulation]") {
  Domain d;
  d.periodic = {true, true, true};
  const double box = 0.1;
  d.length = Vec3(box, box, box);
  Material m = test::elastic_material(0.8, 0.3);
  Particles p = test::random_gas(300, box, 0.003, 0.006, m.density, 3, d);
  RandomStream vs(3, 0, 0, StreamId::velocities);
  for (auto& v : p.velocity) v = 2.0 * Vec3(vs.normal(), vs.normal(), vs.normal());
  SimulationConfig c;
  c.time_step = 2e-6;
  Simulation sim(std::move(p), d, {m}, ContactModel{}, c);
  sim.run(3000);
  REQUIRE(sim.rebuilds() > 5);
  // Every overlapping pair must be in the list (and active).
  const Particles& q = sim.particles();
  std::set<std::pair<Index, Index>> active;
  const ContactSet& cs = sim.pair_contacts();
  for (std::size_t k = 0; k < cs.size(); ++k) {
    if (cs.regime[k] != ContactCase::none) active.insert({cs.first[k], cs.second[k]});
  }
  std::vector<Index> a, b;
  brute_force_pairs(
      q.position, sim.domain(), [&](Index i, Index j) { return q.radius[i] + q.radius[j]; }, a, b);
  std::set<std::pair<Index, Index>> expected;
  for (std::size_t k = 0; k < a.size(); ++k) expected.insert({a[k], b[k]});
  CHECK(active == expected);
}
