// The quantity descriptors (ensemble/quantities): docs/DATABASE.md holds exactly their tables
// (SDEM_WRITE_DOCS=1 build/sdem_tests "[docs]" writes them in after a change of a descriptor),
// every descriptor reads what its meaning says from a record built by hand, and the CSV of
// `sdem run --case` has one column per recorded quantity with the values the database stores for
// the same realisation.
#include "ensemble/quantities/quantities.hpp"
#include "tests/cli_support.hpp"

#include <sqlite3.h>
#include <unistd.h>
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

using namespace sdem;

namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> out(1);
  for (char c : line)
    if (c == sep)
      out.emplace_back();
    else
      out.back() += c;
  return out;
}

}  // namespace

TEST_CASE("docs/DATABASE.md lists every quantity and scalar with its unit, range and meaning", "[docs][quantities]") {
  const std::string doc = read_text(SDEM_SOURCE_DIR "/docs/DATABASE.md");
  const std::string begin = "<!-- quantities: begin (generated from ensemble/quantities; a test checks it) -->\n";
  const std::string end = "<!-- quantities: end -->";
  const auto a = doc.find(begin), b = doc.find(end);
  REQUIRE(a != std::string::npos);
  REQUIRE(b != std::string::npos);
  const std::string tables = doc.substr(a + begin.size(), b - a - begin.size());
  if (std::getenv("SDEM_WRITE_DOCS")) {  // SDEM_WRITE_DOCS=1 build/sdem_tests "[docs]": paste them in
    std::ofstream(SDEM_SOURCE_DIR "/docs/DATABASE.md")
        << doc.substr(0, a + begin.size()) + quantity_tables_markdown() + doc.substr(b);
    return;
  }
  INFO("Paste between the markers of docs/DATABASE.md:\n" << quantity_tables_markdown());
  CHECK(tables == quantity_tables_markdown());
  // And, to fail with a name: every quantity has its row.
  for (const RecordQuantity& q : record_quantities())
    CHECK(tables.find("| `" + q.name + "` | " + q.unit + " |") != std::string::npos);
  for (const ScalarQuantity& s : scalar_quantities())
    CHECK(tables.find("| `" + s.name + "` | " + s.unit + " |") != std::string::npos);
}

TEST_CASE("Every recorded quantity reads its own field of a record", "[quantities]") {
  // A record whose every field holds a distinct value, and the stress a matrix with distinct entries.
  LabRecord r;
  r.axial_strain = 0.01;
  r.volumetric_strain = 0.02;
  r.porosity = 0.37;
  r.stress_contacts << 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0;
  r.stress_walls = Mat3::Zero();
  r.stress_walls.diagonal() << 11.0, 12.0, 13.0;
  r.coordination = {100, 3, 4.1, 4.2, 90, 4.3};
  r.cases.share = {0.5, 0.3, 0.2};
  r.cases.mean_normal_force = {21.0, 22.0, 23.0};
  r.unbalanced = 1e-3;
  r.kinetic_energy = 2e-3;
  r.elastic_energy = 5e-2;
  r.inertial_number = 3e-4;
  r.largest_overlap = 0.04;
  r.bulk_modulus = 31.0;
  r.shear_modulus = 32.0;
  r.constrained_modulus = 33.0;
  // What each name means (docs/DATABASE.md), written out by hand from the stress's entries.
  const std::map<std::string, double> expected = {
      {"axial_strain", 0.01},
      {"volumetric_strain", 0.02},
      {"porosity", 0.37},
      {"mean_stress", (1.0 + 5.0 + 9.0) / 3.0},
      {"deviatoric_stress", 9.0 - 3.0},
      {"axial_stress", 9.0},
      {"lateral_stress", 3.0},
      {"stress_xx", 1.0},
      {"stress_yy", 5.0},
      {"stress_zz", 9.0},
      {"stress_xy", 3.0},
      {"stress_xz", 5.0},
      {"stress_yz", 7.0},
      {"wall_stress_xx", 11.0},
      {"wall_stress_yy", 12.0},
      {"wall_stress_zz", 13.0},
      {"coordination", 4.1},
      {"mechanical_coordination", 4.2},
      {"active_coordination", 4.3},
      {"case_I_share", 0.5},
      {"case_II_share", 0.3},
      {"case_III_share", 0.2},
      {"case_I_force", 21.0},
      {"case_II_force", 22.0},
      {"case_III_force", 23.0},
      {"unbalanced", 1e-3},
      {"kinetic_energy", 2e-3},
      {"elastic_energy", 5e-2},
      {"inertial_number", 3e-4},
      {"max_overlap", 0.04},
      {"bulk_modulus", 31.0},
      {"shear_modulus", 32.0},
      {"constrained_modulus", 33.0},
  };
  REQUIRE(record_quantities().size() == expected.size());
  std::set<std::string> seen;
  for (const RecordQuantity& q : record_quantities()) {
    INFO(q.name);
    REQUIRE(expected.count(q.name) == 1);
    CHECK(q.read(r) == Approx(expected.at(q.name)).epsilon(1e-15));
    CHECK_FALSE(q.unit.empty());
    CHECK_FALSE(q.meaning.empty());
    CHECK_FALSE(q.family.empty());
    seen.insert(q.name);
  }
  CHECK(seen.size() == expected.size());  // no name twice
  std::set<std::string> scalars;
  for (const ScalarQuantity& s : scalar_quantities()) {
    CHECK_FALSE(find_record_quantity(s.name));  // one namespace for both kinds
    scalars.insert(s.name);
  }
  CHECK(scalars.size() == scalar_quantities().size());
}

TEST_CASE("Scalars at the start and the end of a test read the first and the last record", "[quantities]") {
  LabOutcome o;
  for (double phi : {0.40, 0.38, 0.36}) {
    LabRecord r;
    r.porosity = phi;
    r.stress_contacts = Mat3::Identity() * (1e6 * (0.41 - phi));
    o.records.push_back(r);
  }
  o.stages.resize(1);
  o.stages[0].peak_inertial_number = 7e-4;
  o.peak_overlap = 0.05;
  std::map<std::string, double> got;
  for (const auto& [name, value] : realisation_scalars(o)) got[name] = value;
  CHECK(got.at("porosity_initial") == 0.40);
  CHECK(got.at("final_porosity") == 0.36);
  CHECK(got.at("final_mean_stress") == Approx(1e6 * 0.05));
  CHECK(got.at("peak_deviatoric_stress") == 0.0);  // isotropic stress throughout
  CHECK(got.at("max_inertial_number_isotropic") == 7e-4);
  CHECK(got.at("peak_overlap") == 0.05);
  CHECK(got.count("bulk_modulus_exponent") == 0);  // no stiffness stage
  CHECK(realisation_scalars(LabOutcome{}).empty());
}

TEST_CASE("sdem run --case --csv writes every recorded quantity, equal to what the database stores",
          "[quantities][cli]") {
  const auto dir = std::filesystem::temp_directory_path() / ("sdem_quantities_csv_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string study = SDEM_TEST_DATA "/studies/tiny.json", csv = (dir / "r.csv").string(),
                    db = (dir / "tiny.db").string();
  const test::CliResult single = test::run_sdem("run " + study + " --case 1 --replicate 0 --csv " + csv);
  INFO(single.out);
  REQUIRE(single.code == 0);
  REQUIRE(test::run_sdem("run " + study + " --db " + db + " --quiet").code == 0);

  std::ifstream in(csv);
  std::string line;
  REQUIRE(std::getline(in, line));
  const std::vector<std::string> header = split(line, ',');
  std::vector<std::string> expected_header = {"stage", "stage_index", "x"};
  for (const RecordQuantity& q : record_quantities()) expected_header.push_back(q.name);
  expected_header.push_back("step");
  expected_header.push_back("time");
  CHECK(header == expected_header);
  std::vector<std::vector<std::string>> rows;
  while (std::getline(in, line)) rows.push_back(split(line, ','));

  // The same realisation from the database: record_index -> quantity -> value.
  sqlite3* h = nullptr;
  REQUIRE(sqlite3_open_v2(db.c_str(), &h, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK);
  sqlite3_stmt* q = nullptr;
  REQUIRE(sqlite3_prepare_v2(h,
                             "SELECT record_index, quantity, value FROM records WHERE case_index = 1 AND replicate = 0",
                             -1, &q, nullptr) == SQLITE_OK);
  std::map<int, std::map<std::string, double>> stored;
  while (sqlite3_step(q) == SQLITE_ROW)
    stored[sqlite3_column_int(q, 0)][reinterpret_cast<const char*>(sqlite3_column_text(q, 1))] =
        sqlite3_column_double(q, 2);
  sqlite3_finalize(q);
  sqlite3_close(h);

  REQUIRE(rows.size() == stored.size());
  REQUIRE_FALSE(rows.empty());
  int compared = 0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    REQUIRE(rows[i].size() == header.size());
    for (std::size_t c = 3; c + 2 < header.size(); ++c) {
      INFO("record " << i << " " << header[c]);
      const auto it = stored.at(static_cast<int>(i)).find(header[c]);
      if (rows[i][c].empty()) {  // not measured by this stage: not stored either
        CHECK(it == stored.at(static_cast<int>(i)).end());
        continue;
      }
      REQUIRE(it != stored.at(static_cast<int>(i)).end());
      CHECK(std::stod(rows[i][c]) == Approx(it->second).epsilon(1e-9).margin(1e-300));
      ++compared;
    }
  }
  CHECK(compared >= static_cast<int>(rows.size()) * 29);
}
