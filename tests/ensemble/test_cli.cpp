// The command line: exit codes (0 ok, 1 runtime failure, 2 bad input), messages, and the
// `sdem law` CSV against the law evaluated directly.
#include "engine//contact/rough_gw.hpp"
#include "ensemble/io/packing.hpp"
#include "tests/cli_support.hpp"
#include "tests/support.hpp"

#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <unistd.h>
#include <array>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>

using Result = sdem::test::CliResult;
using sdem::test::run_sdem;

TEST_CASE("sdem --help and subcommand help exit 0", "[cli]") {
  const Result top = run_sdem("--help");
  CHECK(top.code == 0);
  CHECK_THAT(top.out, Catch::Contains("bench") && Catch::Contains("law") && Catch::Contains("demo") &&
                          Catch::Contains("gw-table") && Catch::Contains("gw ") &&
                          Catch::Contains("Exit codes: 0 ok, 1 runtime failure, 2 bad input"));
  for (const char* sub : {"bench", "law", "demo", "gw", "gw-table"}) {
    const Result r = run_sdem(std::string(sub) + " --help");
    INFO(sub);
    CHECK(r.code == 0);
    CHECK_THAT(r.out, Catch::Contains("--"));
  }
}

TEST_CASE("Bad input exits 2 with a message naming the option or line", "[cli][input]") {
  using sdem::test::expect_bad_input;
  CHECK(run_sdem("frobnicate").code == 2);
  expect_bad_input("law --mu 0.5 --sigma 1e-5 --radius 0.005 --modulus 1e9",
                   "--mu: must be in [1, 50] for the table coefficients (got 0.5)");
  expect_bad_input("law --mu 10 --sigma -1e-5 --radius 0.005 --modulus 1e9",
                   "--sigma: roughness must be >= 0 m (got -1e-05)");
  expect_bad_input("law --mu 10 --sigma 1e-5 --radius 0.005 --modulus 1e9 --coefficients fit",
                   "--coefficients: unknown coefficient source 'fit'");
  expect_bad_input("law --mu 150 --sigma 1e-5 --radius 0.005 --modulus 1e9 --coefficients gw-solver",
                   "--mu: must be in [0.5, 100] for the gw-solver coefficients (got 150)");
  expect_bad_input("bench --packing /nonexistent.txt",
                   "/nonexistent.txt: cannot read it (No such file or directory); a packing file is a regular file");
  expect_bad_input("bench --packing " SDEM_TEST_DATA "/bad_line.txt --steps 1",
                   "bad_line.txt:4: 'x0.2' is not a number");
  expect_bad_input("bench --packing " SDEM_TEST_DATA "/two_spheres.txt --steps 1 --law soft",
                   "--law: unknown normal law 'soft'; use hertz or rough-gw");
}

TEST_CASE("sdem law prints the law evaluated directly", "[cli][rough]") {
  const Result r =
      run_sdem("law --mu 10 --sigma 2e-5 --radius 0.005 --modulus 2e9 --from -6.5e-5 --to 5.5e-5 --points 13");
  REQUIRE(r.code == 0);
  std::istringstream in(r.out);
  std::string line;
  std::getline(in, line);
  CHECK(line == "overlap,force,stiffness,case");
  const sdem::RoughPolynomials p = sdem::rough_polynomials(10.0, sdem::RoughCoefficients::table);
  int rows = 0;
  while (std::getline(in, line)) {
    double d, f, k;
    char kase[8];
    REQUIRE(std::sscanf(line.c_str(), "%lf,%lf,%lf,%7s", &d, &f, &k, kase) == 4);
    const sdem::NormalResult want =
        sdem::RoughGwNormal::evaluate_with(p, sdem::test::rough_contact(d, 0.005, 2e9, 2e-5));
    CHECK(f == Approx(want.force).epsilon(1e-9).margin(1e-300));
    CHECK(k == Approx(want.stiffness).epsilon(1e-9).margin(1e-300));
    const std::string expected = d >= 2e-5 ? "I" : d > 0 ? "II" : d > -6e-5 ? "III" : "none";
    CHECK(std::string(kase) == expected);
    ++rows;
  }
  CHECK(rows == 13);
}

TEST_CASE("sdem bench --json reports the documented keys", "[cli][bench]") {
  const Result r = run_sdem("bench --packing " SDEM_TEST_DATA "/two_spheres.txt --steps 10 --json");
  REQUIRE(r.code == 0);
  for (const char* key : {"\"particles\":2", "\"steps\":10", "\"threads\":1", "\"wall_s\"", "\"particle_steps_per_s\"",
                          "\"contacts_start\":1", "\"contacts_end\""}) {
    INFO(key);
    CHECK_THAT(r.out, Catch::Contains(key));
  }
}

TEST_CASE("sdem bench --write-packing: the final state as a packing, --local-damping slows it", "[cli][bench]") {
  // Two overlapping spheres of equal mass push each other apart: momentum stays zero, so the
  // written velocities are exactly opposite, and the gap between the centres grows.
  const std::string stem =
      (std::filesystem::temp_directory_path() / ("sdem_cli_" + std::to_string(::getpid()) + "_bench")).string();
  const std::string out = stem + "_written.txt", damped = stem + "_damped.txt";
  const std::string cmd = "bench --packing " SDEM_TEST_DATA "/two_spheres.txt --steps 200 --dt 1e-6 --write-packing ";
  REQUIRE(run_sdem(cmd + out).code == 0);
  REQUIRE(run_sdem(cmd + damped + " --local-damping 0.9").code == 0);
  const sdem::Packing in = sdem::read_packing_file(SDEM_TEST_DATA "/two_spheres.txt");
  const sdem::Packing a = sdem::read_packing_file(out), b = sdem::read_packing_file(damped);
  CHECK(a.box == in.box);
  CHECK(a.id == in.id);
  CHECK(a.radius == in.radius);
  REQUIRE(a.has_velocity);
  CHECK(a.velocity[0].x() < 0.0);
  CHECK(a.velocity[0] == -a.velocity[1]);
  CHECK((a.position[1] - a.position[0]).norm() > (in.position[1] - in.position[0]).norm());
  CHECK(b.velocity[0] == -b.velocity[1]);
  CHECK(b.velocity[0].norm() < a.velocity[0].norm());
  sdem::test::expect_bad_input("bench --packing " SDEM_TEST_DATA "/two_spheres.txt --local-damping 1.5",
                               "--local-damping: must be in [0, 1)");
  std::filesystem::remove(out);
  std::filesystem::remove(damped);
}
