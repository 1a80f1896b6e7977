// sdem export (issue 36, item 4; docs/ANALYSIS.md): one row per realisation, checked against the
// database by independent code: Python's own csv and sqlite3 modules read the export and the
// tables, and every parameter, scalar and record at a grid point must be the stored double.
#include "tests/cli_support.hpp"

#include <nlohmann/json.hpp>

#include <catch2/catch.hpp>

#include <fstream>
#include <string>

using namespace sdem;
using nlohmann::json;

namespace {

// The checker: the export's rows against the database, value for value (exact: 17 digits).
const char* kCheck = R"PY(
import csv, json, sqlite3, sys
db, path, at, draws = sys.argv[1], sys.argv[2], float(sys.argv[3]), int(sys.argv[4])
con = sqlite3.connect(db)
rows = list(csv.DictReader(open(path)))
assert len(rows) == con.execute("SELECT COUNT(*) FROM realisations").fetchone()[0], "row count"
params = {c: json.loads(p) for c, p in con.execute("SELECT case_index, parameters FROM cases")}
checked = 0
for row in rows:
    c, r = int(row["case"]), int(row["replicate"])
    for p, v in params[c].items():
        assert float(row[p]) == v, (p, row[p], v)
    status, seed = con.execute("SELECT status, seed FROM realisations WHERE case_index=? AND replicate=?", (c, r)).fetchone()
    assert row["status"] == status and int(row["seed"]) == seed
    if draws:
        assert int(row["packing"]) == r // draws and int(row["roughness_draw"]) == r % draws
    for name, value in con.execute("SELECT name, value FROM scalars WHERE case_index=? AND replicate=?", (c, r)):
        assert float(row[name]) == value, (name, row[name], value); checked += 1
    stage = con.execute("SELECT MIN(stage) FROM records WHERE case_index=? AND replicate=? AND abs(x-?)<1e-12",
                        (c, r, at)).fetchone()[0]
    for q, value in con.execute("SELECT quantity, value FROM records WHERE case_index=? AND replicate=? AND stage=? "
                                "AND abs(x-?)<1e-12", (c, r, stage, at)):
        assert float(row[q + "@" + sys.argv[3]]) == value, (q, value); checked += 1
print(checked)
)PY";

}  // namespace

TEST_CASE("sdem export: one row per realisation, every value the database's bits", "[ensemble][export][cli][slow]") {
  const std::string dir = test::scratch_dir("export", "quick");
  std::ifstream in(SDEM_TEST_DATA "/studies/quick.json");
  json doc = json::parse(in);
  doc.erase("realisations");
  doc["replication"] = {{"packings", 2}, {"roughness_draws", 2}};
  doc["roughness"]["cv"] = 0.3;
  doc["sweep"] = {{"/roughness/relative", {0.005, 0.01}}, {"/material/friction", {0.3, 0.5}}};
  const std::string study = dir + "/study.json", db = dir + "/r.db", csv = dir + "/rows.csv";
  std::ofstream(study) << doc.dump(2);
  std::ofstream(dir + "/check.py") << kCheck;
  REQUIRE(test::run_sdem("run " + study + " --db " + db + " --quiet").code == 0);
  REQUIRE(test::run_shell(SDEM_BINARY " export --db " + db + " --at 0.004 > " + csv).code == 0);
  const test::CliResult check = test::run_shell("/usr/bin/python3 " + dir + "/check.py " + db + " " + csv + " 0.004 2");
  INFO(check.out);
  REQUIRE(check.code == 0);
  CHECK(std::stoi(check.out) > 16 * 20);  // 16 realisations x (scalars + recorded quantities)

  // JSON: the same rows as objects; a grid point of a stage named.
  const test::CliResult j = test::run_shell(SDEM_BINARY " export --db " + db + " --at 1:0.004 --format json");
  REQUIRE(j.code == 0);
  const json rows = json::parse(j.out);
  REQUIRE(rows.size() == 16);
  CHECK(rows[0].contains("axial_stress@1:0.004"));
  CHECK(rows[5]["packing"] == rows[5]["replicate"].get<int>() / 2);
  CHECK(rows[0]["/material/friction"].is_number());

  test::expect_bad_input("export --db " + db + " --at 0.003", "no realisation has a record at 0.003");
  test::expect_bad_input("export --db " + db + " --at x:1", "STAGE:X");
  test::expect_bad_input("export --db " + db + " --format xml", "--format");
}
