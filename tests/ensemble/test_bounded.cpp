// Intervals inside their bounds (issue 36, item 2; docs/STATISTICS.md, "Intervals inside their
// bounds"): no interval sdem prints for a quantity bounded by definition (its descriptor's range:
// shares, fractions, porosity in [0, 1]; counts and stresses in [0, inf)) leaves the range, a
// clipped one says so, and a share that is the same in every realisation is reported as such.
#include "ensemble/analysis/analysis.hpp"
#include "ensemble/analysis/trend.hpp"
#include "ensemble/quantities/quantities.hpp"
#include "ensemble/stats/stats.hpp"

#include "tests/cli_support.hpp"

#include <nlohmann/json.hpp>

#include <catch2/catch.hpp>

#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

using namespace sdem;
using nlohmann::json;

TEST_CASE("clip_to_range keeps an interval inside its quantity's range", "[stats][bounded]") {
  double lo = -0.01, hi = 0.02;
  CHECK(clip_to_range(lo, hi, Range::unit_interval));
  CHECK(lo == 0.0);
  CHECK(hi == 0.02);
  lo = 0.9, hi = 1.2;
  CHECK(clip_to_range(lo, hi, Range::unit_interval));
  CHECK(hi == 1.0);
  lo = -3.0, hi = 1.2;
  CHECK(clip_to_range(lo, hi, Range::non_negative));
  CHECK(lo == 0.0);
  CHECK(hi == 1.2);
  lo = -3.0;
  CHECK_FALSE(clip_to_range(lo, hi, Range::real));
  CHECK(lo == -3.0);
  lo = 0.1, hi = 0.2;
  CHECK_FALSE(clip_to_range(lo, hi, Range::unit_interval));
}

TEST_CASE("No interval of summary or bands for a bounded quantity leaves its range", "[ensemble][bounded][slow]") {
  // Two realisations: t(0.975, 1) = 12.7 makes the intervals of the small shares reach below 0.
  std::ifstream in(SDEM_TEST_DATA "/studies/quick.json");
  json doc = json::parse(in);
  doc["realisations"] = 2;
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("sdem_bounded_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string study = (dir / "two.json").string(), db = (dir / "two.db").string();
  std::ofstream(study) << doc.dump(2);
  REQUIRE(test::run_sdem("run " + study + " --db " + db + " --new --quiet").code == 0);
  const test::CliResult s = test::run_shell(SDEM_BINARY " summary --format json --db " + db + " 2>/dev/null");
  REQUIRE(s.code == 0);
  int clipped = 0, constant = 0, bounded = 0;
  for (const json& c : json::parse(s.out))
    for (const auto& [name, v] : c["scalars"].items()) {
      const ScalarQuantity* q = find_scalar_quantity(name);
      REQUIRE(q);
      if (q->range == Range::real || v["lower"].is_null()) continue;
      INFO(name << " case " << c["case"]);
      ++bounded;
      CHECK(v["lower"].get<double>() >= 0.0);
      if (q->range == Range::unit_interval) CHECK(v["upper"].get<double>() <= 1.0);
      clipped += v["clipped"].get<bool>();
      constant += v["constant"].get<bool>();
      if (v["constant"].get<bool>()) CHECK(v["lower"] == v["upper"]);
    }
  CHECK(bounded > 10);
  CHECK(clipped > 0);   // the check above could fail without the clipping
  CHECK(constant > 0);  // the smooth case: no contact in case I or II, a share of 0 in both
  // In process (the commands' own functions): 20-odd quantities x 3 kinds of sdem processes cost CI time.
  for (const RecordQuantity& q : record_quantities()) {
    if (q.range == Range::real) continue;
    for (const char* kind : {"mean", "prediction", "simultaneous"}) {
      std::ostringstream out, warnings;
      write_bands(compute_bands(db, q.name, 0.95, parse_band_kind(kind)), "json", out, warnings);
      const json doc = json::parse(out.str());  // kept: a range-for over a member of a temporary would dangle
      for (const json& block : doc["cases"])
        for (const json& p : block["points"]) {
          if (p["lower"].is_null()) continue;
          INFO(q.name << " " << kind << " x " << p["x"]);
          CHECK(p["lower"].get<double>() >= 0.0);
          if (q.range == Range::unit_interval) CHECK(p["upper"].get<double>() <= 1.0);
        }
    }
  }
  // sdem trend: the levels' intervals and the fitted band of every bounded scalar.
  int trend_clipped = 0;
  for (const ScalarQuantity& q : scalar_quantities()) {
    if (q.range == Range::real) continue;
    for (const int degree : {0, 1}) {
      TrendOptions o;
      o.db = db;
      o.quantity = q.name;
      o.over = "/roughness/relative";
      o.fit_degree = degree;
      const json t = trend_json(compute_trend(o));
      INFO(q.name << " degree " << degree);
      for (const json& g : t["groups"])
        for (const json& l : g["levels"]) {
          if (l["lower"].is_null()) continue;
          CHECK(l["lower"].get<double>() >= 0.0);
          if (q.range == Range::unit_interval) CHECK(l["upper"].get<double>() <= 1.0);
          trend_clipped += l["clipped"].get<bool>();
        }
      if (degree == 1 && t["fit"]["defined"].get<bool>())
        for (const json& p : t["fit"]["points"]) {
          CHECK(p["lower"].get<double>() >= 0.0);
          if (q.range == Range::unit_interval) CHECK(p["upper"].get<double>() <= 1.0);
          trend_clipped += p["clipped"].get<bool>();
        }
    }
  }
  CHECK(trend_clipped > 0);
}
