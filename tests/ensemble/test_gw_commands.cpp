// `sdem gw` and `sdem gw-table`: the documented JSON keys, the normalisation switch at
// alpha' = 1, profiles whose pressure integrates to the printed P*, tables that are written
// whole, and bad options (exit 2, the option named).
#include "engine/gw/table.hpp"
#include "tests/cli_support.hpp"

#include <unistd.h>
#include <nlohmann/json.hpp>

#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

using sdem::test::run_sdem;

TEST_CASE("sdem gw --json reports P*, its normalisation and the iteration", "[cli][gw]") {
  auto r = run_sdem("gw --mu 10 --alpha-prime 0.5 --json");
  REQUIRE(r.code == 0);
  auto j = nlohmann::json::parse(r.out);
  for (const char* key :
       {"p_star", "normalisation", "iterations", "residual", "grid_error", "model", "mu", "alpha_prime"})
    CHECK(j.contains(key));
  CHECK(j["normalisation"] == "sigma");
  CHECK(j["model"] == "modified");
  CHECK(j["iterations"].get<int>() > 0);
  CHECK(j["residual"].get<double>() < 1e-10);
  CHECK(j["p_star"].get<double>() == j["force_over_hertz_sigma"].get<double>());
  // Case I: normalised by P_H(delta) = alpha'^(3/2) P_H(sigma).
  r = run_sdem("gw --mu 10 --alpha-prime 3 --json --model classic");
  REQUIRE(r.code == 0);
  j = nlohmann::json::parse(r.out);
  CHECK(j["normalisation"] == "delta");
  CHECK(j["model"] == "classic");
  CHECK(j["p_star"].get<double>() * std::pow(3.0, 1.5) ==
        Approx(j["force_over_hertz_sigma"].get<double>()).epsilon(1e-12));
  r = run_sdem("gw --mu 10 --alpha-prime 0.5");
  CHECK(r.code == 0);
  CHECK_THAT(r.out, Catch::Contains("P* = ") && Catch::Contains("normalised by P_H(sigma)"));
}

TEST_CASE("sdem gw --profile integrates to its P*", "[cli][gw]") {
  // In the profile's units (radius / sqrt(R x), pressure / Hertz peak at overlap x) the force is
  // P / P_H(x) = 3 int r p dr; each rough annulus contributes 3 r_j p_j dr exactly, the Hertz
  // part (alpha' / x)^(3/2).
  for (double ap : {-1.0, 0.5, 3.0}) {
    INFO("alpha' " << ap);
    std::ostringstream args;
    args << "gw --mu 4 --alpha-prime " << ap;
    const auto j = nlohmann::json::parse(run_sdem(args.str() + " --json").out);
    const auto r = run_sdem(args.str() + " --profile");
    REQUIRE(r.code == 0);
    std::istringstream in(r.out);
    std::string line;
    std::getline(in, line);
    CHECK(line == "r_star,p_star,p_hertz,p_rough,w_star,w_hertz,w_rough,gap");
    std::vector<double> radius, rough;
    while (std::getline(in, line)) {
      double v[8];
      REQUIRE(std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf", v, v + 1, v + 2, v + 3, v + 4, v + 5, v + 6,
                          v + 7) == 8);
      CHECK(v[1] == Approx(v[2] + v[3]).epsilon(1e-9));
      CHECK(v[4] == Approx(v[5] + v[6]).epsilon(1e-9));
      radius.push_back(v[0]);
      rough.push_back(v[3]);
    }
    REQUIRE(radius.size() == 128);
    const double dr = radius[1] - radius[0];
    double p = 0.0;
    for (std::size_t i = 0; i < radius.size(); ++i) p += 3.0 * radius[i] * rough[i] * dr;
    const double x = ap > 1.0 ? ap : 1.0;
    p += ap > 0.0 ? std::pow(ap / x, 1.5) : 0.0;
    CHECK(p == Approx(j["p_star"].get<double>()).epsilon(1e-7));
  }
  const auto c = run_sdem("gw --model classic --mu 4 --alpha-prime 0.5 --profile");
  CHECK(c.out.rfind("r_star,p_star,w_star,gap\n", 0) == 0);
}

TEST_CASE("sdem gw-table writes a whole table that the law can read", "[cli][gw]") {
  const auto out =
      (std::filesystem::temp_directory_path() / ("sdem_test_gw_table_" + std::to_string(::getpid()) + ".csv")).string();
  std::filesystem::remove(out);
  const std::string args = "--mu-min 2 --mu-max 8 --mu-points 3 --points 11 --case1-points 4 --cells 32 --out " + out;
  auto r = run_sdem("gw-table --quiet " + args);
  REQUIRE(r.code == 0);
  REQUIRE(std::filesystem::exists(out));
  CHECK_FALSE(std::filesystem::exists(out + ".part"));
  std::ifstream f(out);
  const std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  const sdem::gw::Table t = sdem::gw::Table::parse(text, out);
  CHECK(t.command() == "sdem gw-table " + args);
  CHECK(t.mu_nodes().size() == 3);
  CHECK(t.nodes() == 11 + 3);
  // Bad options: exit 2, the option named, nothing written.
  std::filesystem::remove(out);
  sdem::test::expect_bad_input("gw-table --mu-min 5 --mu-max 2 --out " + out,
                               "--mu-min, --mu-max: need 0 < mu-min < mu-max <= 1e12 (got 5, 2)");
  CHECK_FALSE(std::filesystem::exists(out));
  sdem::test::expect_bad_input("gw-table --mu 4,2 --out " + out,
                               "--mu: the nodes must be in (0, 1e12] and increasing (got 2 at position 2)");
}

TEST_CASE("sdem gw refuses bad options with exit 2", "[cli][gw][input]") {
  using sdem::test::expect_bad_input;
  expect_bad_input("gw --mu -1 --alpha-prime 0", "--mu: must be in (0, 1e12] (got -1)");
  expect_bad_input("gw --mu 1 --alpha-prime -4",
                   "--alpha-prime: must be in [-3, 1e12]; eq. 43 acts from a gap of 3 sigma (got -4)");
  // Finite values past the solver's domain overflowed its gap to NaN and read outside the summit
  // table (a crash the command-line fuzzer found).
  expect_bad_input("gw --mu 1e308 --alpha-prime 1", "--mu: must be in (0, 1e12] (got 1e+308)");
  expect_bad_input("gw --mu 1 --alpha-prime 1e308",
                   "--alpha-prime: must be in [-3, 1e12]; eq. 43 acts from a gap of 3 sigma (got 1e+308)");
  expect_bad_input("gw --mu 10 --alpha-prime 1 --extent 1e308", "--extent: must be in [4, 1e6] sigma (got 1e+308)");
  expect_bad_input("gw --mu 1 --alpha-prime 0 --model smooth", "--model: must be modified or classic (got smooth)");
  expect_bad_input("gw --mu 1 --alpha-prime 0 --cells 3", "--cells: must be in [8, 4096] (got 3)");
}
