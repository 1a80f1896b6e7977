// Studies that grow (issue 35, item 1; docs/STUDY.md, "Growing a study"): raising the number of
// realisations of a study that has results runs only the new replicates, and the database then
// holds, row for row, what a fresh run of the larger study writes; lowering it, or changing
// anything but a count and the notes, is refused; a checkpoint outlives the growth of its study;
// shards keep their realisations as the study grows.
#include "ensemble/realisation/checkpoint.hpp"
#include "ensemble/realisation/realisation.hpp"
#include "ensemble/store/inspect.hpp"
#include "ensemble/study/growth.hpp"
#include "ensemble/study/reader.hpp"

#include "tests/cli_support.hpp"
#include "tests/db_support.hpp"

#include <nlohmann/json.hpp>

#include <catch2/catch.hpp>

#include <unistd.h>
#include <algorithm>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

using namespace sdem;
using nlohmann::json;

namespace {

namespace fs = std::filesystem;

std::string growth_dir(const std::string& test) { return test::scratch_dir("growth", test); }

json quick_study() {
  std::ifstream in(SDEM_TEST_DATA "/studies/quick.json");
  return json::parse(in);
}

// Writes the quick study with `realisations` (and any other edit) to dir/name; its path.
std::string write_study(const std::string& dir, const std::string& name, json doc) {
  const std::string path = dir + "/" + name;
  std::ofstream(path) << doc.dump(2);
  return path;
}

json with_realisations(int n) {
  json doc = quick_study();
  doc["realisations"] = n;
  return doc;
}

std::string stored_spec(const std::string& db) {
  auto h = open_results(db);
  sql::Statement q(*h, "SELECT spec FROM study WHERE id = 1");
  REQUIRE(q.step());
  return q.column_text(0);
}

struct ChangeRow {
  std::string run_uid, change, previous;
};
std::vector<ChangeRow> study_changes(const std::string& db) {
  auto h = open_results(db);
  std::vector<ChangeRow> out;
  if (!sql::has_table(*h, "study_changes")) return out;
  sql::Statement q(*h, "SELECT run_uid, change, previous_spec FROM study_changes ORDER BY change_id");
  while (q.step()) out.push_back({q.column_text(0), q.column_text(1), q.column_text(2)});
  return out;
}

std::vector<std::string> run_uids(const std::string& db) {
  auto h = open_results(db);
  std::vector<std::string> out;
  sql::Statement q(*h, "SELECT uid FROM runs ORDER BY run_id");
  while (q.step()) out.push_back(q.column_text(0));
  return out;
}

std::string normalised(const std::string& path) { return to_json(read_study_file(path)).dump(); }

}  // namespace

TEST_CASE("A study raised from 2 to 4 realisations runs only the new ones and equals a fresh run", "[growth]") {
  const std::string dir = growth_dir("realisations");
  const std::string s2 = write_study(dir, "s2.json", with_realisations(2));
  const std::string s4 = write_study(dir, "s4.json", with_realisations(4));
  const std::string db = dir + "/grown.db", fresh = dir + "/fresh.db";
  REQUIRE(test::run_sdem("run " + s2 + " --db " + db + " --threads 2").code == 0);
  const test::CliResult grown = test::run_sdem("run " + s4 + " --db " + db + " --threads 2");
  INFO(grown.out);
  REQUIRE(grown.code == 0);
  // 2 cases x 2 new replicates: the progress line and the summary line say so.
  CHECK_THAT(grown.out, Catch::Contains("the study grew (realisations 2 -> 4)"));
  CHECK_THAT(grown.out, Catch::Contains("2 case(s) x 4 realisation(s), 4 to run"));
  CHECK_THAT(grown.out, Catch::Contains("4 done, 0 failed, 4 already there"));
  REQUIRE(test::run_sdem("run " + s4 + " --db " + fresh + " --threads 1 --quiet").code == 0);
  CHECK(test::table_rows(db) == test::table_rows(fresh));
  CHECK(test::table_rows(db).size() > 8);
  // The stored study is the larger one; the change and the text it replaced are recorded, with the
  // run that made it.
  CHECK(stored_spec(db) == normalised(s4));
  CHECK(stored_spec(db) == stored_spec(fresh));
  std::vector<ChangeRow> changes = study_changes(db);
  REQUIRE(changes.size() == 1);
  CHECK(changes[0].change == "realisations 2 -> 4");
  CHECK(changes[0].previous == normalised(s2));
  const std::vector<std::string> uids = run_uids(db);
  REQUIRE(uids.size() == 2);
  CHECK(changes[0].run_uid == uids[1]);
  // Run again: nothing to do, nothing changes.
  CHECK_THAT(test::run_sdem("run " + s4 + " --db " + db).out, Catch::Contains("0 done, 0 failed, 8 already there"));
  CHECK(study_changes(db).size() == 1);

  SECTION("lowering the count is refused, naming both numbers, and changes nothing") {
    const std::vector<std::string> before = test::table_rows(db);
    test::expect_bad_input("run " + s2 + " --db " + db,
                           "/realisations: the database holds this study with 4 and the file asks 2");
    CHECK(test::table_rows(db) == before);
    CHECK(run_uids(db).size() == 3);  // the run of the line above that found nothing to do
    CHECK(stored_spec(db) == normalised(s4));
  }
  SECTION("editing the notes keeps the study: nothing runs, the new notes are stored") {
    json doc = with_realisations(4);
    doc["notes"] = "the same study, described again";
    const std::string edited = write_study(dir, "notes.json", doc);
    const test::CliResult r = test::run_sdem("run " + edited + " --db " + db);
    CHECK(r.code == 0);
    CHECK_THAT(r.out, Catch::Contains("the study grew (notes edited)"));
    CHECK_THAT(r.out, Catch::Contains("0 done, 0 failed, 8 already there"));
    CHECK(stored_spec(db) == normalised(edited));
    changes = study_changes(db);
    REQUIRE(changes.size() == 2);
    CHECK(changes[1].change == "notes edited");
    CHECK(changes[1].previous == normalised(s4));
  }
  SECTION("any other change is a different study, named by its pointer") {
    json doc = with_realisations(4);
    doc["material"]["friction"] = 0.4;
    const std::string other = write_study(dir, "other.json", doc);
    test::expect_bad_input("run " + other + " --db " + db, "differs at /material/friction (stored 0.3, the file 0.4)");
    json more = with_realisations(6);
    more["seed"] = 8;  // a raised count does not excuse another change
    test::expect_bad_input("run " + write_study(dir, "more.json", more) + " --db " + db, "differs at /seed");
    CHECK(stored_spec(db) == normalised(s4));
  }
}

TEST_CASE("Growth moves no realisation to another shard: grown shards merge into a fresh run's tables",
          "[growth][shard][slow]") {
  const std::string dir = growth_dir("shards");
  const std::string s2 = write_study(dir, "s2.json", with_realisations(2));
  const std::string s4 = write_study(dir, "s4.json", with_realisations(4));
  const std::string fresh = dir + "/fresh.db", merged = dir + "/merged.db";
  std::vector<std::string> shards;
  std::vector<std::vector<std::string>> before(3);
  for (int k = 0; k < 3; ++k) {
    shards.push_back(dir + "/shard" + std::to_string(k) + ".db");
    REQUIRE(test::run_sdem("run " + s2 + " --db " + shards[k] + " --shard " + std::to_string(k) + "/3 --quiet").code ==
            0);
    before[k] = test::table_rows(shards[k]);
  }
  auto grow = [&](int k) {
    REQUIRE(test::run_sdem("run " + s4 + " --db " + shards[k] + " --shard " + std::to_string(k) + "/3 --quiet").code ==
            0);
    // The rows the shard held before it grew are all still its own (none moved, none re-run).
    const std::vector<std::string> after = test::table_rows(shards[k]);
    for (const std::string& row : before[k]) CHECK(std::find(after.begin(), after.end(), row) != after.end());
    CHECK(after.size() > before[k].size());
  };
  // Shards at two stages of the growth merge into the grown study, which then lacks the new
  // replicates of the shards that have not grown yet.
  grow(0);
  const std::string partial = dir + "/partial.db";
  const test::CliResult m = test::run_sdem("merge " + partial + " " + shards[0] + " " + shards[1] + " " + shards[2]);
  INFO(m.out);
  REQUIRE(m.code == 0);
  CHECK(stored_spec(partial) == normalised(s4));
  const test::CliResult summary = test::run_shell(SDEM_BINARY " summary --format json --db " + partial);
  REQUIRE(summary.code == 0);
  for (const json& c : json::parse(summary.out)) {
    const int ci = c.at("case").get<int>();
    std::vector<int> absent;  // replicates 2 and 3 of shards 1 and 2
    for (int r = 2; r < 4; ++r)
      if ((ci + r) % 3 != 0) absent.push_back(r);
    INFO("case " << ci);
    CHECK(c.at("absent").get<std::vector<int>>() == absent);
  }
  grow(1);
  grow(2);
  REQUIRE(test::run_sdem("merge " + merged + " " + shards[0] + " " + shards[1] + " " + shards[2]).code == 0);
  REQUIRE(test::run_sdem("run " + s4 + " --db " + fresh + " --quiet").code == 0);
  CHECK(test::table_rows(merged) == test::table_rows(fresh));
  // Each shard's growth is in the merged database's record, once.
  const std::vector<ChangeRow> changes = study_changes(merged);
  REQUIRE(changes.size() == 3);
  for (const ChangeRow& c : changes) CHECK(c.change == "realisations 2 -> 4");
  // The owner of a realisation: (case + replicate) mod N, whatever the counts.
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 10; ++r) CHECK(shard_of(c, r, 3) == (c + r) % 3);
  // A shard database given to another shard (or one an earlier sdem assigned otherwise) is refused
  // before anything is written.
  const std::vector<std::string> held = test::table_rows(shards[0]);
  test::expect_bad_input("run " + s4 + " --db " + shards[0] + " --shard 1/3", "which belongs to shard 0 of 3, not 1");
  CHECK(test::table_rows(shards[0]) == held);
}

TEST_CASE("Study comparison: counts may rise and notes change, nothing else", "[growth][study]") {
  const json a = to_json(read_study_text(with_realisations(2).dump(), "a"));
  json b = to_json(read_study_text(with_realisations(5).dump(), "b"));
  CHECK(compare_studies(a, a).kind == StudyComparison::Kind::same);
  StudyComparison c = compare_studies(a, b);
  CHECK(c.kind == StudyComparison::Kind::grown);
  CHECK(c.change == "realisations 2 -> 5");
  c = compare_studies(b, a);
  CHECK(c.kind == StudyComparison::Kind::different);
  CHECK_THAT(c.refusal, Catch::Contains("with 5 and the file asks 2"));
  // The stopping rule's maximum grows like the count.
  json with_rule = with_realisations(2);
  with_rule["stopping"] = {{"quantity", "porosity_initial"}, {"half_width", 0.01}, {"max_realisations", 10}};
  const json r10 = to_json(read_study_text(with_rule.dump(), "r10"));
  with_rule["stopping"]["max_realisations"] = 30;
  with_rule["notes"] = "more";
  const json r30 = to_json(read_study_text(with_rule.dump(), "r30"));
  c = compare_studies(r10, r30);
  CHECK(c.kind == StudyComparison::Kind::grown);
  CHECK(c.change == "stopping/max_realisations 10 -> 30; notes edited");
  CHECK(compare_studies(r30, r10).kind == StudyComparison::Kind::different);
  // A change of a stage, deep in an array, is named by its pointer.
  json d = with_realisations(2);
  d["stages"][1]["final_strain"] = 0.006;
  c = compare_studies(a, to_json(read_study_text(d.dump(), "d")));
  CHECK(c.kind == StudyComparison::Kind::different);
  CHECK_THAT(c.refusal, Catch::Contains("/stages/1/final_strain (stored 0.004, the file 0.006)"));
  // first_difference against hand-made documents.
  CHECK(first_difference(json::parse(R"({"a": [1, 2], "b": 1})"), json::parse(R"({"a": [1, 2, 3], "b": 1})")) ==
        "/a/2");
  CHECK(first_difference(json::parse(R"({"a/b": 1})"), json::parse(R"({"a/b": 2})")) == "/a~1b");
  CHECK(first_difference(json::parse(R"({"x": 1})"), json::parse(R"({"x": 1})")).empty());
  // A case's identity ignores what growth changes, and sees what a case is.
  json e = with_realisations(7);
  e["notes"] = "other words";
  CHECK(case_identity(a) == case_identity(to_json(read_study_text(e.dump(), "e"))));
  CHECK(case_identity(a) != case_identity(to_json(read_study_text(d.dump(), "d"))));
}

TEST_CASE("A checkpoint outlives the growth of its study, not a change of its case", "[growth][checkpoint]") {
  const std::string dir = growth_dir("checkpoint");
  std::vector<StudyCase> small, grown, changed;
  read_study_text(with_realisations(2).dump(), "s2", &small);
  json doc = with_realisations(4);
  doc["notes"] = "grown";
  read_study_text(doc.dump(), "s4", &grown);
  doc["material"]["friction"] = 0.4;
  read_study_text(doc.dump(), "changed", &changed);
  std::atomic<bool> flag{true};  // interrupted from the start: saves at the first safe point and stops
  CheckpointSettings s;
  s.directory = dir;
  s.interrupt = &flag;
  auto interrupt = [&](const StudySpec& spec) {
    flag = true;
    CHECK_THROWS_AS(run_realisation(spec, 7, 1, 0, {}, &s), Interrupted);
    REQUIRE(fs::exists(checkpoint_path(s, CheckpointKey{1, 0, 7})));
  };
  interrupt(small[1].spec);
  flag = false;
  CHECK(run_realisation(grown[1].spec, 7, 1, 0, {}, &s).resumed_stage == 0);  // resumed in the isotropic stage
  interrupt(small[1].spec);
  flag = false;
  CHECK(run_realisation(changed[1].spec, 7, 1, 0, {}, &s).resumed_stage == -1);  // started again
}

namespace {

// The result rows of a database with each case named by its parameters instead of its index, sorted:
// two databases whose cases sit at different indices compare case by case.
std::vector<std::string> rows_by_parameters(const std::string& db) {
  std::map<std::string, std::string> name;
  {
    auto h = open_results(db);
    sql::Statement q(*h, "SELECT case_index, parameters FROM cases");
    while (q.step()) name[q.column_text(0)] = q.column_text(1);
  }
  std::vector<std::string> out;
  for (const std::string& row : test::table_rows(db)) {
    const std::size_t bar = row.find('|');
    out.push_back(name.at(row.substr(0, bar)) + row.substr(bar));
  }
  std::sort(out.begin(), out.end());
  return out;
}

json with_sweep(const json& values, int realisations = 2) {
  json doc = with_realisations(realisations);
  doc["sweep"] = {{"/roughness/relative", values}};
  return doc;
}

std::map<int, std::string> case_table(const std::string& db) {
  std::map<int, std::string> out;
  auto h = open_results(db);
  sql::Statement q(*h, "SELECT case_index, parameters FROM cases");
  while (q.step()) out[static_cast<int>(q.column_int(0))] = q.column_text(1);
  return out;
}

}  // namespace

TEST_CASE("A value added to a sweep runs only its case, and every case equals a fresh run's", "[growth][slow]") {
  const std::string dir = growth_dir("cases");
  const std::string two = write_study(dir, "two.json", with_sweep({0.0, 0.01}));
  const std::string db = dir + "/grown.db";
  REQUIRE(test::run_sdem("run " + two + " --db " + db + " --quiet").code == 0);
  for (const json& three : {json{0.0, 0.01, 0.005}, json{0.0, 0.005, 0.01}}) {
    INFO("sweep " << three.dump());
    const std::string grown_db = dir + "/grown" + std::to_string(three[1].get<double>() > 0.0) + ".db";
    fs::copy_file(db, grown_db, fs::copy_options::overwrite_existing);
    const std::string file = write_study(dir, "three.json", with_sweep(three));
    const test::CliResult r = test::run_sdem("run " + file + " --db " + grown_db);
    INFO(r.out);
    REQUIRE(r.code == 0);
    CHECK_THAT(r.out, Catch::Contains("the study grew (sweep /roughness/relative 2 -> 3 values)"));
    CHECK_THAT(r.out, Catch::Contains("3 case(s) x 2 realisation(s), 2 to run"));
    CHECK_THAT(r.out, Catch::Contains("2 done, 0 failed, 4 already there"));
    // The old cases keep their indices; the new one takes the next, wherever it sits in the sweep.
    const std::map<int, std::string> cases = case_table(grown_db);
    CHECK(cases == std::map<int, std::string>{{0, R"({"/roughness/relative":0.0})"},
                                              {1, R"({"/roughness/relative":0.01})"},
                                              {2, R"({"/roughness/relative":0.005})"}});
    const std::string fresh = dir + "/fresh.db";
    REQUIRE(test::run_sdem("run " + file + " --db " + fresh + " --new --quiet").code == 0);
    CHECK(rows_by_parameters(grown_db) == rows_by_parameters(fresh));
    CHECK(stored_spec(grown_db) == normalised(file));
    // Then more realisations of every case: the indices stay.
    const std::string more = write_study(dir, "more.json", with_sweep(three, 3));
    REQUIRE(test::run_sdem("run " + more + " --db " + grown_db + " --quiet").code == 0);
    REQUIRE(test::run_sdem("run " + more + " --db " + fresh + " --new --quiet").code == 0);
    CHECK(case_table(grown_db) == cases);
    CHECK(rows_by_parameters(grown_db) == rows_by_parameters(fresh));
    // summary and bands read the grown database by its own indices.
    const test::CliResult summary = test::run_sdem("summary --db " + grown_db);
    CHECK(summary.code == 0);
    CHECK_THAT(summary.out, Catch::Contains(R"(case 2 {"/roughness/relative":0.005})"));
  }
  // With a second swept parameter (the slower: the sweep's keys go in their sorted order), a value
  // inserted in the middle of the faster list adds two cases, which a fresh run puts between the
  // old ones.
  json doc = with_sweep({0.0, 0.01});
  doc["sweep"]["/material/friction"] = {0.3, 0.5};
  const std::string product = dir + "/product.db";
  REQUIRE(test::run_sdem("run " + write_study(dir, "p1.json", doc) + " --db " + product + " --quiet").code == 0);
  doc["sweep"]["/roughness/relative"] = {0.0, 0.005, 0.01};
  const std::string p2 = write_study(dir, "p2.json", doc);
  const test::CliResult r = test::run_sdem("run " + p2 + " --db " + product);
  CHECK_THAT(r.out, Catch::Contains("6 case(s) x 2 realisation(s), 4 to run"));
  const std::string fresh = dir + "/fresh_product.db";
  REQUIRE(test::run_sdem("run " + p2 + " --db " + fresh + " --quiet").code == 0);
  CHECK(rows_by_parameters(product) == rows_by_parameters(fresh));
  CHECK(case_table(product).at(0) == case_table(fresh).at(0));
  CHECK(case_table(product).at(1) == case_table(fresh).at(2));  // (0.3, 0.01): index 1 for life
  CHECK(case_table(product).at(4) == case_table(fresh).at(1));  // (0.3, 0.005): the next free index
}

TEST_CASE("Removing a case, sweeping a new key or growing an unpaired study's cases is refused", "[growth]") {
  const std::string dir = growth_dir("refusals");
  const std::string db = dir + "/study.db";
  REQUIRE(test::run_sdem("run " + write_study(dir, "two.json", with_sweep({0.0, 0.01})) + " --db " + db + " --quiet")
              .code == 0);
  const std::vector<std::string> before = test::table_rows(db);
  test::expect_bad_input("run " + write_study(dir, "one.json", with_sweep({0.0, 0.005})) + " --db " + db,
                         "/sweep/~1roughness~1relative: the value 0.01 is gone");
  json doc = with_sweep({0.0, 0.01});
  doc["sweep"]["/material/friction"] = {0.3, 0.5};
  test::expect_bad_input("run " + write_study(dir, "key.json", doc) + " --db " + db,
                         "differs at /sweep/~1material~1friction");
  json unpaired = with_sweep({0.0, 0.01});
  unpaired["paired"] = false;
  const std::string db2 = dir + "/unpaired.db";
  REQUIRE(test::run_sdem("run " + write_study(dir, "u2.json", unpaired) + " --db " + db2 + " --quiet").code == 0);
  unpaired["sweep"]["/roughness/relative"] = {0.0, 0.01, 0.005};
  test::expect_bad_input("run " + write_study(dir, "u3.json", unpaired) + " --db " + db2,
                         "paired is false, so each case draws from streams keyed by its index");
  unpaired["realisations"] = 3;  // more replicates of an unpaired study are fine
  unpaired["sweep"]["/roughness/relative"] = {0.0, 0.01};
  CHECK(test::run_sdem("run " + write_study(dir, "u4.json", unpaired) + " --db " + db2 + " --quiet").code == 0);
  CHECK(test::table_rows(db) == before);
}

TEST_CASE("Shards grown by a case merge into a fresh run's cases", "[growth][shard][slow]") {
  const std::string dir = growth_dir("case_shards");
  const std::string two = write_study(dir, "two.json", with_sweep({0.0, 0.01}));
  const std::string three = write_study(dir, "three.json", with_sweep({0.0, 0.005, 0.01}));
  std::vector<std::string> shards;
  for (int k = 0; k < 2; ++k) {
    shards.push_back(dir + "/s" + std::to_string(k) + ".db");
    const std::string shard = " --shard " + std::to_string(k) + "/2 --quiet";
    REQUIRE(test::run_sdem("run " + two + " --db " + shards[k] + shard).code == 0);
    REQUIRE(test::run_sdem("run " + three + " --db " + shards[k] + shard).code == 0);
  }
  const std::string merged = dir + "/merged.db", fresh = dir + "/fresh.db";
  REQUIRE(test::run_sdem("merge " + merged + " " + shards[0] + " " + shards[1]).code == 0);
  REQUIRE(test::run_sdem("run " + three + " --db " + fresh + " --quiet").code == 0);
  CHECK(rows_by_parameters(merged) == rows_by_parameters(fresh));
  CHECK(case_table(merged) == case_table(shards[0]));
}
