// The studies in studies/ as users run them: every one validates, and the long ones, reduced in
// size and rate only, run every case to its end with their shipped guard, strains and stresses.
#include "ensemble/store/sqlite.hpp"
#include "ensemble/store/store.hpp"
#include "tests/cli_support.hpp"

#include <unistd.h>
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <string>

using namespace sdem;
using nlohmann::json;

namespace {

std::filesystem::path studies() { return std::filesystem::path(SDEM_SOURCE_DIR) / "studies"; }

json load(const std::filesystem::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

std::string studies_temp(const std::string& name) {
  const auto p = std::filesystem::temp_directory_path() / ("sdem_shipped_" + std::to_string(::getpid()) + "_" + name);
  for (const char* s : {"", "-wal", "-shm"}) std::filesystem::remove(p.string() + s);
  return p.string();
}

// A reduced copy: fewer spheres, one realisation, quasi-static rates at I = 1e-2 instead of the
// shipped 1e-3 (ten times fewer steps). Guard, strains, stresses, materials and sweep as shipped.
std::string reduced(const std::string& name, int count, const std::string& db) {
  json doc = load(studies() / (name + ".json"));
  doc["particles"]["count"] = count;
  doc["realisations"] = 1;
  doc.erase("stopping");
  doc["database"] = db;
  for (json& stage : doc["stages"]) stage["max_inertial_number"] = 1e-2;
  const std::string path = studies_temp(name + ".json");
  std::ofstream(path) << doc.dump(2);
  return path;
}

}  // namespace

TEST_CASE("Every shipped study validates", "[study][studies]") {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(studies())) {
    if (e.path().extension() != ".json") continue;
    ++n;
    const test::CliResult r = test::run_sdem("validate " + e.path().string());
    INFO(r.out);
    CHECK(r.code == 0);
  }
  CHECK(n >= 8);
}

TEST_CASE("The paper's and the element-test studies, reduced, run every case to its end", "[ensemble][studies][slow]") {
  // paper-oedometer: 20 % at E = 70 GPa with max_overlap 0.4; paper-triaxial: 40 % at 5 MPa;
  // the periodic element tests with a stress-ended unloading leg; the modulus sweep.
  const auto [name, count] = GENERATE(table<std::string, int>({{"paper-oedometer", 400},
                                                               {"paper-triaxial", 400},
                                                               {"periodic-oedometer", 300},
                                                               {"periodic-triaxial", 300},
                                                               {"modulus-sweep", 300}}));
  INFO(name);
  const json shipped = load(studies() / (name + ".json"));
  const std::string path = studies_temp(name + ".db");
  const std::string study = reduced(name, count, path);
  const test::CliResult r = test::run_sdem("run " + study + " --quiet");
  INFO(r.out);
  REQUIRE(r.code == 0);
  auto db = open_results(path);
  sql::Statement cases(*db, "SELECT COUNT(*) FROM cases");
  REQUIRE(cases.step());
  const int n_cases = static_cast<int>(cases.column_int(0));
  sql::Statement done(*db, "SELECT COUNT(*) FROM realisations WHERE status = 'done'");
  REQUIRE(done.step());
  CHECK(done.column_int(0) == n_cases);  // every case's realisation completed
  // Each reached the end of its last leg: the shipped final strain, on the grid.
  const json& last = shipped["stages"].back();
  if (last.contains("final_strain")) {
    sql::Statement end(*db,
                       "SELECT MIN(x), MAX(x) FROM records WHERE quantity = 'axial_strain' AND "
                       "record_index = (SELECT MAX(record_index) FROM records r2 WHERE r2.case_index = "
                       "records.case_index AND r2.replicate = records.replicate)");
    REQUIRE(end.step());
    CHECK(end.column_double(0) == Approx(last["final_strain"].get<double>()).margin(1e-12));
    CHECK(end.column_double(1) == Approx(last["final_strain"].get<double>()).margin(1e-12));
  }
  // And stayed below its guard (the shipped one, or the default).
  const double guard = shipped.contains("simulation") ? shipped["simulation"].value("max_overlap", 0.25) : 0.25;
  sql::Statement peak(*db, "SELECT MAX(value) FROM scalars WHERE name = 'peak_overlap'");
  REQUIRE(peak.step());
  INFO("peak overlap " << peak.column_double(0));
  CHECK(peak.column_double(0) < guard);
  CHECK(peak.column_double(0) > 0.0);
}
