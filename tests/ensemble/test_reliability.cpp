// Reliability: bad databases and paths refused with exit 2 and left untouched, one writer per
// database (two processes), read-only media (a read-only bind mount in a private mount
// namespace), no shell in plot, output paths checked before work, strict --shard, physics
// identity, SIGKILL at random moments and a full disk, each followed by a resume whose tables
// equal an uninterrupted run's row for row. docs/RELIABILITY.md lists the promise each proves.
#include "engine/core/physics_version.hpp"
#include "ensemble/store/store.hpp"

#include "tests/cli_support.hpp"
#include "tests/db_support.hpp"

#include <nlohmann/json.hpp>

#include <catch2/catch.hpp>

#include <fcntl.h>

#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>
#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

extern char** environ;

using namespace sdem;

namespace {

namespace fs = std::filesystem;

std::string scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("sdem_rel_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path p = dir / name;
  std::error_code ec;
  fs::remove_all(p, ec);
  for (const char* s : {"-wal", "-shm", "-journal", ".lock"}) fs::remove(p.string() + s, ec);
  return p.string();
}

std::string rel_slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

const std::string kSmokeRel = std::string(SDEM_SOURCE_DIR "/studies/smoke.json");
const std::string kTinyRel = std::string(SDEM_TEST_DATA "/studies/tiny.json");

// Starts sdem in the background (output discarded); its pid. `fsize`: RLIMIT_FSIZE [bytes], with
// SIGXFSZ ignored so that writes beyond it fail with EFBIG.
pid_t start_sdem(const std::vector<std::string>& args, rlim_t fsize = RLIM_INFINITY) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, 1);
    ::dup2(null, 2);
    if (fsize != RLIM_INFINITY) {
      const rlimit lim{fsize, fsize};
      ::setrlimit(RLIMIT_FSIZE, &lim);
      std::signal(SIGXFSZ, SIG_IGN);
    }
    std::vector<char*> argv{const_cast<char*>(SDEM_BINARY)};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(SDEM_BINARY, argv.data());
    ::_exit(127);
  }
  return pid;
}

int wait_exit(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

using test::table_rows;

std::string integrity(const std::string& db) {
  sql::Database d(db, sql::OpenMode::read_only);
  sql::Statement q(d, "PRAGMA integrity_check");
  q.step();
  return q.column_text(0);
}

}  // namespace

TEST_CASE("Databases that are not sdem's are refused with exit 2 and left untouched", "[reliability][input]") {
  const std::string text = scratch("notes.txt");
  std::ofstream(text) << "my notes, not a database\n";
  const std::string corrupt = scratch("corrupt.db");
  {
    std::ofstream f(corrupt, std::ios::binary);
    f << std::string("SQLite format 3\0", 16) << std::string(4080, '\x5a');
  }
  const std::string foreign = scratch("foreign.db");
  {
    sql::Database d(foreign);
    d.exec("CREATE TABLE mine (x INTEGER); INSERT INTO mine VALUES (42); PRAGMA user_version = 7;");
  }
  const std::string dir = scratch("a_directory");
  fs::create_directories(dir);
  struct Case {
    std::string db, message;
  };
  for (const Case& c : {Case{text, "not an SQLite database"}, Case{corrupt, "a damaged SQLite database"},
                        Case{foreign, "an SQLite database that is not sdem's"}, Case{dir, "is a directory"}}) {
    const std::string before = fs::is_directory(c.db) ? std::string("dir") : rel_slurp(c.db);
    for (const std::string extra : {"", " --new"}) {
      test::expect_bad_input("run " + kTinyRel + " --db " + c.db + extra + " --quiet", c.message);
      CHECK(fs::exists(c.db));
      CHECK((fs::is_directory(c.db) ? std::string("dir") : rel_slurp(c.db)) == before);
      for (const char* suffix : {"-wal", "-shm", ".lock"}) CHECK_FALSE(fs::exists(c.db + suffix));
    }
    for (const std::string cmd : {"summary", "bands --quantity porosity", "plan --quantity porosity --half-width 1"})
      test::expect_bad_input(cmd + " --db " + c.db, c.db + ":");
    CHECK((fs::is_directory(c.db) ? std::string("dir") : rel_slurp(c.db)) == before);
  }
  CHECK(fs::is_empty(dir));
}

TEST_CASE("One writer per database: a second run, merge or --new exits 2 and changes nothing",
          "[reliability][lock][slow]") {
  const std::string db = scratch("locked.db"), reference = scratch("reference.db");
  REQUIRE(test::run_sdem("run " + kSmokeRel + " --db " + reference + " --threads 2 --quiet").code == 0);
  const pid_t first = start_sdem({"run", kSmokeRel, "--db", db, "--threads", "2", "--quiet"});
  // Wait until the first run holds the lock (its pid is in the lock file).
  const std::string pid = std::to_string(first);
  for (int i = 0; i < 2000 && rel_slurp(db + ".lock") != pid + "\n"; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  REQUIRE(rel_slurp(db + ".lock") == pid + "\n");
  // Frozen while it holds the lock, so that it cannot finish (and release it) during the checks,
  // however fast the machine.
  REQUIRE(::kill(first, SIGSTOP) == 0);
  test::expect_bad_input("run " + kSmokeRel + " --db " + db + " --quiet", "database in use by pid " + pid);
  test::expect_bad_input("run " + kSmokeRel + " --db " + db + " --new --quiet", "database in use by pid " + pid);
  test::expect_bad_input("merge " + db + " " + reference, "database in use by pid " + pid);
  REQUIRE(::kill(first, SIGCONT) == 0);
  CHECK(wait_exit(first) == 0);
  CHECK(table_rows(db) == table_rows(reference));
  // Released at exit: the next run may open it (nothing left to do).
  CHECK_THAT(test::run_sdem("run " + kSmokeRel + " --db " + db).out,
             Catch::Contains("0 done, 0 failed, 6 already there"));
}

TEST_CASE("A database another program holds locked is named as such, not as damaged", "[reliability][lock][slow]") {
  const std::string db = scratch("held.db");
  REQUIRE(test::run_sdem("run " + kTinyRel + " --db " + db + " --quiet").code == 0);
  {
    // Another program (here this test, through SQLite) holds the write lock of the finished,
    // rollback-journal database: readers get SQLITE_BUSY after sdem's 10 s busy timeout.
    sql::Database other(db);
    other.exec("BEGIN EXCLUSIVE");
    test::expect_bad_input("summary --db " + db, db + ": locked by another program (SQLite: database is locked)");
    other.exec("ROLLBACK");
  }
  CHECK(test::run_sdem("summary --db " + db).code == 0);  // and readable once it is let go
}

TEST_CASE("Read-only commands work on read-only media", "[reliability][readonly][slow]") {
  const std::string dir = scratch("media");
  fs::create_directories(dir);
  const std::string db = dir + "/ro.db";
  REQUIRE(test::run_sdem("run " + kTinyRel + " --db " + db + " --quiet").code == 0);
  for (const char* suffix : {"-wal", "-shm"}) CHECK_FALSE(fs::exists(db + suffix));  // one self-contained file
  const std::string probe =
      "unshare -m sh -c 'mount --bind -o ro " + dir + " " + dir + " && touch " + dir + "/x' > /dev/null 2>&1";
  const int status = std::system(probe.c_str());
  if (WEXITSTATUS(status) != 1 || fs::exists(dir + "/x")) {
    test::skip("no private mount namespace with a read-only bind mount here (unshare -m needs root)");
    return;
  }
  for (const std::string& cmd : {"summary --db " + db, "bands --db " + db + " --quantity porosity --kind simultaneous",
                                 "compare --db " + db + " --quantity porosity --case 0 --case 1",
                                 "plan --db " + db + " --quantity porosity --half-width 0.001"}) {
    const std::string line =
        "unshare -m sh -c 'mount --bind -o ro " + dir + " " + dir + " && " + SDEM_BINARY + " " + cmd + " > /dev/null'";
    INFO(cmd);
    CHECK(WEXITSTATUS(std::system(line.c_str())) == 0);
  }
  // A database killed in the middle of a run is still in WAL mode, with -wal and -shm beside it:
  // readable there too (mode=ro without immutable, which would ignore the committed WAL frames).
  const std::string killed = dir + "/killed.db";
  const pid_t pid = start_sdem({"run", kSmokeRel, "--db", killed, "--threads", "2", "--quiet"});
  for (int i = 0; i < 4000; ++i) {
    try {  // the file appears before its tables
      auto h = open_results(killed);
      sql::Statement q(*h, "SELECT COUNT(*) FROM realisations");
      q.step();
      if (q.column_int(0) >= 2) break;
    } catch (const std::exception&) {}
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ::kill(pid, SIGKILL);
  wait_exit(pid);
  REQUIRE(fs::exists(killed + "-wal"));
  std::string counted;
  {
    auto h = open_results(killed);
    sql::Statement q(*h, "SELECT COUNT(*) FROM realisations");
    q.step();
    counted = std::to_string(q.column_int(0));
  }
  const std::string out = scratch("ro_summary.txt");
  const std::string wal = "unshare -m sh -c 'mount --bind -o ro " + dir + " " + dir + " && " + SDEM_BINARY +
                          " summary --db " + killed + " --format json > " + out + "'";
  CHECK(WEXITSTATUS(std::system(wal.c_str())) == 0);
  int done = 0;
  for (const auto& c : nlohmann::json::parse(rel_slurp(out))) done += c["done"].get<int>() + c["failed"].get<int>();
  CHECK(std::to_string(done) == counted);
  // A writing command fails cleanly there.
  const std::string run = "unshare -m sh -c 'mount --bind -o ro " + dir + " " + dir + " && " + SDEM_BINARY + " run " +
                          kTinyRel + " --db " + db + " --quiet > /dev/null 2>&1'";
  CHECK(WEXITSTATUS(std::system(run.c_str())) == 2);
}

TEST_CASE("plot runs gnuplot without a shell: quotes, spaces and $(...) in the file name", "[reliability][plot]") {
  const std::string db = scratch("plot.db");
  REQUIRE(test::run_sdem("run " + kTinyRel + " --db " + db + " --quiet").code == 0);
  const std::string dir = scratch("plots");
  fs::create_directories(dir);
  const std::string name = dir + "/x';touch INJECTED;' $(touch INJECTED2) \"q\".png";
  const pid_t pid = start_sdem({"plot", "--db", db, "--quantity", "porosity", "--out", name});
  CHECK(wait_exit(pid) == 0);
  CHECK(fs::file_size(name) > 1000);
  CHECK_FALSE(fs::exists("INJECTED"));
  CHECK_FALSE(fs::exists("INJECTED2"));
  CHECK_FALSE(fs::exists(dir + "/INJECTED"));
  test::expect_bad_input("plot --db " + db + " --quantity porosity --out " + dir + "/missing/p.png",
                         "--out: the directory " + dir + "/missing does not exist");
  test::expect_bad_input("plot --db " + db + " --quantity porosity --out " + dir, "is a directory");
}

TEST_CASE("Options are checked before any work: --csv, --shard", "[reliability][input]") {
  const std::string dir = scratch("csvdir");
  const test::CliResult r =
      test::run_sdem("run " + kTinyRel + " --case 0 --replicate 0 --csv " + dir + "/missing/f.csv");
  CHECK(r.code == 2);
  CHECK_THAT(r.out, Catch::Contains("--csv: the directory " + dir + "/missing does not exist"));
  CHECK_THAT(r.out, !Catch::Contains("records:"));
  for (const std::string shard :
       {"1/2/3", "1x/2", "2/3junk", "3/3", "-1/2", "0/0", "/2", "1/", "a/b", " 1/2", "1/99999999"})
    test::expect_bad_input("run " + kTinyRel + " --db " + scratch("shard.db") + " --shard '" + shard + "' --quiet",
                           "--shard: must be K/N with whole numbers 0 <= K < N");
}

TEST_CASE("Another physics identity is refused on resume and merge, with both identities", "[reliability][physics]") {
  const std::string db = scratch("physics.db"), out = scratch("physics_merged.db");
  REQUIRE(test::run_sdem("run " + kTinyRel + " --db " + db + " --quiet").code == 0);
  {
    sql::Database d(db);
    d.exec("UPDATE study SET physics = 0");
  }
  std::string both = "written with physics identity 0, this build has ";  // (+= : GCC 12's -Warray-bounds)
  both += std::to_string(kPhysicsVersion);
  test::expect_bad_input("run " + kTinyRel + " --db " + db + " --quiet", both);
  test::expect_bad_input("merge " + out + " " + db, both);
}

TEST_CASE("SIGKILL at random moments of a 2-thread run, then resume: the tables of an uninterrupted run",
          "[reliability][kill][slow]") {
  const std::string reference = scratch("kill_reference.db"), db = scratch("killed.db");
  REQUIRE(test::run_sdem("run " + kSmokeRel + " --db " + reference + " --threads 2 --quiet").code == 0);
  std::srand(20261216);
  for (int round = 0; round < 6; ++round) {
    const pid_t pid = start_sdem({"run", kSmokeRel, "--db", db, "--threads", "2", "--quiet"});
    std::this_thread::sleep_for(std::chrono::milliseconds(50 + std::rand() % 700));
    ::kill(pid, SIGKILL);
    const int code = wait_exit(pid);
    CHECK((code == 128 + SIGKILL || code == 0));
    if (fs::exists(db)) CHECK(integrity(db) == "ok");
  }
  REQUIRE(test::run_sdem("run " + kSmokeRel + " --db " + db + " --threads 2 --quiet").code == 0);
  CHECK(table_rows(db) == table_rows(reference));
}

TEST_CASE("A writer killed inside a rollback-journal transaction: readers and a resume get every finished result",
          "[reliability][kill]") {
  // The state a SIGKILL leaves inside such a transaction (sdem's own is the switch back from WAL
  // when a store closes), made exactly: copies of the file and its journal taken while a writer
  // holds an open transaction whose pages have spilled into the file.
  const std::string db = scratch("journal.db");
  REQUIRE(test::run_sdem("run " + kTinyRel + " --db " + db + " --quiet").code == 0);
  const std::vector<std::string> expected = table_rows(db);
  const std::string committed = rel_slurp(db);
  const std::string crashed = scratch("crashed.db"), crashed_ro = scratch("crashed_ro");
  fs::create_directories(crashed_ro);
  {
    sql::Database w(db);
    w.exec("PRAGMA cache_size = 1; BEGIN; UPDATE records SET value = -value; DELETE FROM realisations;");
    for (const std::string& to : {crashed, crashed_ro + "/c.db"}) {
      fs::copy_file(db, to);
      fs::copy_file(db + "-journal", to + "-journal");
    }
    w.exec("ROLLBACK");
  }
  REQUIRE(rel_slurp(crashed) != committed);  // half a transaction is in the file
  REQUIRE(fs::file_size(crashed + "-journal") > 0);
  // A read-only command rolls it back and reads the committed results.
  const test::CliResult summary = test::run_sdem("summary --db " + crashed + " --format json");
  CHECK(summary.code == 0);
  CHECK_THAT(summary.out, !Catch::Contains("damaged"));
  CHECK_FALSE(fs::exists(crashed + "-journal"));
  CHECK(rel_slurp(crashed) == committed);
  CHECK(table_rows(crashed) == expected);
  CHECK(integrity(crashed) == "ok");
  CHECK(test::run_sdem("run " + kTinyRel + " --db " + crashed + " --quiet").code == 0);
  CHECK(table_rows(crashed) == expected);
  // Where the file cannot be written, the reader says why and what to do, and touches nothing.
  const std::string ro = "unshare -m sh -c 'mount --bind -o ro " + crashed_ro + " " + crashed_ro + " && " +
                         SDEM_BINARY + " summary --db " + crashed_ro + "/c.db > " + crashed_ro + ".out 2>&1'";
  CHECK(WEXITSTATUS(std::system(ro.c_str())) == 2);
  CHECK_THAT(rel_slurp(crashed_ro + ".out"), Catch::Contains("a writer was killed inside a transaction") &&
                                                 Catch::Contains("sdem run on the same study resumes it"));
  CHECK(fs::exists(crashed_ro + "/c.db-journal"));
  CHECK(test::run_sdem("run " + kTinyRel + " --db " + crashed_ro + "/c.db --quiet").code == 0);
  CHECK(table_rows(crashed_ro + "/c.db") == expected);
}

TEST_CASE("A full disk (RLIMIT_FSIZE): exit 1, an intact database, then a resume completes it",
          "[reliability][disk][slow]") {
  const std::string reference = scratch("disk_reference.db"), db = scratch("disk.db");
  REQUIRE(test::run_sdem("run " + kSmokeRel + " --db " + reference + " --threads 2 --quiet").code == 0);
  const auto full = fs::file_size(reference);
  const pid_t pid = start_sdem({"run", kSmokeRel, "--db", db, "--threads", "2", "--quiet"}, full / 2);
  CHECK(wait_exit(pid) == 1);
  REQUIRE(fs::exists(db));
  CHECK(integrity(db) == "ok");
  {
    auto h = open_results(db);
    sql::Statement q(*h, "SELECT COUNT(*) FROM realisations");
    q.step();
    CHECK(q.column_int(0) < 6);
  }
  const test::CliResult resumed = test::run_sdem("run " + kSmokeRel + " --db " + db + " --threads 2 --quiet");
  INFO(resumed.out);
  REQUIRE(resumed.code == 0);
  CHECK(table_rows(db) == table_rows(reference));
}

TEST_CASE("A database written before the law's parameters moved to /contact resumes and merges",
          "[reliability][upgrade]") {
  // Up to issue 14 the stored normalised study kept mu and the asperity parameters in /material
  // and /wall_material and wrote "coefficients" for every law. Rewrite today's stored text into
  // that form (by hand, not with sdem's upgrade), then resume and merge with today's sdem.
  const std::string db = scratch("old_form.db"), out = scratch("old_form_merged.db");
  REQUIRE(test::run_sdem("run " + kTinyRel + " --db " + db + " --quiet").code == 0);
  std::string today;
  {
    sql::Database d(db);
    sql::Statement q(d, "SELECT spec FROM study WHERE id = 1");
    REQUIRE(q.step());
    today = q.column_text(0);
    nlohmann::json old = nlohmann::json::parse(today);
    for (const char* m : {"material", "wall_material"})
      for (const char* key : {"mu", "asperity_density", "asperity_radius"}) old[m][key] = old["contact"][key];
    for (const char* key : {"mu", "asperity_density", "asperity_radius"}) old["contact"].erase(key);
    REQUIRE(old["contact"]["normal"] == "rough-gw");
    sql::Statement u(d, "UPDATE study SET spec = ? WHERE id = 1");
    u.bind(1, old.dump()).run();
  }
  const auto resumed = test::run_sdem("run " + kTinyRel + " --db " + db);
  INFO(resumed.out);
  CHECK(resumed.code == 0);
  const auto merged = test::run_sdem("merge " + out + " " + db);
  INFO(merged.out);
  CHECK(merged.code == 0);
  // An old-form study with another mu is another study.
  {
    sql::Database d(db);
    nlohmann::json other = nlohmann::json::parse(today);
    for (const char* m : {"material", "wall_material"}) other[m]["mu"] = 12.0;
    other["contact"].erase("mu");
    sql::Statement u(d, "UPDATE study SET spec = ? WHERE id = 1");
    u.bind(1, other.dump()).run();
  }
  test::expect_bad_input("run " + kTinyRel + " --db " + db + " --quiet", "holds the results of a different study");
}

namespace {

std::vector<std::string> checkpoint_files(const std::string& db) {
  std::vector<std::string> out;
  std::error_code ec;
  if (!fs::is_directory(db + ".checkpoints", ec)) return out;
  for (const auto& f : fs::directory_iterator(db + ".checkpoints")) out.push_back(f.path().string());
  return out;
}

// Runs the smoke study into `db` with two threads and returns how long it took (ms), so that a
// signal can be aimed inside a run however fast this build and machine are.
int timed_smoke_reference(const std::string& db) {
  const auto t0 = std::chrono::steady_clock::now();
  REQUIRE(wait_exit(start_sdem({"run", kSmokeRel, "--db", db, "--threads", "2", "--quiet"})) == 0);
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - t0).count();
  return std::max(20, static_cast<int>(ms));
}

}  // namespace

TEST_CASE("SIGTERM and SIGINT write checkpoints and exit 3, and the resumed tables are an uninterrupted run's",
          "[reliability][checkpoint][slow]") {
  const std::string reference = scratch("ck_reference.db");
  const int full_ms = timed_smoke_reference(reference);
  const std::vector<std::string> expected = table_rows(reference);
  CHECK(checkpoint_files(reference).empty());
  std::srand(static_cast<unsigned>(::getpid()));
  int saved = 0;
  for (const int sig : {SIGTERM, SIGINT, SIGTERM}) {
    const std::string db = scratch("ck_signal_" + std::to_string(sig) + ".db");
    const pid_t pid = start_sdem({"run", kSmokeRel, "--db", db, "--threads", "2", "--quiet"});
    // Somewhere in the middle 80 % of an uninterrupted run's time (it may still finish first).
    std::this_thread::sleep_for(std::chrono::milliseconds(full_ms / 10 + std::rand() % (full_ms * 8 / 10)));
    ::kill(pid, sig);
    const int code = wait_exit(pid);
    INFO("signal " << sig);
    CHECK((code == 3 || code == 0));  // 0 only if it had finished already
    if (code == 3) saved += static_cast<int>(checkpoint_files(db).size());
    const test::CliResult again = test::run_sdem("run " + kSmokeRel + " --db " + db + " --threads 1");
    INFO(again.out);
    CHECK(again.code == 0);
    {  // provenance: the interrupted run says so, the resume ended well
      auto h = open_results(db);
      const std::vector<RunRecord> runs = read_runs(*h);
      REQUIRE(runs.size() == 2);
      CHECK(runs[0].exit_status == code);
      CHECK_FALSE(runs[0].ended.empty());
      CHECK(runs[1].exit_status == 0);
      CHECK(runs[1].threads == 1);
    }
    CHECK(table_rows(db) == expected);
    CHECK(checkpoint_files(db).empty());  // removed as each realisation committed
    CHECK(integrity(db) == "ok");
  }
  CHECK(saved > 0);  // at least one signal landed mid-realisation
}

TEST_CASE("SIGKILL at random moments with --checkpoint-every resumes to identical tables",
          "[reliability][checkpoint][slow]") {
  const std::string reference = scratch("ck_kill_reference.db");
  const int full_ms = timed_smoke_reference(reference);
  const std::vector<std::string> expected = table_rows(reference);
  const std::string db = scratch("ck_killed.db");
  std::srand(static_cast<unsigned>(::getpid()) + 1u);
  int kills = 0, code = -1;
  while (code != 0 && kills < 40) {
    const pid_t pid =
        start_sdem({"run", kSmokeRel, "--db", db, "--threads", "2", "--quiet", "--checkpoint-every", "0.05"});
    // Within the first 55 % of an uninterrupted run's time (each killed run resumes the last).
    std::this_thread::sleep_for(std::chrono::milliseconds(full_ms / 20 + std::rand() % (full_ms / 2)));
    ::kill(pid, SIGKILL);
    code = wait_exit(pid);
    kills += code != 0;
  }
  CHECK(kills > 0);
  const test::CliResult last =
      test::run_sdem("run " + kSmokeRel + " --db " + db + " --threads 2 --checkpoint-every 0.05");
  INFO(last.out);
  CHECK(last.code == 0);
  {  // provenance: a killed run keeps its row with no end (unless it was killed before writing one)
    auto h = open_results(db);
    const std::vector<RunRecord> runs = read_runs(*h);
    REQUIRE(!runs.empty());
    CHECK(static_cast<int>(runs.size()) <= kills + 1 + (code == 0 ? 1 : 0));
    for (std::size_t i = 0; i + 1 < runs.size(); ++i) {
      CHECK((runs[i].exit_status == -1 || runs[i].exit_status == 0));  // 0: it had finished before the kill
      if (runs[i].exit_status == -1) CHECK(runs[i].ended.empty());
    }
    CHECK(runs.back().exit_status == 0);
    CHECK(describe_exit(RunRecord{}) == "no end recorded (killed, or still running)");
  }
  CHECK(table_rows(db) == expected);
  CHECK(integrity(db) == "ok");
  CHECK(checkpoint_files(db).empty());
}

TEST_CASE("A damaged checkpoint is ignored with a warning, and --new removes checkpoints",
          "[reliability][checkpoint][slow]") {
  const std::string reference = scratch("ck_damage_reference.db");
  const int full_ms = timed_smoke_reference(reference);
  const std::vector<std::string> expected = table_rows(reference);
  // Checkpoints of a run stopped by SIGTERM (retried until one lands mid-realisation).
  const std::string db = scratch("ck_damaged.db");
  std::vector<std::string> files;
  for (int attempt = 0; attempt < 10 && files.empty(); ++attempt) {
    fs::remove(db);
    const pid_t pid = start_sdem({"run", kSmokeRel, "--db", db, "--threads", "2", "--quiet", "--new"});
    std::this_thread::sleep_for(std::chrono::milliseconds(full_ms * (3 + attempt % 5) / 10));
    ::kill(pid, SIGTERM);
    wait_exit(pid);
    files = checkpoint_files(db);
  }
  REQUIRE(!files.empty());
  {  // flip one byte in the middle
    std::fstream f(files[0], std::ios::in | std::ios::out | std::ios::binary);
    f.seekg(static_cast<std::streamoff>(fs::file_size(files[0]) / 2));
    char c = 0;
    f.get(c);
    f.seekp(static_cast<std::streamoff>(fs::file_size(files[0]) / 2));
    f.put(static_cast<char>(c ^ 0x5a));
  }
  const test::CliResult again = test::run_sdem("run " + kSmokeRel + " --db " + db + " --threads 2");
  CHECK(again.code == 0);
  CHECK_THAT(again.out, Catch::Contains("ignoring checkpoint") && Catch::Contains("checksum mismatch: damaged"));
  CHECK(table_rows(db) == expected);
  // A checkpoint left beside a database that then gets --new is removed with it.
  const std::string stale = db + ".checkpoints/case0-replicate0.ckpt";
  fs::create_directories(db + ".checkpoints");
  std::ofstream(stale) << "stale";
  const test::CliResult fresh = test::run_sdem("run " + kSmokeRel + " --db " + db + " --threads 2 --new");
  CHECK(fresh.code == 0);
  CHECK_THAT(fresh.out, Catch::Contains("1 checkpoint(s) removed"));
  CHECK(!fs::exists(stale));
  CHECK(table_rows(db) == expected);
}

TEST_CASE("Databases are opened defensively: no trusted schema, defensive mode, cells checked",
          "[store][reliability]") {
  // SQLite reports its own settings of the connection sdem opened, read-write and read-only.
  const auto path =
      (std::filesystem::temp_directory_path() / ("sdem_defensive_" + std::to_string(::getpid()) + ".db")).string();
  std::filesystem::remove(path);
  for (const auto mode : {sdem::sql::OpenMode::read_write, sdem::sql::OpenMode::read_only}) {
    if (mode == sdem::sql::OpenMode::read_write) {
      sdem::sql::Database create(path);
      create.exec("CREATE TABLE t (x INTEGER)");
    }
    sdem::sql::Database db(path, mode);
    int defensive = -1;
    sqlite3_db_config(db.handle(), SQLITE_DBCONFIG_DEFENSIVE, -1, &defensive);
    CHECK(defensive == 1);
    sdem::sql::Statement trusted(db, "PRAGMA trusted_schema");
    REQUIRE(trusted.step());
    CHECK(trusted.column_int(0) == 0);
    sdem::sql::Statement cells(db, "PRAGMA cell_size_check");
    REQUIRE(cells.step());
    CHECK(cells.column_int(0) == 1);
  }
}
