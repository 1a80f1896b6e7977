// Golden results: refactoring must not change a single bit. The smoke study's records and the
// final state of the benchmark packing under five engine set-ups were recorded by
// scripts/record-golden with the code of an earlier commit (tests/data/golden/README.md). On the
// build flags and CPU they were recorded with, every value must be the same bits; elsewhere
// within 1e-12 relative (of the largest value of the same quantity).
//
// A change that alters results on purpose re-records the golden data in the same commit and says
// why (it also bumps kPhysicsVersion, engine/core/physics_version.hpp).
#include "tests/cli_support.hpp"
#include "tests/golden_support.hpp"

#include <sqlite3.h>
#include <unistd.h>
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

namespace {

using sdem::test::golden::Fingerprint;
using Values = std::vector<double>;

std::string golden_path(const std::string& name) { return std::string(SDEM_TEST_DATA "/golden/") + name; }

bool recording() { return std::getenv("SDEM_RECORD_GOLDEN") != nullptr; }

// Writes the values with 17 significant digits (an exact round trip of every double).
void record(const std::string& name, const std::map<std::string, Values>& series) {
  nlohmann::json doc;
  doc["fingerprint"] = sdem::test::golden::fingerprint().to_json();
  for (const auto& [key, values] : series) {
    nlohmann::json list = nlohmann::json::array();
    for (double v : values) {
      char buf[40];
      std::snprintf(buf, sizeof buf, "%.17g", v);
      list.push_back(std::string(buf));
    }
    doc["series"][key] = list;
  }
  std::filesystem::create_directories(std::filesystem::path(golden_path(name)).parent_path());
  std::ofstream(golden_path(name)) << doc.dump(1) << "\n";
}

// Compares with the recorded values: bits when the fingerprint matches, 1e-12 relative otherwise.
void compare(const std::string& name, const std::map<std::string, Values>& series) {
  std::ifstream in(golden_path(name));
  REQUIRE(in.good());
  const nlohmann::json doc = nlohmann::json::parse(in);
  const Fingerprint here = sdem::test::golden::fingerprint();
  const bool exact = here.to_json() == doc.at("fingerprint");
  INFO("golden " << name << (exact ? ": same flags and CPU, bit for bit" : ": other flags or CPU, 1e-12 relative"));
  INFO("recorded on " << doc.at("fingerprint").dump() << ", running on " << here.to_json().dump());
  REQUIRE(doc.at("series").size() == series.size());
  for (const auto& [key, values] : series) {
    INFO("series " << key);
    REQUIRE(doc.at("series").contains(key));
    // Hashes of every bit say nothing about closeness: compared on the recording set-up only.
    if (!exact && key.size() > 5 && key.compare(key.size() - 5, 5, "-hash") == 0) continue;
    const auto& list = doc.at("series").at(key);
    REQUIRE(list.size() == values.size());
    double scale = 0.0;
    Values want(values.size());
    for (std::size_t i = 0; i < values.size(); ++i) {
      want[i] = std::strtod(list[i].get<std::string>().c_str(), nullptr);
      scale = std::max(scale, std::abs(want[i]));
    }
    std::size_t differ = 0, first = values.size();
    for (std::size_t i = 0; i < values.size(); ++i) {
      const bool same = exact ? (std::memcmp(&want[i], &values[i], sizeof(double)) == 0 ||
                                 (std::isnan(want[i]) && std::isnan(values[i])))
                              : std::abs(want[i] - values[i]) <= 1e-12 * scale;
      if (!same) {
        ++differ;
        if (first == values.size()) first = i;
      }
    }
    if (differ > 0) {
      char buf[120];
      std::snprintf(buf, sizeof buf, "first at %zu: recorded %.17g, now %.17g", first, want[first], values[first]);
      INFO(differ << " of " << values.size() << " values differ; " << buf);
      CHECK(differ == 0);
    }
  }
}

void check_or_record(const std::string& name, const std::map<std::string, Values>& series) {
  if (recording()) {
    record(name, series);
    WARN("recorded " << golden_path(name));
    return;
  }
  compare(name, series);
}

// Every record of a study database, ordered by its key: one series per quantity, and the x grid.
std::map<std::string, Values> read_records(const std::string& db) {
  sqlite3* h = nullptr;
  REQUIRE(sqlite3_open_v2(db.c_str(), &h, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  REQUIRE(sqlite3_prepare_v2(h,
                             "SELECT quantity, x, value FROM records ORDER BY quantity, case_index, replicate, "
                             "record_index",
                             -1, &st, nullptr) == SQLITE_OK);
  std::map<std::string, Values> out;
  while (sqlite3_step(st) == SQLITE_ROW) {
    const std::string q = reinterpret_cast<const char*>(sqlite3_column_text(st, 0));
    out[q].push_back(sqlite3_column_double(st, 2));
    if (q == "porosity") out["x"].push_back(sqlite3_column_double(st, 1));
  }
  sqlite3_finalize(st);
  REQUIRE(sqlite3_prepare_v2(h, "SELECT steps FROM realisations ORDER BY case_index, replicate", -1, &st, nullptr) ==
          SQLITE_OK);
  while (sqlite3_step(st) == SQLITE_ROW) out["steps"].push_back(static_cast<double>(sqlite3_column_int64(st, 0)));
  sqlite3_finalize(st);
  sqlite3_close(h);
  return out;
}

}  // namespace

TEST_CASE("golden: the smoke study's records are the recorded bits", "[golden]") {
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("sdem_golden_smoke_" + std::to_string(::getpid()))).string();
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string db = dir + "/smoke.db";
  const auto r = sdem::test::run_sdem("run " + std::string(SDEM_SOURCE_DIR "/studies/smoke.json --db ") + db +
                                      " --threads 2 --quiet");
  INFO(r.out);
  REQUIRE(r.code == 0);
  const auto series = read_records(db);
  REQUIRE(series.at("porosity").size() > 20);
  check_or_record("smoke.json", series);
  std::filesystem::remove_all(dir);
}

// bench.json: the pairs in key order (SimulationConfig::order_pairs_by_case = false), the bits
// recorded before the pair list was ordered by case: the force loop's skip of vectors out of
// reach and the rough law's skip of cases no lane is in change no bit. bench-case-order.json: the
// same set-ups as they run by default.
TEST_CASE("golden: the benchmark packing's final state under five engine set-ups", "[golden][slow]") {
  for (const bool by_case : {false, true}) {
    std::map<std::string, Values> series;
    for (sdem::test::golden::Setup s : sdem::test::golden::setups()) {
      s.order_pairs_by_case = by_case;
      const sdem::test::golden::FinalState f = sdem::test::golden::run(s);
      series[s.name + "/state-hash"] = f.hash;
      series[s.name + "/sample"] = f.sample;
    }
    check_or_record(by_case ? "bench-case-order.json" : "bench.json", series);
  }
}
