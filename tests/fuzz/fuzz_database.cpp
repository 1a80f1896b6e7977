// Fuzzer of the database readers: starts from real databases (the shipped fixture of an earlier
// main, and one of the tiny test study written here), damages a private copy (byte flips in
// pages, truncation, rows with text or NULL where a number belongs, huge values, dropped tables,
// views and indices, a study `spec` that is not JSON, another user_version), then runs one read
// command on it in process (summary, bands, compare, plan, equivalence, report with gnuplot
// stubbed, merge into a new file) or the open-and-plan step of a resume. Each must end with exit
// 0, 1 or 2 — with a message when not 0 — never a crash, a hang (a per-case alarm) or, in the
// sanitizer build, a report; and a read command never changes the file it reads.
//   sdem_fuzz_database [cases = 2000] [seed = 1]
#include "engine/core/error.hpp"
#include "ensemble/cli/app.hpp"
#include "ensemble/io/random_stream.hpp"
#include "ensemble/scheduler/scheduler.hpp"
#include "ensemble/store/store.hpp"
#include "ensemble/study/reader.hpp"
#include "tests/fuzz/fuzz_support.hpp"

#include <sqlite3.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

using namespace sdem;
using fuzz::read_bytes;
using fuzz::Rng;
using fuzz::run_cli;
using fuzz::write_bytes;
namespace fs = std::filesystem;

namespace {

// SQL on the copy through a plain connection (not sdem's defensive one: the damage is on purpose).
void damage_sql(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  if (sqlite3_open(path.c_str(), &db) == SQLITE_OK) sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr);
  sqlite3_close(db);
}

// A table's STRICT dropped in the schema text, so that rows of any type can be written into it.
std::string loosen(const std::string& table) {
  return "PRAGMA writable_schema = ON; UPDATE sqlite_schema SET sql = replace(sql, ') STRICT', ')') WHERE name = '" +
         table + "'; PRAGMA writable_schema = OFF;";
}

const std::vector<std::string> kTables = {"study",      "cases",   "realisations", "records",
                                          "histograms", "scalars", "runs",         "stage_costs"};

// One damage of the file at `path`; returns what it was (for the report of a finding).
std::string mutate(const std::string& path, Rng& r) {
  const std::string table = kTables[r.below(kTables.size())];
  switch (r.below(12)) {
    case 0: {  // byte flips anywhere, the header included
      std::string b = read_bytes(path);
      const std::size_t flips = 1 + r.below(16);
      for (std::size_t i = 0; i < flips && !b.empty(); ++i) b[r.below(b.size())] ^= static_cast<char>(1 + r.below(255));
      write_bytes(path, b);
      return "byte flips";
    }
    case 1: {  // flips in one page beyond the first
      std::string b = read_bytes(path);
      if (b.size() > 8192) {
        const std::size_t page = 4096 * (1 + r.below(b.size() / 4096 - 1));
        for (int i = 0; i < 8; ++i) b[page + r.below(4096)] ^= static_cast<char>(1 + r.below(255));
      }
      write_bytes(path, b);
      return "flips in one page";
    }
    case 2: {  // truncated, at a page boundary or not
      std::string b = read_bytes(path);
      const std::size_t at = r.below(2) ? 4096 * r.below(b.size() / 4096 + 1) : r.below(b.size() + 1);
      b.resize(std::min(at, b.size()));
      write_bytes(path, b);
      return "truncated";
    }
    case 3:
      damage_sql(path, loosen("records") +
                           "UPDATE records SET value = 'text' WHERE rowid IN (SELECT rowid FROM "
                           "records ORDER BY random() LIMIT 5);");
      return "text in records.value";
    case 4: {
      const char* columns[][2] = {{"records", "value"},      {"records", "x"},          {"scalars", "value"},
                                  {"realisations", "steps"}, {"cases", "parameters"},   {"study", "spec"},
                                  {"runs", "threads"},       {"stage_costs", "seconds"}};
      const auto& c = columns[r.below(8)];
      damage_sql(path, loosen(c[0]) + "UPDATE " + c[0] + " SET " + c[1] + " = NULL;");
      return std::string("NULL in ") + c[0] + "." + c[1];
    }
    case 5:
      damage_sql(path,
                 loosen("study") + "UPDATE study SET spec = zeroblob(" + std::to_string(1 + r.below(16 << 20)) + ");");
      return "a huge blob as the spec";
    case 6:
      damage_sql(path, "UPDATE study SET spec = '" + std::string(r.below(2) ? "not json" : "{\"name\": 1}") + "';");
      return "a spec that is not a study";
    case 7:
      damage_sql(path, "DROP TABLE IF EXISTS " + table + ";");
      return "dropped " + table;
    case 8:
      damage_sql(path,
                 "DROP VIEW IF EXISTS curve_stats; DROP VIEW IF EXISTS scalar_stats; DROP INDEX IF EXISTS x;"
                 "DELETE FROM cases WHERE case_index = 0;");
      return "dropped views, case 0 deleted";
    case 9:
      damage_sql(path, "PRAGMA user_version = " + std::to_string(static_cast<int>(r.below(5)) - 1) + ";");
      return "another user_version";
    case 10:
      damage_sql(path, loosen("cases") + "UPDATE cases SET parameters = '{bad'; " + loosen("records") +
                           "UPDATE records SET stage = 99, x = 1e308 WHERE rowid % 7 = 0;");
      return "bad parameters, stages out of range";
    default:
      damage_sql(path, loosen("scalars") + "INSERT INTO scalars VALUES (0, 9999, 'porosity_initial', 'x'); " +
                           loosen("realisations") +
                           "INSERT INTO realisations VALUES (-5, 7, 'done', NULL, 1, 'fast', -3, 'now');");
      return "hostile rows";
  }
}

}  // namespace

int main(int argc, char** argv) {
  const int cases = argc > 1 ? std::atoi(argv[1]) : 2000;
  const unsigned seed = argc > 2 ? static_cast<unsigned>(std::atoi(argv[2])) : 1u;
  const fs::path dir = fs::temp_directory_path() / ("sdem_fuzz_db_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "bin");
  // gnuplot stubbed: the report's plots "succeed" without drawing.
  write_bytes((dir / "bin" / "gnuplot").string(), "#!/bin/sh\nexit 0\n");
  fs::permissions(dir / "bin" / "gnuplot", fs::perms::owner_all);
  const std::string path_env = (dir / "bin").string() + ":" + (std::getenv("PATH") ? std::getenv("PATH") : "");
  ::setenv("PATH", path_env.c_str(), 1);
  // The starting databases: the fixture, and the tiny study run here.
  const std::string tiny_study = SDEM_SOURCE_DIR "/tests/data/studies/tiny.json";
  const std::string fresh = (dir / "tiny.db").string();
  {
    EnsembleOptions o;
    o.study = tiny_study;
    o.database = fresh;
    o.threads = 1;
    o.quiet = true;
    run_ensemble(o);
  }
  const std::vector<std::string> bases = {SDEM_SOURCE_DIR "/tests/data/fixtures/smoke-main.sqlite", fresh};
  std::vector<StudyCase> tiny_cases;
  const StudySpec tiny_spec = read_study_file(tiny_study, &tiny_cases);

  fuzz::CaseAlarm alarm("fuzz_database", 60);  // generous: the sanitizer build is slow
  // Output of the commands to a file per case, to check that a failure says something.
  const std::string out_path = (dir / "out.txt").string();
  const int saved_out = ::dup(1), saved_err = ::dup(2);
  int findings = 0, counts[4] = {0, 0, 0, 0};
  Rng r{RandomStream(seed, 0, 0, StreamId::positions)};
  for (int c = 0; c < cases; ++c) {
    alarm.start(static_cast<int>(c));
    const std::size_t which = r.below(bases.size());
    const std::string db = (dir / "case.db").string();
    for (const char* s : {"", "-wal", "-shm", "-journal"}) fs::remove(db + s);
    fs::copy_file(bases[which], db);
    std::string what = mutate(db, r);
    if (r.below(4) == 0) what += ", then " + mutate(db, r);
    const std::string before = read_bytes(db);
    const std::size_t command = r.below(9);
    const std::string html = (dir / "r.html").string(), merged = (dir / "merged.db").string();
    for (const char* s : {"", "-wal", "-shm", "-journal", ".lock"}) fs::remove(merged + s);
    std::vector<std::string> args;
    switch (command) {
      case 0:
        args = {"summary", "--db", db};
        break;
      case 1:
        args = {"summary", "--db", db, "--format", r.below(2) ? "json" : "csv"};
        break;
      case 2:
        args = {"bands", "--db", db, "--quantity", "porosity", "--kind", r.below(2) ? "simultaneous" : "mean"};
        break;
      case 3:
        args = {"compare", "--db", db, "--quantity", "porosity_initial", "--case", "0", "--case", "1"};
        break;
      case 4:
        args = {"plan", "--db", db, "--quantity", "porosity", "--relative-half-width", "0.01"};
        break;
      case 5:
        args = {"equivalence", "--db", db, "--format", "json"};
        break;
      case 6:
        args = {"report", "--db", db, "--out", html, "--threads", "1"};
        break;
      case 7:
        args = {"merge", merged, db};
        break;
      default:
        break;  // the open-and-plan step of a resume
    }
    std::fflush(stdout);
    std::fflush(stderr);
    {  // what runs now, for a crash to be traced (the directory stays after one)
      std::string line = "case " + std::to_string(c) + ": " + what + "; base " + std::to_string(which) + "; ";
      for (const std::string& a : args) line += a + " ";
      if (args.empty()) line += "resume";
      write_bytes((dir / "last.txt").string(), line + "\n");
      fs::copy_file(db, dir / "last.db", fs::copy_options::overwrite_existing);
    }
    const int fd = ::open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    ::close(fd);
    int code = 0;
    if (!args.empty()) {
      code = run_cli(args);
    } else {
      try {
        ResultStore store(db, tiny_spec, tiny_cases, false);
        (void)store.finished();
      } catch (const std::exception& e) {
        std::fprintf(stderr, "%s\n", e.what());
        code = exit_code_of_current_exception();
      }
    }
    std::cout.flush();
    std::fflush(stdout);
    std::fflush(stderr);
    ::dup2(saved_out, 1);
    ::dup2(saved_err, 2);
    alarm.stop();
    const bool said = !read_bytes(out_path).empty();
    const bool reader = command <= 7;  // merge reads its input too; only the resume may write it
    bool finding = false;
    if (code < 0 || code > 2) finding = true;
    if (code != 0 && !said) finding = true;
    if (reader && read_bytes(db) != before) finding = true;
    if (finding) {
      ++findings;
      std::fprintf(stderr, "fuzz_database: FINDING case %d (%s; command %zu%s%s): exit %d%s%s\n", c, what.c_str(),
                   command, args.empty() ? "" : " ", args.empty() ? "resume" : args[0].c_str(), code,
                   said ? "" : ", no message", reader && read_bytes(db) != before ? ", the input changed" : "");
      std::fprintf(stderr, "%s\n", read_bytes(out_path).substr(0, 2000).c_str());
    }
    ++counts[std::clamp(code, 0, 3)];
  }
  fs::remove_all(dir);
  std::printf("fuzz_database: %d cases (seed %u): exit 0 %d, exit 1 %d, exit 2 %d; %d finding(s)\n", cases, seed,
              counts[0], counts[1], counts[2], findings);
  return findings == 0 ? 0 : 1;
}
