// Bitwise-identical state after 1,000 steps with 1, 2 and 3 threads: periodic lateral axes,
// servo walls top and bottom, friction, damping, rolling resistance, neighbour rebuilds. And the
// plan that makes it so (SharedSpheres) against its definition, at any cuts, and the threads'
// shares that place the cuts.
#include "engine/integrate/velocity_verlet.hpp"
#include "tests/support.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <set>

using namespace sdem;

namespace {

std::unique_ptr<Simulation> make(int threads) {
  Domain d;
  d.periodic = {true, true, false};
  const double box = 0.12;
  d.length = Vec3(box, box, box);
  Material m = test::elastic_material(0.5, 0.4);
  m.rolling_friction = 0.1;
  Particles p = test::random_gas(1500, box, 0.003, 0.006, m.density, 5, d);
  RandomStream vs(5, 0, 0, StreamId::velocities);
  for (auto& v : p.velocity) v = Vec3(vs.normal(), vs.normal(), vs.normal());
  std::vector<Wall> walls(2);
  walls[0].axis = 2;
  walls[0].normal_sign = +1;
  walls[0].position = 0.0;
  walls[1].axis = 2;
  walls[1].normal_sign = -1;
  walls[1].position = box;
  walls[1].control = WallControl::stress;
  walls[1].target_stress = 2e3;
  walls[1].max_speed = 0.5;
  SimulationConfig c;
  c.time_step = 2e-6;
  c.threads = threads;
  c.gravity = Vec3(0.0, 0.0, -9.81);
  c.local_damping = 0.1;
  ContactModel model;
  model.rolling = SpringRolling{};
  auto sim = std::make_unique<Simulation>(std::move(p), d, std::vector<Material>{m}, model, c, walls);
  sim->set_strain_rate(Vec3(-0.5, 0.2, 0.0));
  return sim;
}

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

}  // namespace

TEST_CASE("Results are bitwise identical for 1 and 2 threads", "[parallel][determinism]") {
  auto one = make(1);
  one->run(1000);
  REQUIRE(one->rebuilds() > 2);
  REQUIRE(one->pair_contacts().active() > 100);
  for (const int threads : {2, 3}) {  // 3 threads on 2 cores: three ranges, spheres shared by more than two
    INFO(threads << " threads");
    auto two = make(threads);
    two->run(1000);
    const Particles& a = one->particles();
    const Particles& b = two->particles();
    CHECK(same_bits(a.id, b.id));
    CHECK(same_bits(a.position, b.position));
    CHECK(same_bits(a.velocity, b.velocity));
    CHECK(same_bits(a.angular_velocity, b.angular_velocity));
    CHECK(same_bits(a.force, b.force));
    CHECK(same_bits(a.torque, b.torque));
    CHECK(one->walls()[1].position == two->walls()[1].position);
    CHECK(one->domain().length == two->domain().length);
  }
}

TEST_CASE("The ranges of several threads: a sphere is shared exactly when its contacts lie in two ranges",
          "[parallel][determinism]") {
  auto sim = make(2);
  sim->run(50);
  const State& s = sim->state();
  const ContactSet& c = s.pairs;
  REQUIRE(c.size() > 500);
  const std::size_t lanes = static_cast<std::size_t>(simd::kLanes);
  // Equal ranges, and cuts as the threads' shares may put them: skewed, and one range empty.
  std::vector<std::vector<std::size_t>> cuts;
  for (const int ranges : {2, 3, 5}) {
    std::vector<std::size_t> cut(static_cast<std::size_t>(ranges) + 1, c.size());
    for (int r = 0; r < ranges; ++r) cut[r] = c.size() * r / ranges / lanes * lanes;
    cuts.push_back(cut);
  }
  cuts.push_back({0, c.size() / 10 / lanes * lanes, c.size()});
  cuts.push_back({0, c.size() * 9 / 10 / lanes * lanes, c.size()});
  cuts.push_back({0, 0, c.size() / 2 / lanes * lanes, c.size()});
  for (const std::vector<std::size_t>& cut : cuts) {
    const int ranges = static_cast<int>(cut.size()) - 1;
    INFO(ranges << " ranges, the first cut at " << cut[1] << " of " << c.size());
    SharedSpheres plan;
    plan_shared(s, cut, sim->rebuilds(), plan);
    CHECK(plan.cut == cut);
    REQUIRE(plan.cut.size() == static_cast<std::size_t>(ranges) + 1);
    CHECK(plan.cut.front() == 0);
    CHECK(plan.cut.back() == c.size());
    for (int r = 0; r < ranges; ++r) {
      CHECK(plan.cut[r] <= plan.cut[r + 1]);
      if (r > 0) CHECK(plan.cut[r] % simd::kLanes == 0);  // no vector straddles two ranges
    }
    // From the pair list alone (not the incidence the plan reads): the ranges each sphere is in.
    std::vector<std::set<int>> in(s.particles.size());
    for (int r = 0; r < ranges; ++r) {
      for (std::size_t k = plan.cut[r]; k < plan.cut[r + 1]; ++k) {
        in[c.first[k]].insert(r);
        in[c.second[k]].insert(r);
      }
    }
    std::vector<Index> expected;
    for (std::size_t p = 0; p < in.size(); ++p) {
      if (in[p].size() > 1) expected.push_back(static_cast<Index>(p));
    }
    std::vector<Index> planned;
    for (std::size_t p = 0; p < plan.is_shared.size(); ++p) {
      if (plan.is_shared[p] != 0) planned.push_back(static_cast<Index>(p));
    }
    CHECK(planned == expected);
    CHECK(!expected.empty());
    CHECK(expected.size() < s.particles.size() / 2);
    // A shared sphere's terms go to the record in the ranges after its first one (there they
    // follow, in contact order, the partial sum its first range adds directly).
    std::set<Index> slots;
    for (int r = 0; r < ranges; ++r) {
      for (std::size_t k = plan.cut[r]; k < plan.cut[r + 1]; ++k) {
        auto later = [&](Index p) { return in[p].size() > 1 && r != *in[p].begin(); };
        const unsigned side = (later(c.first[k]) ? 1u : 0u) | (later(c.second[k]) ? 2u : 0u);
        CHECK(plan.side[k] == side);
        if (side != 0) slots.insert(plan.slot_of[k]);
      }
    }
    CHECK(slots.size() == plan.records.size());  // one record per contact with a side bit
  }
  SharedSpheres equal;  // the overload for equal ranges
  plan_shared(s, 3, sim->rebuilds(), equal);
  CHECK(equal.cut == cuts[1]);
}

// Results with cuts wherever the threads' speeds put them: the shares follow the measured speed
// of each part. Here the parts' work is a wait of a known time per item (part 1 twice as slow
// per item as part 0), so that the machine's speed does not matter: the shares must settle at
// 2/3 and 1/3.
TEST_CASE("The threads' shares of a loop follow the parts' speeds", "[parallel]") {
  Parallel parallel(2);
  REQUIRE(parallel.threads() == 2);
  const std::size_t n = 600;
  auto wait = [](double seconds) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < until) {}
  };
  CHECK(parallel.part_begin(Parallel::Loop::kick, n, 1, 1) == n / 2);  // equal at first
  for (int call = 0; call < 150; ++call) {
    parallel.for_parts(Parallel::Loop::kick, n, 1, [&](int t, std::size_t begin, std::size_t end) {
      wait(static_cast<double>(end - begin) * (t == 0 ? 0.1e-6 : 0.2e-6));
    });
  }
  const double share = static_cast<double>(parallel.part_begin(Parallel::Loop::kick, n, 1, 1)) / n;
  CHECK(share == Approx(2.0 / 3.0).margin(0.06));
  CHECK(parallel.part_begin(Parallel::Loop::kick, n, 1, 2) == n);
  // The other loops keep their own shares; cuts at multiples of `align`.
  CHECK(parallel.part_begin(Parallel::Loop::gather, n, 1, 1) == n / 2);
  CHECK(parallel.part_begin(Parallel::Loop::kick, n, 64, 1) % 64 == 0);
  // observe: the caller's own cuts (the pair ranges), timed by for_cuts.
  const std::size_t cut[3] = {0, 300, 600};
  for (int call = 0; call < 150; ++call) {
    parallel.for_cuts(cut, [&](int t, std::size_t, std::size_t) { wait(t == 0 ? 30e-6 : 10e-6); });
    parallel.observe(Parallel::Loop::pairs, cut);
  }
  const double pair_share = static_cast<double>(parallel.part_begin(Parallel::Loop::pairs, n, 1, 1)) / n;
  CHECK(pair_share == Approx(0.25).margin(0.06));  // speeds 300/60 and 300/20 items per us
}

// A saved state resumed with another thread count continues with the same bits: the ranges of
// several threads are planned again for the loaded contacts (engine/simulation.cpp), and the
// kick factors are recomputed.
TEST_CASE("A state saved on 1 thread resumes on 2 and back with the same bits", "[parallel][determinism]") {
  auto reference = make(1);
  reference->run(600);
  for (const int first : {1, 2}) {
    const int second = 3 - first;
    INFO("saved on " << first << " thread(s), resumed on " << second);
    auto a = make(first);
    a->run(300);
    ArchiveWriter w;
    a->save(w);
    auto b = make(second);
    ArchiveReader r(w.bytes());
    b->load(r);
    b->run(300);
    REQUIRE(b->steps_done() == reference->steps_done());
    CHECK(b->rebuilds() == reference->rebuilds());
    CHECK(same_bits(b->particles().position, reference->particles().position));
    CHECK(same_bits(b->particles().velocity, reference->particles().velocity));
    CHECK(same_bits(b->particles().angular_velocity, reference->particles().angular_velocity));
    CHECK(same_bits(b->particles().force, reference->particles().force));
    CHECK(same_bits(b->particles().torque, reference->particles().torque));
    CHECK(b->walls()[1].position == reference->walls()[1].position);
  }
}
