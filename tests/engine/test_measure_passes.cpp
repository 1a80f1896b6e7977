// The per-step measurement passes (the cell servo's Love-Weber stress and axis response, the
// laboratory's overlap guard) run in vector form. Each must give the bits of its definition
// written plainly, one contact and one component at a time in contact order (docs/PHYSICS.md,
// "Measurements"; measure/measure.hpp), on packings with periodic axes, walls and both laws.
#include "engine/contact/force_loop.hpp"
#include "engine/measure/measure.hpp"
#include "tests/support.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <random>
#include <utility>
#include <vector>

using namespace sdem;

namespace {

// Love-Weber sums (without the volume) and the axes' response, scalar, in contact order.
Mat3 reference_stress(const State& st, CellResponse* response) {
  const Particles& p = st.particles;
  const ContactSet& c = st.pairs;
  Mat3 s = Mat3::Zero();
  for (std::size_t k = 0; k < c.size(); ++k) {
    if (c.regime[k] == ContactCase::none) continue;
    const Vec3 l = st.domain.minimum_image(p.position[c.first[k]] - p.position[c.second[k]]);
    const Vec3 f = c.force[k];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) s(i, j) += f[i] * l[j];
    if (response == nullptr) continue;
    const double stiffness = c.stiffness[k];
    const double len2 = l.squaredNorm();
    if (stiffness <= 0.0 || len2 == 0.0) continue;
    for (int q = 0; q < 3; ++q) {
      const double w = (l[q] * l[q]) * (l[q] * l[q]) / len2;
      response->stiffness[q] += stiffness * w;
      response->damping[q] += c.damping[k] * w;
    }
  }
  const ContactSet& w = st.wall_pairs;
  for (std::size_t k = 0; k < w.size(); ++k) {
    if (w.regime[k] == ContactCase::none) continue;
    const Wall& wall = st.walls[w.second[k]];
    Vec3 arm = Vec3::Zero();
    arm[wall.axis] = wall.normal_sign * (p.radius[w.first[k]] - 0.5 * w.overlap[k]);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) s(i, j) += w.force[k][i] * arm[j];
  }
  return s;
}

double reference_overlap(const State& st) {
  const std::vector<double>& r = st.particles.radius;
  double worst = 0.0;
  for (std::size_t k = 0; k < st.pairs.size(); ++k) {
    const double d = st.pairs.overlap[k];
    if (d > 0.0) worst = std::max(worst, d / std::min(r[st.pairs.first[k]], r[st.pairs.second[k]]));
  }
  for (std::size_t k = 0; k < st.wall_pairs.size(); ++k)
    if (st.wall_pairs.overlap[k] > 0.0) worst = std::max(worst, st.wall_pairs.overlap[k] / r[st.wall_pairs.first[k]]);
  return worst;
}

void check_bits(const State& s) {
  const double volume = sample_box(s).volume();
  CellResponse expected_response{Vec3::Zero(), Vec3::Zero()};
  const Mat3 expected = reference_stress(s, &expected_response);
  const Mat3 stress = contact_stress(s);
  const CellLoad load = cell_load(s);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      INFO("stress " << i << j);
      REQUIRE(stress(i, j) == expected(i, j) / volume);
      REQUIRE(load.stress(i, j) == expected(i, j) / volume);
    }
    INFO("axis " << i);
    REQUIRE(load.response.stiffness[i] == expected_response.stiffness[i] / volume);
    REQUIRE(load.response.damping[i] == expected_response.damping[i] / volume);
  }
  REQUIRE(max_relative_overlap(s) == reference_overlap(s));
  // Not a vacuous comparison: the sums have terms on every axis.
  CHECK(expected.diagonal().minCoeff() > 0.0);
  CHECK(expected_response.stiffness.minCoeff() > 0.0);
  CHECK(reference_overlap(s) > 0.0);
}

// A gas of polydisperse spheres compressed by cell servos on the periodic axes: a periodic
// cell, or periodic x and y with stress-controlled walls on z. Hertz, or rough-gw at sigma 0.005 r.
std::unique_ptr<Simulation> compressed_gas(bool rough, bool walls_on_z, int count, std::uint64_t seed, double stress,
                                           int threads = 1) {
  const double box = 0.08;
  Domain d;
  d.periodic = {true, true, !walls_on_z};
  d.length = Vec3(box, box, walls_on_z ? 0.0 : box);
  Material m = test::elastic_material(0.3, 0.3);
  Particles p = test::random_gas(count, box, 0.004, 0.006, m.density, seed, d);
  if (rough)
    for (std::size_t i = 0; i < p.size(); ++i) p.roughness[i] = 0.005 * p.radius[i];
  std::vector<Wall> walls;
  if (walls_on_z) {
    Wall servo;
    servo.control = WallControl::stress;
    servo.target_stress = stress;
    servo.max_speed = 0.5;
    servo.relaxation = 0.2;
    for (const Wall& w : box_walls(Vec3::Zero(), Vec3(box, box, box), servo))
      if (w.axis == 2) walls.push_back(w);
  }
  SimulationConfig c;
  c.local_damping = 0.4;
  c.threads = threads;
  ContactModel model;
  if (rough) model.normal = RoughGwNormal{};
  auto sim = std::make_unique<Simulation>(std::move(p), d, std::vector<Material>{m}, model, c, walls);
  for (int q = 0; q < (walls_on_z ? 2 : 3); ++q) {
    sim->cell_servo()[q].active = true;
    sim->cell_servo()[q].target_stress = stress;
    sim->cell_servo()[q].max_strain_rate = 2.0;
    sim->cell_servo()[q].relaxation = 0.2;
  }
  return sim;
}

}  // namespace

TEST_CASE("The per-step measurement passes give their definitions' bits", "[measure][servo]") {
  for (const bool rough : {false, true}) {
    for (const bool lateral : {false, true}) {
      INFO((rough ? "rough-gw" : "hertz") << (lateral ? ", periodic x y and walls on z" : ", periodic cell"));
      const auto made = compressed_gas(rough, lateral, 250, 21, 1e4);
      Simulation& sim = *made;
      sim.run(8000);  // far enough that the rough gas has contacts past touching
      check_bits(sim.state());
      sim.run(2000);
      check_bits(sim.state());
    }
  }
}

// Pairs whose separation is within a few ulps of half the cell on each axis, where d / L and
// d (1/L) may round to different integers: the pass must still take Domain::minimum_image's.
TEST_CASE("The stress pass takes the minimum image of separations at half the cell", "[measure]") {
  // For these lengths nextafter(L / 2, +inf) / L rounds to 0.5 + 1 ulp and the same times
  // (1 / L) to 0.5: two images (found by search; any such length would do).
  for (const double length : {0.10037, 0.10222, 0.1037}) {
    INFO("L = " << length);
    State st;
    st.domain.periodic = {true, true, true};
    st.domain.length = Vec3(length, length, length);
    std::vector<std::pair<Index, Index>> pairs;
    for (int axis = 0; axis < 3; ++axis) {
      for (int step = -3; step <= 3; ++step) {
        for (const double sign : {1.0, -1.0}) {
          double half = 0.5 * length;
          for (int s = 0; s < std::abs(step); ++s) half = std::nextafter(half, step > 0 ? 1.0 : 0.0);
          // d = a - b is exactly +-half on this axis (a at 0), small on the others.
          const Vec3 a = Vec3::Zero();
          Vec3 b(0.01 * length, -0.02 * length, 0.03 * length);
          b[axis] = -sign * half;
          const Index first = static_cast<Index>(st.particles.size());
          st.particles.add(first, a, 0.01, 2650.0);
          st.particles.add(first + 1, b, 0.01, 2650.0);
          pairs.emplace_back(first, first + 1);
        }
      }
    }
    ContactSet& c = st.pairs;
    c.resize(pairs.size(), false);
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      c.first[k] = pairs[k].first;
      c.second[k] = pairs[k].second;
      c.force.set(k, Vec3(1.0 + k, -2.0, 0.5 * k));
      c.stiffness[k] = 1e5 * (1.0 + k);
      c.damping[k] = 3.0 + k;
      c.regime[k] = ContactCase::I;
    }
    CellResponse expected_response{Vec3::Zero(), Vec3::Zero()};
    const Mat3 expected = reference_stress(st, &expected_response);
    const double volume = sample_box(st).volume();
    const CellLoad load = cell_load(st);
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) REQUIRE(load.stress(i, j) == expected(i, j) / volume);
      REQUIRE(load.response.stiffness[i] == expected_response.stiffness[i] / volume);
      REQUIRE(load.response.damping[i] == expected_response.damping[i] / volume);
    }
  }
}

// The overlap guard's measure found by the force loops as they go (Simulation::
// max_relative_overlap) against its definition over the stored overlaps, after many steps: sphere
// pairs and walls, both laws, one and two threads (each thread its own ranges' maximum).
TEST_CASE("The force loops' overlap guard measure is its definition's, for any number of threads",
          "[measure][walls][determinism]") {
  for (const bool rough : {false, true}) {
    for (const bool walls_on_z : {false, true}) {
      std::vector<double> by_threads;
      for (const int threads : {1, 2}) {
        INFO((rough ? "rough-gw" : "hertz")
             << (walls_on_z ? ", walls on z" : ", periodic cell") << ", " << threads << " thread(s)");
        const auto made = compressed_gas(rough, walls_on_z, 300, 23, 2e4, threads);
        Simulation& sim = *made;
        std::size_t checked = 0;
        for (int round = 0; round < 40; ++round) {
          sim.run(200);
          const double want = reference_overlap(sim.state());
          REQUIRE(sim.max_relative_overlap() == want);
          checked += want > 0.0 ? 1 : 0;
        }
        CHECK(checked >= 10);  // not only zeros compared (the rough gas touches later)
        if (walls_on_z) {      // the walls take part: some sphere presses into one
          bool wall_overlap = false;
          for (const double o : sim.wall_contacts().overlap) wall_overlap = wall_overlap || o > 0.0;
          CHECK(wall_overlap);
        }
        by_threads.push_back(sim.max_relative_overlap());
      }
      CHECK(by_threads[0] == by_threads[1]);
    }
  }
  // Not tracked: NaN, never a stale or zero value a guard would take for "no overlap".
  SimulationConfig untracked;
  untracked.track_overlap = false;
  Domain d;
  d.periodic = {true, true, true};
  d.length = Vec3(0.08, 0.08, 0.08);
  Material m = test::elastic_material(0.3, 0.3);
  Simulation sim(test::random_gas(100, 0.08, 0.004, 0.006, m.density, 3, d), d, {m}, ContactModel{}, untracked);
  sim.run(10);
  CHECK(std::isnan(sim.max_relative_overlap()));
}

// The loops' filter (PairKernel::worst_overlap) skips a lane only when its quotient cannot exceed
// the lane's worst so far: quotients that rise by an ulp or two at a time, and some equal, must
// all be seen. Scalar and vector forms, against the maximum of the quotients themselves.
TEST_CASE("The overlap guard's filter lets every larger quotient through", "[measure][simd]") {
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> radius(0.002, 0.02), unit(0.0, 1.0);
  for (int series = 0; series < 200; ++series) {
    const double base = 1e-4 + 0.1 * unit(rng);
    const int steps = 64;
    double want = 0.0, got_scalar = 0.0;
    simd::Real got_vector = constant<simd::Real>(0.0);
    for (int i = 0; i < steps; ++i) {
      // Lane i % kLanes of the vector; the scalar sees every value.
      double ov[simd::kLanes], ra[simd::kLanes], rb[simd::kLanes];
      for (int l = 0; l < simd::kLanes; ++l) {
        ra[l] = radius(rng);
        rb[l] = radius(rng);
        const double m = std::min(ra[l], rb[l]);
        // A quotient an ulp or so above the last, or equal, or a gap (overlap <= 0).
        const double target = base * (1.0 + (i + (unit(rng) < 0.3 ? 0 : 1)) * 0x1p-52);
        ov[l] = unit(rng) < 0.1 ? -target * m : target * m;
        if (ov[l] > 0.0) want = std::max(want, ov[l] / m);
        sdem::detail::PairKernel::worst_overlap(ov[l], ra[l], rb[l], got_scalar);
      }
      simd::Real o, a, b;
      std::memcpy(&o, ov, sizeof o);
      std::memcpy(&a, ra, sizeof a);
      std::memcpy(&b, rb, sizeof b);
      sdem::detail::PairKernel::worst_overlap(o, a, b, got_vector);
    }
    double got = 0.0;
    for (int l = 0; l < simd::kLanes; ++l) got = std::max(got, got_vector[l]);
    INFO("series " << series);
    REQUIRE(got_scalar == want);
    REQUIRE(got == want);
  }
}
