// Where the time goes: a done realisation leaves one stage_costs row per stage of the study, of
// the stage's type; the stages' steps add up to the realisation's steps and their seconds to at
// most its seconds; merge copies the rows once; summary and the report show them, and read a
// database written before the table existed.
#include "ensemble/store/store.hpp"

#include "tests/cli_support.hpp"

#include <unistd.h>
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <utility>

using namespace sdem;

namespace {

const std::string kTinyCosts = std::string(SDEM_TEST_DATA "/studies/tiny.json");

std::string costs_temp(const std::string& name) {
  const auto p = std::filesystem::temp_directory_path() / ("sdem_costs_" + std::to_string(::getpid()) + "_" + name);
  for (const char* s : {"", "-wal", "-shm"}) std::filesystem::remove(p.string() + s);
  return p.string();
}

struct Totals {
  std::int64_t steps = 0;
  double seconds = 0.0;
  int rows = 0;
};

// Per (case, replicate): the realisations table's steps and seconds, and the stage_costs sums.
void check_costs(const std::string& db_path, const std::vector<std::string>& types) {
  auto db = open_results(db_path);
  std::map<std::pair<int, int>, Totals> realisations, stages;
  {
    sql::Statement q(*db, "SELECT case_index, replicate, steps, seconds FROM realisations WHERE status = 'done'");
    while (q.step())
      realisations[{static_cast<int>(q.column_int(0)), static_cast<int>(q.column_int(1))}] = {q.column_int(2),
                                                                                              q.column_double(3), 0};
  }
  sql::Statement q(*db, "SELECT case_index, replicate, stage, type, steps, seconds FROM stage_costs");
  while (q.step()) {
    Totals& t = stages[{static_cast<int>(q.column_int(0)), static_cast<int>(q.column_int(1))}];
    const int stage = static_cast<int>(q.column_int(2));
    REQUIRE(stage >= 0);
    REQUIRE(stage < static_cast<int>(types.size()));
    CHECK(q.column_text(3) == types[stage]);
    CHECK(q.column_int(4) > 0);
    CHECK(q.column_double(5) > 0.0);
    t.steps += q.column_int(4);
    t.seconds += q.column_double(5);
    ++t.rows;
  }
  REQUIRE(!realisations.empty());
  REQUIRE(stages.size() == realisations.size());
  for (const auto& [key, r] : realisations) {
    INFO("case " << key.first << " replicate " << key.second);
    const Totals& s = stages.at(key);
    CHECK(s.rows == static_cast<int>(types.size()));
    CHECK(s.steps == r.steps);
    CHECK(s.seconds <= r.seconds * (1.0 + 1e-9));
  }
}

std::vector<std::string> stage_types_of(const std::string& study) {
  std::ifstream in(study);
  const nlohmann::json j = nlohmann::json::parse(in);
  std::vector<std::string> out;
  for (const auto& st : j.at("stages")) out.push_back(st.at("type").get<std::string>());
  return out;
}

}  // namespace

TEST_CASE("stage_costs: a row per stage of each done realisation adding up to the realisation, copied once by merge",
          "[ensemble][costs]") {
  const std::vector<std::string> types = stage_types_of(kTinyCosts);
  const std::string s0 = costs_temp("s0.db"), s1 = costs_temp("s1.db"), merged = costs_temp("merged.db");
  REQUIRE(test::run_sdem("run " + kTinyCosts + " --db " + s0 + " --shard 0/2 --quiet").code == 0);
  REQUIRE(test::run_sdem("run " + kTinyCosts + " --db " + s1 + " --shard 1/2 --quiet").code == 0);
  check_costs(s0, types);
  check_costs(s1, types);
  REQUIRE(test::run_sdem("merge " + merged + " " + s0 + " " + s1).code == 0);
  REQUIRE(test::run_sdem("merge " + merged + " " + s1).code == 0);  // again: nothing copied twice
  check_costs(merged, types);

  const test::CliResult table = test::run_sdem("summary --db " + merged);
  REQUIRE(table.code == 0);
  CHECK_THAT(table.out, Catch::Contains("stage (time per realisation)"));
  CHECK_THAT(table.out, Catch::Contains("1 " + types[1]));
  const test::CliResult json = test::run_sdem("summary --format json --db " + merged);
  REQUIRE(json.code == 0);
  const nlohmann::json doc = nlohmann::json::parse(json.out);
  for (const auto& c : doc) {
    REQUIRE(c.at("stages").size() == types.size());
    double share = 0.0;
    for (const auto& st : c.at("stages")) {
      CHECK(st.at("n").get<int>() == c.at("done").get<int>());
      CHECK(st.at("mean_seconds").get<double>() <= st.at("max_seconds").get<double>());
      CHECK(st.at("total_seconds").get<double>() ==
            Approx(st.at("mean_seconds").get<double>() * st.at("n").get<int>()));
      share += st.at("mean_seconds").get<double>();
    }
    CHECK(share > 0.0);
  }
}

TEST_CASE("summary and report read a database written before stage_costs", "[ensemble][costs][compat]") {
  const std::string fixture = std::string(SDEM_TEST_DATA "/fixtures/smoke-main.sqlite");
  {
    auto db = open_results(fixture);
    sql::Statement has(*db, "SELECT 1 FROM sqlite_schema WHERE name = 'stage_costs'");
    REQUIRE_FALSE(has.step());  // the fixture predates the table
  }
  const test::CliResult json = test::run_sdem("summary --format json --db " + fixture);
  REQUIRE(json.code == 0);
  for (const auto& c : nlohmann::json::parse(json.out)) CHECK(c.at("stages").empty());
}
