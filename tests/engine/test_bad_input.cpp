// Bad input gets a clear error that names the field or line.
#include "engine/contact/damping.hpp"
#include "engine/core/error.hpp"
#include "ensemble/io/packing.hpp"
#include "tests/support.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <vector>

using namespace sdem;

namespace {
Packing parse(const std::string& text) {
  std::istringstream in(text);
  return read_packing(in, "pack.txt");
}
}  // namespace

TEST_CASE("Packing reader: a bad line names the file and line", "[input][packing]") {
  const std::string head = "# test box 0 1 0 1 0 1\n# columns: id x y z radius\n";
  CHECK_THROWS_MATCHES(parse(head + "1 0.1 0.2 0.3 0.01\n2 0.4 zz 0.3 0.01\n"), InputError,
                       Catch::Message("pack.txt:4: 'zz' is not a number; expected `id x y z radius [vx vy vz]`"));
  CHECK_THROWS_MATCHES(parse(head + "1 0.1 0.2 0.3 -0.01\n"), InputError,
                       Catch::Message("pack.txt:3: radius must be > 0 m (got -0.01)"));
  CHECK_THROWS_MATCHES(
      parse(head + "1 0.1 0.2 0.3\n"), InputError,
      Catch::Message("pack.txt:3: expected 5 columns (id x y z radius) or 8 (id x y z radius vx vy vz), got 4"));
  CHECK_THROWS_MATCHES(parse(head + "1 0.1 0.2 0.3 0.01\n1 0.5 0.2 0.3 0.01\n"), InputError,
                       Catch::Message("pack.txt:4: duplicate id 1"));
  CHECK_THROWS_MATCHES(parse(head + "1 0.1 0.2 0.3 0.01\n2 0.5 0.2 0.3 0.01 1 2 3\n"), InputError,
                       Catch::Message("pack.txt:4: has 8 columns but earlier lines have 5"));
  CHECK_THROWS_MATCHES(parse("# box 0 1 0 -1 0 1\n1 0.1 0.2 0.3 0.01\n"), InputError,
                       Catch::Message("pack.txt:1: box: upper bound of y must exceed the lower bound"));
  CHECK_THROWS_MATCHES(read_packing_file("/nonexistent/p.txt"), InputError,
                       Catch::Message("/nonexistent/p.txt: cannot read it (No such file or directory); a packing file "
                                      "is a regular file of at most 536870912 bytes"));
  const Packing ok = parse(head + "1 0.1 0.2 0.3 0.01\n2 0.5 0.2 0.3 0.02\n");
  CHECK(ok.radius.size() == 2);
  CHECK(ok.has_box);
}

TEST_CASE("Packing writer: read_packing reads back the same doubles", "[input][packing]") {
  Packing pk;
  pk.box = {-0.5, 1.0 / 3.0, 0.0, 0.2, 1e-3, std::nextafter(2.0, 3.0)};
  pk.has_box = pk.has_velocity = true;
  pk.id = {7, 3};
  pk.position = {Vec3(0.1, 1.0 / 7.0, std::nextafter(0.2, 0.0)), Vec3(-0.25, 1e-300, 0.3)};
  pk.radius = {0.0101, 2.0 / 3.0 * 1e-2};
  pk.velocity = {Vec3(-1.0 / 9.0, 0.0, 5e-17), Vec3(1e10, -2.5, 1.0 / 11.0)};
  const Packing back = parse(format_packing(pk, "made by a test"));
  CHECK(back.box == pk.box);
  CHECK(back.has_velocity);
  CHECK(back.id == pk.id);
  CHECK(back.radius == pk.radius);
  for (std::size_t i = 0; i < 2; ++i) {
    CHECK(back.position[i] == pk.position[i]);
    CHECK(back.velocity[i] == pk.velocity[i]);
  }
  CHECK_THROWS_AS(format_packing(pk, "two\nlines"), std::logic_error);
}

TEST_CASE("Engine input: materials, particles and the time step are checked", "[input][simulation]") {
  Particles p;
  p.add(0, Vec3(0.0, 0.0, 0.0), 0.01, 2500.0);
  p.add(1, Vec3(0.05, 0.0, 0.0), 0.01, 2500.0);

  Material zero_density = test::elastic_material();
  zero_density.density = 0.0;
  CHECK_THROWS_MATCHES(Simulation(p, Domain{}, {zero_density}, ContactModel{}, SimulationConfig{}), InputError,
                       Catch::Message("materials/0/density: must be > 0 kg/m^3 (got 0)"));

  Material bad_e = test::elastic_material();
  bad_e.restitution = 1.5;
  CHECK_THROWS_MATCHES(Simulation(p, Domain{}, {bad_e}, ContactModel{}, SimulationConfig{}), InputError,
                       Catch::Message("materials/0/restitution: must be in (0, 1] (got 1.5)"));

  Particles negative = p;
  negative.radius[1] = -0.01;
  CHECK_THROWS_MATCHES(Simulation(negative, Domain{}, {test::elastic_material()}, ContactModel{}, SimulationConfig{}),
                       InputError, Catch::Message("particle 1: radius must be > 0 m (got -0.01)"));

  SimulationConfig too_big;
  too_big.time_step = 1e-2;
  Simulation sim(p, Domain{}, {test::elastic_material()}, ContactModel{}, too_big);
  CHECK_THROWS_WITH(sim.compute_forces(), Catch::StartsWith("time_step: 0.01 s is above the stable time step") &&
                                              Catch::Contains("use at most"));

  Domain periodic;
  periodic.periodic = {false, false, true};
  Wall across;
  across.axis = 2;
  CHECK_THROWS_MATCHES(
      Simulation(p, periodic, {test::elastic_material()}, ContactModel{}, SimulationConfig{}, {across}), InputError,
      Catch::Message("walls/0/axis: a wall cannot lie across a periodic axis"));
}

TEST_CASE("Damping ratio from restitution inverts the collision integral", "[contact][damping]") {
  CHECK(damping_ratio_from_restitution(1.0) == 0.0);
  CHECK(restitution_from_damping_ratio(0.0) == Approx(1.0).epsilon(1e-6));
  for (double e : {0.1, 0.3, 0.5, 0.7, 0.9, 0.99}) {
    CHECK(restitution_from_damping_ratio(damping_ratio_from_restitution(e)) == Approx(e).epsilon(1e-6));
  }
  // Independent reference: LIGGGHTS's coefficient a_d = 2 sqrt(5/6) |beta|, beta =
  // ln e / sqrt(ln^2 e + pi^2), was measured to give e = 0.4997-0.4998 for e = 0.5 when the
  // damping may pull at the end of the contact (the peers' runs). Without the clamp our
  // integral must give the same.
  const double beta = std::log(0.5) / std::sqrt(std::log(0.5) * std::log(0.5) + kPi * kPi);
  CHECK(restitution_from_damping_ratio(2.0 * std::sqrt(5.0 / 6.0) * std::abs(beta), false) ==
        Approx(0.4997).epsilon(0.001));
  // With the clamp the same coefficient rebounds faster: the attractive tail is cut off.
  CHECK(restitution_from_damping_ratio(2.0 * std::sqrt(5.0 / 6.0) * std::abs(beta), true) > 0.52);
  CHECK_THROWS_WITH(damping_ratio_from_restitution(0.0), "restitution: must be in (0, 1] (got 0.000000)");
}

// The root is solved once per restitution and process (damping.cpp): threads asking for the same
// new values at once get one answer each, the root of the collision integral.
TEST_CASE("Damping ratios asked for by several threads at once are the same root", "[contact][damping]") {
  const std::vector<double> values{0.37, 0.61, 0.83};
  std::vector<std::vector<double>> seen(4);
  std::vector<std::thread> threads;
  for (std::size_t t = 0; t < seen.size(); ++t)
    threads.emplace_back([&, t] {
      for (int round = 0; round < 3; ++round)
        for (double e : values) seen[t].push_back(damping_ratio_from_restitution(e));
    });
  for (std::thread& t : threads) t.join();
  for (std::size_t t = 0; t < seen.size(); ++t) {
    REQUIRE(seen[t].size() == 3 * values.size());
    for (std::size_t k = 0; k < seen[t].size(); ++k) REQUIRE(seen[t][k] == seen[0][k % values.size()]);
  }
  for (std::size_t k = 0; k < values.size(); ++k)
    CHECK(restitution_from_damping_ratio(seen[0][k]) == Approx(values[k]).epsilon(1e-6));
}
