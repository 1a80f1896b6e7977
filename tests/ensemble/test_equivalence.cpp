// Equivalence by two one-sided tests: the interval is the textbook (1 - 2 alpha) Student-t
// interval of the mean paired difference (t from a printed table), the verdict its inclusion in
// (-margin, margin); the fixed sequence stops at the first failure; a database is equivalent to
// itself, and roughness 0 is not equivalent to roughness 0.005 in its case shares.
#include "ensemble/stats/equivalence.hpp"

#include "tests/cli_support.hpp"

#include <unistd.h>
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

using namespace sdem;

namespace {

// n values of mean m and sample sd s exactly: m + s z_i with z standardised.
std::vector<double> with_moments(int n, double m, double s) {
  std::vector<double> z(n);
  double mean = 0.0, ss = 0.0;
  for (int i = 0; i < n; ++i) mean += (z[i] = std::sin(1.0 + 2.3 * i));
  mean /= n;
  for (double& v : z) ss += (v - mean) * (v - mean);
  const double sd = std::sqrt(ss / (n - 1));
  for (double& v : z) v = m + s * (v - mean) / sd;
  return z;
}

ReplicateValues as_replicates(const std::vector<double>& v) {
  ReplicateValues out;
  for (std::size_t i = 0; i < v.size(); ++i) out[static_cast<int>(i)] = v[i];
  return out;
}

}  // namespace

TEST_CASE("TOST: the 90 % Student-t interval of the mean difference inside the margin", "[stats][equivalence]") {
  const int n = 10;
  const std::vector<double> base = with_moments(n, 5.0, 1.0);  // sd 1: margin = fraction x 1
  const std::vector<double> diff = with_moments(n, 0.1, 0.2);
  std::vector<double> setting(n);
  for (int i = 0; i < n; ++i) setting[i] = base[i] + diff[i];
  // t_{0.95, 9} = 1.833113 (printed tables): 0.1 +- 1.833113 x 0.2 / sqrt(10) = [-0.01594, 0.21594].
  const double half = 1.833113 * 0.2 / std::sqrt(10.0);
  const EquivalenceCheck pass =
      equivalence_check("q", 0.0, false, as_replicates(base), as_replicates(setting), 0.05, 0.22);
  CHECK(pass.n == 10);
  CHECK(pass.mean_difference == Approx(0.1));
  CHECK(pass.lower == Approx(0.1 - half).epsilon(1e-5));
  CHECK(pass.upper == Approx(0.1 + half).epsilon(1e-5));
  CHECK(pass.baseline_sd == Approx(1.0));
  CHECK(pass.margin == Approx(0.22));
  CHECK(pass.equivalent);
  CHECK_FALSE(equivalence_check("q", 0.0, false, as_replicates(base), as_replicates(setting), 0.05, 0.21).equivalent);
  // Only replicates both have are paired.
  ReplicateValues fewer = as_replicates(setting);
  fewer.erase(3);
  CHECK(equivalence_check("q", 0.0, false, as_replicates(base), fewer, 0.05, 0.5).n == 9);
  // On a log scale the differences are of the logs; a non-positive value is never equivalent.
  std::vector<double> scaled(n);
  for (int i = 0; i < n; ++i) scaled[i] = base[i] * 1.001;
  const EquivalenceCheck rel = equivalence_check("q", 0.1, true, as_replicates(base), as_replicates(scaled), 0.05, 0.5);
  CHECK(rel.mean_difference == Approx(std::log(1.001)));
  CHECK(rel.equivalent);
  scaled[2] = -1.0;
  CHECK_FALSE(equivalence_check("q", 0.1, true, as_replicates(base), as_replicates(scaled), 0.05, 0.5).equivalent);
  CHECK_THROWS(equivalence_check("q", 0.0, false, as_replicates(base), as_replicates(setting), 0.6, 0.5));
  // A baseline of zero spread (every contact in case III): without a resolution only equal values
  // are equivalent; with a share's step of one contact in 2,000, one contact of one specimen of 50
  // moving to case II is far inside (mean difference 1e-5: the time-step study's case), and a
  // shift of 2 % of the contacts in every specimen is not.
  std::vector<double> ones(50, 1.0), one_moved(50, 1.0), shifted(50, 0.98);
  one_moved[17] = 1.0 - 1.0 / 2000.0;
  const ReplicateValues b1 = as_replicates(ones);
  CHECK_FALSE(equivalence_check("s", 0.0, false, b1, as_replicates(one_moved), 0.05, 0.5).equivalent);
  const EquivalenceCheck stepped =
      equivalence_check("s", 0.0, false, b1, as_replicates(one_moved), 0.05, 0.5, 1.0 / 2000);
  CHECK(stepped.margin == Approx(5e-4));
  CHECK(stepped.mean_difference == Approx(-1e-5));
  CHECK(stepped.equivalent);
  CHECK_FALSE(equivalence_check("s", 0.0, false, b1, as_replicates(shifted), 0.05, 0.5, 1.0 / 2000).equivalent);
  CHECK(equivalence_check("s", 0.0, false, b1, b1, 0.05, 0.5).equivalent);  // equal: equivalent without one
  // Where half the sd is larger, the resolution does not matter.
  CHECK(equivalence_check("q", 0.0, false, as_replicates(base), as_replicates(setting), 0.05, 0.22, 1e-3).margin ==
        Approx(0.22));
}

TEST_CASE("The fixed sequence stops at the first setting not shown equivalent", "[stats][equivalence]") {
  auto setting = [](bool ok) {
    SettingVerdict s;
    EquivalenceCheck c;
    c.equivalent = ok;
    s.checks = {c, c};
    return s;
  };
  std::vector<SettingVerdict> v = {setting(true), setting(false), setting(true)};
  CHECK(apply_fixed_sequence(v) == 0);
  CHECK((v[0].tested && v[0].equivalent));
  CHECK((v[1].tested && !v[1].equivalent));
  CHECK((!v[2].tested && !v[2].equivalent));
  std::vector<SettingVerdict> all = {setting(true), setting(true)};
  CHECK(apply_fixed_sequence(all) == 1);
}

TEST_CASE("sdem equivalence: a database against itself is equivalent, another roughness is not",
          "[ensemble][equivalence][cli]") {
  const std::string study = std::string(SDEM_TEST_DATA "/studies/tiny.json");
  const auto db =
      (std::filesystem::temp_directory_path() / ("sdem_equivalence_tiny_" + std::to_string(::getpid()) + ".db"))
          .string();
  for (const char* s : {"", "-wal", "-shm"}) std::filesystem::remove(db + s);
  REQUIRE(test::run_sdem("run " + study + " --db " + db + " --quiet").code == 0);
  const test::CliResult self = test::run_sdem("equivalence --db " + db + " --against " + db + " --format json");
  REQUIRE(self.code == 0);
  const nlohmann::json doc = nlohmann::json::parse(self.out);
  REQUIRE(doc.at("settings").size() == 2);
  for (const auto& s : doc.at("settings")) {
    CHECK(s.at("equivalent").get<bool>());
    CHECK(s.at("checks").size() >= 5);  // the preparation's five and the stresses the strains reach
  }
  // Case 1 (roughness 0.005) against case 0 (smooth): the case shares differ by design.
  const test::CliResult rough = test::run_sdem("equivalence --db " + db + " --format json");
  REQUIRE(rough.code == 0);
  const nlohmann::json r = nlohmann::json::parse(rough.out);
  REQUIRE(r.at("settings").size() == 1);
  CHECK_FALSE(r.at("settings")[0].at("equivalent").get<bool>());
  const test::CliResult table = test::run_sdem("equivalence --db " + db);
  CHECK_THAT(table.out, Catch::Contains("not shown equivalent"));
  CHECK(test::run_sdem("equivalence --db " + db + " --baseline 7").code == 2);
}
