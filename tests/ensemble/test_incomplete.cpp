// Incomplete studies said plainly: a merge of 2 of 3 shards, a shard's own database and a run
// killed before its end each make summary, bands, report and merge say per case how many
// realisations the study asks for, how many are done, failed and not yet run, and which are
// absent, with the shard they belong to (computed here from the shard formula of the scheduler:
// realisation (case, r) belongs to shard (case x realisations + r) mod N).
#include "tests/cli_support.hpp"

#include <unistd.h>
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

using nlohmann::json;

namespace {

std::string incomplete_temp(const std::string& name) {
  const auto p =
      std::filesystem::temp_directory_path() / ("sdem_incomplete_" + std::to_string(::getpid()) + "_" + name);
  for (const char* s : {"", "-wal", "-shm"}) std::filesystem::remove(p.string() + s);
  return p.string();
}

// The tiny study (2 cases) with 3 realisations per case.
std::string three_per_case() {
  std::ifstream in(SDEM_TEST_DATA "/studies/tiny.json");
  json doc = json::parse(in);
  doc["realisations"] = 3;
  const std::string path = incomplete_temp("three.json");
  std::ofstream(path) << doc.dump();
  return path;
}

json summary_of(const std::string& db) {
  const sdem::test::CliResult r = sdem::test::run_shell(std::string(SDEM_BINARY) + " summary --format json --db " + db);
  REQUIRE(r.code == 0);
  return json::parse(r.out);
}

}  // namespace

TEST_CASE("A merge of 2 of 3 shards says per case which realisations are absent and which shard lacks",
          "[ensemble][shard][reliability]") {
  const std::string study = three_per_case();
  std::vector<std::string> shard(3);
  for (int k = 0; k < 3; ++k) {
    shard[k] = incomplete_temp("s" + std::to_string(k) + ".db");
    REQUIRE(sdem::test::run_sdem("run " + study + " --db " + shard[k] + " --shard " + std::to_string(k) + "/3 --quiet")
                .code == 0);
  }
  const std::string merged = incomplete_temp("merged.db");
  const sdem::test::CliResult m = sdem::test::run_sdem("merge " + merged + " " + shard[0] + " " + shard[2]);
  INFO(m.out);
  REQUIRE(m.code == 0);
  CHECK_THAT(m.out, Catch::Contains("no run of shard 1/3 was merged"));
  for (const auto& c : summary_of(merged)) {
    const int ci = c.at("case").get<int>();
    std::vector<int> absent;
    for (int r = 0; r < 3; ++r)
      if ((ci + r) % 3 == 1) absent.push_back(r);  // shard_of: (case + replicate) mod N
    INFO("case " << ci);
    CHECK(c.at("asked").get<int>() == 3);
    CHECK(c.at("done").get<int>() + c.at("failed").get<int>() == 3 - static_cast<int>(absent.size()));
    CHECK(c.at("not_run").get<int>() == static_cast<int>(absent.size()));
    CHECK(c.at("absent").get<std::vector<int>>() == absent);
  }
  const sdem::test::CliResult table = sdem::test::run_sdem("summary --db " + merged);
  CHECK_THAT(table.out, Catch::Contains("1 not yet run (asked: 3)"));
  CHECK_THAT(table.out, Catch::Contains("absent: replicate 1 (shard 1/3)"));
  CHECK_THAT(table.out, Catch::Contains("case 0 is incomplete"));
  const sdem::test::CliResult bands =
      sdem::test::run_sdem("bands --db " + merged + " --quantity porosity --format json");
  REQUIRE(bands.code == 0);
  CHECK_THAT(bands.out, Catch::Contains("case 1 is incomplete"));
  const sdem::test::CliResult csv = sdem::test::run_sdem("summary --format csv --db " + merged);
  CHECK_THAT(csv.out, Catch::Contains("case,parameters,done,failed,asked,not_run,scalar"));
  // The shard's own database says what it is, and asks only its share.
  const sdem::test::CliResult own = sdem::test::run_sdem("summary --db " + shard[1]);
  CHECK_THAT(own.out, Catch::Contains("this database is shard 1/3 of its study"));
  int share = 0;
  for (const auto& c : summary_of(shard[1])) {
    const int ci = c.at("case").get<int>();
    int owned = 0;
    for (int r = 0; r < 3; ++r) owned += (ci * 3 + r) % 3 == 1;
    CHECK(c.at("asked").get<int>() == owned);
    CHECK(c.at("not_run").get<int>() == 0);
    CHECK(c.at("shard") == "1/3");
    share += owned;
  }
  CHECK(share == 2);
  // All three merged: complete, no warning.
  REQUIRE(sdem::test::run_sdem("merge " + merged + " " + shard[1]).code == 0);
  const sdem::test::CliResult full = sdem::test::run_sdem("summary --db " + merged);
  CHECK_THAT(full.out, !Catch::Contains("is incomplete"));
  CHECK_THAT(full.out, !Catch::Contains("no run of shard"));
  for (const auto& c : summary_of(merged)) CHECK(c.at("not_run").get<int>() == 0);
}

TEST_CASE("A run killed before its end makes summary and the report say how many are not yet run",
          "[ensemble][resume][reliability]") {
  const std::string study = three_per_case(), db = incomplete_temp("killed.db");
  // The store's test hook ends the process inside the 4th write (kill -9 in the middle of a
  // transaction): 3 realisations committed, the 4th and those after it not.
  const sdem::test::CliResult killed =
      sdem::test::run_shell("SDEM_TEST_CRASH_IN_WRITE=4 " + std::string(SDEM_BINARY) + " run " + study + " --db " + db +
                            " --threads 1 --quiet 2>&1");
  REQUIRE(killed.code != 0);
  int not_run = 0, stored = 0;
  for (const auto& c : summary_of(db)) {
    not_run += c.at("not_run").get<int>();
    stored += c.at("done").get<int>() + c.at("failed").get<int>();
  }
  CHECK(stored == 3);
  CHECK(not_run == 6 - 3);
  const sdem::test::CliResult table = sdem::test::run_sdem("summary --db " + db);
  CHECK_THAT(table.out, Catch::Contains("is incomplete"));
  const std::string html = db + ".html";
  REQUIRE(sdem::test::run_sdem("report --db " + db + " --out " + html).code == 0);
  std::ifstream in(html);
  const std::string page((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  CHECK_THAT(page, Catch::Contains("not yet run"));
}
