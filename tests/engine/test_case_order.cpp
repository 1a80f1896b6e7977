// The pair list ordered by the law's case within blocks (contact_update.hpp, case_order): the
// history is carried by key whatever the order, the order is the one its definition gives from
// the positions, and it changes no contact's results, only the order of each sphere's sum.
#include "engine/core/archive.hpp"
#include "engine/neighbor/contact_update.hpp"
#include "tests/golden_support.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <numeric>
#include <random>
#include <tuple>
#include <utility>

using namespace sdem;

namespace {

using Key = std::pair<Index, Index>;

// A new set with these keys, in this order, and no history yet (as a rebuild makes it).
ContactSet fresh_set(const std::vector<Key>& keys) {
  ContactSet c;
  c.resize(keys.size(), false, false);
  for (std::size_t k = 0; k < keys.size(); ++k) {
    c.first[k] = keys[k].first;
    c.second[k] = keys[k].second;
    c.clear(k);
  }
  return c;
}

// A set of n pairs in key order whose history identifies the pair: tangential = (a, b, a + b) and
// k_t = a * 1000 + b.
ContactSet keyed_set(const std::vector<Key>& keys) {
  ContactSet c = fresh_set(keys);
  for (std::size_t k = 0; k < keys.size(); ++k) {
    c.tangential.set(k, Vec3(keys[k].first, keys[k].second, keys[k].first + keys[k].second));
    c.tangential_stiffness[k] = keys[k].first * 1000.0 + keys[k].second;
  }
  return c;
}

std::vector<Key> random_keys(std::size_t n, std::mt19937_64& rng) {
  std::uniform_int_distribution<Index> pick(0, 400);
  std::vector<Key> keys;
  while (keys.size() < n) {
    Index a = pick(rng), b = pick(rng);
    if (a == b) continue;
    if (a > b) std::swap(a, b);
    keys.emplace_back(a, b);
    std::sort(keys.begin(), keys.end());
    keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  }
  return keys;
}

// Shuffles within blocks of `block` (0: the whole list).
void shuffle_blocks(std::vector<Key>& keys, std::size_t block, std::mt19937_64& rng) {
  if (block == 0) block = keys.size();
  for (std::size_t b = 0; b < keys.size(); b += block)
    std::shuffle(keys.begin() + static_cast<std::ptrdiff_t>(b),
                 keys.begin() + static_cast<std::ptrdiff_t>(std::min(keys.size(), b + block)), rng);
}

// The case of a pair as case_order defines it, from the definition (not its code): 0 when the
// overlap is at least sigma (case I), 1 when it is positive but less (case II), 2 for a gap
// within the law's reach (case III, 3 sigma), 3 beyond it (Hertz: not touching).
int case_from_definition(const Simulation& sim, Index a, Index b) {
  const Particles& p = sim.particles();
  const double sigma = std::sqrt(p.roughness[a] * p.roughness[a] + p.roughness[b] * p.roughness[b]);  // eq. 8
  Vec3 d = p.position[a] - p.position[b];
  for (int q = 0; q < 3; ++q) {
    const double len = sim.domain().length[q];
    if (sim.domain().periodic[q]) d[q] -= len * std::round(d[q] / len);
  }
  const double overlap = p.radius[a] + p.radius[b] - d.norm();
  const double reach = sim.model().uses_roughness() ? 3.0 * sigma : 0.0;
  if (overlap >= sigma) return 0;
  if (overlap > 0.0) return 1;
  return overlap > -reach ? 2 : 3;
}

template <class T>
bool same_bits(const T& a, const T& b) {
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}

}  // namespace

TEST_CASE("carry_from finds each pair's history by key, whatever the order of either set", "[contact][history]") {
  std::mt19937_64 rng(11);
  for (const std::size_t old_block : {std::size_t{1}, kCaseBlock, std::size_t{0}}) {
    for (const std::size_t new_block : {std::size_t{1}, kCaseBlock, std::size_t{0}}) {
      INFO("old shuffled in blocks of " << old_block << ", new in blocks of " << new_block << " (0: all)");
      std::vector<Key> old_keys = random_keys(1500, rng), new_keys = random_keys(1200, rng);
      // About half of the new pairs were there before.
      for (std::size_t k = 0; k < new_keys.size(); k += 2) new_keys[k] = old_keys[(k * 7) % old_keys.size()];
      std::sort(new_keys.begin(), new_keys.end());
      new_keys.erase(std::unique(new_keys.begin(), new_keys.end()), new_keys.end());
      const std::map<Key, bool> was_there = [&] {
        std::map<Key, bool> m;
        for (const Key& k : old_keys) m[k] = true;
        return m;
      }();
      shuffle_blocks(old_keys, old_block, rng);
      shuffle_blocks(new_keys, new_block, rng);
      ContactSet old = keyed_set(old_keys);
      ContactSet fresh = fresh_set(new_keys);
      fresh.carry_from(old);
      std::size_t carried = 0, wrong = 0;
      for (std::size_t k = 0; k < new_keys.size(); ++k) {
        const auto [a, b] = new_keys[k];
        const bool kept = was_there.count(new_keys[k]) > 0;
        carried += kept ? 1 : 0;
        const Vec3 want = kept ? Vec3(a, b, a + b) : Vec3::Zero();
        const double want_k = kept ? a * 1000.0 + b : 0.0;
        if (fresh.tangential[k] != want || fresh.tangential_stiffness[k] != want_k) ++wrong;
      }
      CHECK(carried > new_keys.size() / 3);
      CHECK(wrong == 0);
    }
  }
}

TEST_CASE("The pair list is ordered by case within blocks, as the positions at the rebuild define it",
          "[neighbor][contact]") {
  for (const double sigma_r : {0.0, 0.005}) {
    INFO("sigma_r " << sigma_r);
    test::golden::Setup s;
    s.law = sigma_r > 0.0 ? "rough-gw" : "hertz";
    s.sigma_r = sigma_r;
    const auto sim = test::golden::make_simulation(s);
    sim->compute_forces();  // the first build
    const ContactSet& c = sim->pair_contacts();
    REQUIRE(c.size() > 10 * kCaseBlock);
    // The same pairs as the key-sorted list, block by block.
    std::vector<Key> keys;
    for (std::size_t k = 0; k < c.size(); ++k) keys.emplace_back(c.first[k], c.second[k]);
    std::vector<Key> sorted = keys;
    std::sort(sorted.begin(), sorted.end());
    std::size_t misplaced = 0, out_of_order = 0;
    std::size_t vectors_out = 0, vectors_case1 = 0, vectors_mixed = 0;
    for (std::size_t b = 0; b < keys.size(); b += kCaseBlock) {
      const std::size_t e = std::min(keys.size(), b + kCaseBlock);
      std::vector<Key> block(keys.begin() + static_cast<std::ptrdiff_t>(b),
                             keys.begin() + static_cast<std::ptrdiff_t>(e));
      std::sort(block.begin(), block.end());
      if (!std::equal(block.begin(), block.end(), sorted.begin() + static_cast<std::ptrdiff_t>(b))) ++misplaced;
      for (std::size_t k = b + 1; k < e; ++k) {
        const auto before =
            std::make_tuple(case_from_definition(*sim, keys[k - 1].first, keys[k - 1].second), keys[k - 1]);
        const auto here = std::make_tuple(case_from_definition(*sim, keys[k].first, keys[k].second), keys[k]);
        if (!(before < here)) ++out_of_order;
      }
    }
    for (std::size_t v = 0; v + 8 <= keys.size(); v += 8) {
      int cases[4] = {0, 0, 0, 0};
      for (std::size_t k = v; k < v + 8; ++k) ++cases[case_from_definition(*sim, keys[k].first, keys[k].second)];
      vectors_out += cases[3] == 8 ? 1 : 0;
      vectors_case1 += cases[0] == 8 ? 1 : 0;
      vectors_mixed += (cases[0] != 8 && cases[1] != 8 && cases[2] != 8 && cases[3] != 8) ? 1 : 0;
    }
    CHECK(misplaced == 0);
    CHECK(out_of_order == 0);
    // What the order is for: most vectors of contacts hold one case (the packing has about a
    // quarter of its candidate pairs out of reach).
    CHECK(vectors_out > keys.size() / 8 / 8);
    CHECK(vectors_case1 > keys.size() / 8 / 4);
    CHECK(vectors_mixed < keys.size() / 8 / 10);
  }
}

TEST_CASE("Ordered by case or by key, every contact gets the same bits, the spheres' sums agree to round-off",
          "[contact][simd][determinism]") {
  for (test::golden::Setup s : test::golden::setups()) {
    INFO("set-up " << s.name);
    // History from 60 steps in key order, then the same state in both orders: the next step's
    // drift is the same, then the rebuild orders the pairs and the force loop runs.
    s.order_pairs_by_case = false;
    const auto start = test::golden::make_simulation(s);
    start->run(60);
    ArchiveWriter w;
    start->save(w);
    std::unique_ptr<Simulation> sims[2];
    for (int by_case = 0; by_case < 2; ++by_case) {
      s.order_pairs_by_case = by_case == 1;
      sims[by_case] = test::golden::make_simulation(s);
      ArchiveReader r(w.bytes());
      sims[by_case]->load(r);
      sims[by_case]->invalidate();
      sims[by_case]->step();
    }
    const ContactSet& key = sims[0]->pair_contacts();
    const ContactSet& by_case = sims[1]->pair_contacts();
    REQUIRE(key.size() == by_case.size());
    std::map<Key, std::size_t> slot;
    for (std::size_t k = 0; k < key.size(); ++k) slot[{key.first[k], key.second[k]}] = k;
    std::size_t moved = 0, differ = 0, active = 0;
    for (std::size_t k = 0; k < by_case.size(); ++k) {
      const std::size_t j = slot.at({by_case.first[k], by_case.second[k]});
      moved += j != k ? 1 : 0;
      active += by_case.regime[k] != ContactCase::none ? 1 : 0;
      const bool same = same_bits(by_case.force[k], key.force[j]) && same_bits(by_case.overlap[k], key.overlap[j]) &&
                        by_case.regime[k] == key.regime[j] && same_bits(by_case.tangential[k], key.tangential[j]) &&
                        same_bits(by_case.tangential_stiffness[k], key.tangential_stiffness[j]) &&
                        (by_case.rolling.empty() || same_bits(by_case.rolling[k], key.rolling[j]));
      differ += same ? 0 : 1;
    }
    CHECK(moved > key.size() / 4);  // the orders differ
    CHECK(active > key.size() / 2);
    CHECK(differ == 0);
    // Each sphere's force and torque: the same terms in another order.
    const Particles& p0 = sims[0]->particles();
    const Particles& p1 = sims[1]->particles();
    double f_scale = 0.0, t_scale = 0.0, f_err = 0.0, t_err = 0.0;
    for (std::size_t i = 0; i < p0.size(); ++i) {
      f_scale = std::max(f_scale, p0.force[i].norm());
      t_scale = std::max(t_scale, p0.torque[i].norm());
      f_err = std::max(f_err, (p0.force[i] - p1.force[i]).norm());
      t_err = std::max(t_err, (p0.torque[i] - p1.torque[i]).norm());
    }
    CHECK(f_err <= 1e-13 * f_scale);
    CHECK(t_err <= 1e-13 * t_scale);
    // With Hertz only zero terms move (the contacts out of reach; the others keep their order
    // within a block), so the sums keep their bits; the rough law's cases I and II/III both
    // carry forces, and their terms change places.
    if (s.law != "hertz") CHECK(f_err + t_err > 0.0);
  }
}

TEST_CASE("case_order puts each pair in its case at the boundaries of the cases", "[neighbor][contact]") {
  // Pairs of spheres of radius 0.5 m on the x axis (no periodic axis), in one block: the
  // distances are exact in binary, so the overlaps are exactly sigma, 0, -3 sigma, ...
  for (const bool rough : {false, true}) {
    INFO((rough ? "rough-gw" : "hertz"));
    State s;
    s.model = make_contact_model(rough ? "rough-gw" : "hertz", false, "law");
    // sigma 3/64 and 4/64 m on the two spheres of a pair: the pair's is 5/64 m (eq. 8), exactly.
    const double sigma_a = rough ? 3.0 / 64.0 : 0.0, sigma_b = rough ? 4.0 / 64.0 : 0.0;
    const double sigma = std::sqrt(sigma_a * sigma_a + sigma_b * sigma_b);
    if (rough) REQUIRE(sigma == 5.0 / 64.0);
    // Pairs (0,1), (2,3), ...: overlap sigma, just above 0, exactly 0, -sigma, -3 sigma, -4 sigma.
    const std::vector<double> overlaps = {sigma, 0.03125, 0.0, -sigma, -3.0 * sigma, -4.0 * sigma};
    std::vector<Index> first, second;
    for (std::size_t i = 0; i < overlaps.size(); ++i) {
      const double x0 = 10.0 * static_cast<double>(i);
      s.particles.add(static_cast<Index>(2 * i), Vec3(x0, 0.0, 0.0), 0.5, 1000.0, 0, sigma_a);
      s.particles.add(static_cast<Index>(2 * i + 1), Vec3(x0 + 1.0 - overlaps[i], 0.0, 0.0), 0.5, 1000.0, 0, sigma_b);
      first.push_back(static_cast<Index>(2 * i));
      second.push_back(static_cast<Index>(2 * i + 1));
    }
    // The cases by the definition (contact_update.hpp): I when the overlap is at least sigma, II
    // when positive, III within the reach (3 sigma, 0 for Hertz), else out of reach.
    std::vector<int> want_rank;
    for (const double d : overlaps) {
      REQUIRE(s.particles.radius[0] + s.particles.radius[1] - (1.0 - d) == d);  // exact in binary
      const double reach = rough ? 3.0 * sigma : 0.0;
      want_rank.push_back(d >= sigma ? 0 : d > 0.0 ? 1 : d > -reach ? 2 : 3);
    }
    if (!rough) CHECK(want_rank[2] == 0);  // touching exactly, smooth: case I
    if (rough) CHECK(want_rank[4] == 3);   // a gap of exactly 3 sigma: out of reach
    const std::vector<Index> order = case_order(s, first, second);
    std::vector<Index> expected(overlaps.size());
    std::iota(expected.begin(), expected.end(), Index{0});
    std::stable_sort(expected.begin(), expected.end(), [&](Index i, Index j) { return want_rank[i] < want_rank[j]; });
    const std::vector<Index> got = order.empty() ? [&] {
      std::vector<Index> id(overlaps.size());
      std::iota(id.begin(), id.end(), Index{0});
      return id;
    }()
                                                 : order;
    CHECK(got == expected);
  }
}

TEST_CASE("carry_from checks the old set's key order it is handed, and finds it when wrong", "[contact][history]") {
  std::mt19937_64 rng(5);
  std::vector<Key> old_keys = random_keys(900, rng), new_keys = random_keys(700, rng);
  for (std::size_t k = 0; k < new_keys.size(); k += 2) new_keys[k] = old_keys[(k * 5) % old_keys.size()];
  std::sort(new_keys.begin(), new_keys.end());
  new_keys.erase(std::unique(new_keys.begin(), new_keys.end()), new_keys.end());
  std::map<Key, bool> was_there;
  for (const Key& k : old_keys) was_there[k] = true;
  shuffle_blocks(old_keys, kCaseBlock, rng);
  const ContactSet old_template = keyed_set(old_keys);
  // The right order; one with two slots swapped; a slot twice; too short; out of range.
  std::vector<Index> right(old_keys.size());
  std::iota(right.begin(), right.end(), Index{0});
  std::sort(right.begin(), right.end(), [&](Index i, Index j) { return old_keys[i] < old_keys[j]; });
  std::vector<Index> swapped = right, twice = right, shorter = right, outside = right;
  std::swap(swapped[10], swapped[11]);
  twice[20] = twice[21];
  shorter.pop_back();
  outside[5] = static_cast<Index>(old_keys.size() + 3);
  for (const std::vector<Index>* hint : {&right, &swapped, &twice, &shorter, &outside}) {
    ContactSet old = old_template;
    ContactSet fresh = fresh_set(new_keys);
    fresh.carry_from(old, nullptr, hint);
    std::size_t wrong = 0;
    for (std::size_t k = 0; k < new_keys.size(); ++k) {
      const auto [a, b] = new_keys[k];
      const bool kept = was_there.count(new_keys[k]) > 0;
      const Vec3 want = kept ? Vec3(a, b, a + b) : Vec3::Zero();
      if (fresh.tangential[k] != want || fresh.tangential_stiffness[k] != (kept ? a * 1000.0 + b : 0.0)) ++wrong;
    }
    CHECK(wrong == 0);
  }
}
