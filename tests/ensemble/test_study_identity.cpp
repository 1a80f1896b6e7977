// A study's identity is the byte text of its stored normalised study (the `study.spec` column)
// and of its cases' parameters (`cases.parameters`): a resume compares them, so a refactoring of
// the reader that changed one byte would turn every user's database into "a different study".
// The golden copies in tests/data/golden/normalised/ were written from the reader of an earlier
// commit (tests/data/golden/README.md); this test holds today's reader to them byte for byte,
// for every shipped study and every test study. SDEM_RECORD_GOLDEN=1 rewrites them (only for a
// change of a study file itself, or a deliberate change of the normalised form: say why).
//
// A database written by an earlier main (tests/data/fixtures/, with the study it was run from)
// reads in every command, and resumes as finished; after a change of the physics identity the
// resume refuses it with the physics message.
#include "engine/core/physics_version.hpp"
#include "ensemble/store/store.hpp"
#include "ensemble/study/reader.hpp"
#include "tests/cli_support.hpp"

#include <sqlite3.h>
#include <unistd.h>
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

using namespace sdem;

namespace {

namespace fs = std::filesystem;

// The stored text of a study: its normalised spec, then each case's parameters, a line each.
std::string identity_text(const fs::path& study) {
  std::vector<StudyCase> cases;
  const StudySpec spec = read_study_file(study.string(), &cases);
  std::string out = to_json(spec).dump() + "\n";
  for (const StudyCase& c : cases) out += c.parameters.dump() + "\n";
  return out;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Every study the goldens cover: the shipped ones and the test studies.
std::vector<fs::path> studies_with_goldens() {
  std::vector<fs::path> out;
  for (const fs::path& dir : {fs::path(SDEM_SOURCE_DIR "/studies"), fs::path(SDEM_TEST_DATA "/studies")})
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().extension() == ".json") out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

// tests/data/golden/normalised/studies-NAME.txt (studies/NAME.json), test-NAME.txt (a test study).
fs::path golden_of(const fs::path& study) {
  const bool shipped = study.parent_path() == fs::path(SDEM_SOURCE_DIR "/studies");
  return fs::path(SDEM_TEST_DATA "/golden/normalised") /
         ((shipped ? "studies-" : "test-") + study.stem().string() + ".txt");
}

std::string temp_copy(const fs::path& from, const std::string& name) {
  const fs::path to = fs::temp_directory_path() / ("sdem_identity_" + std::to_string(::getpid()) + "_" + name);
  for (const char* s : {"", "-wal", "-shm", ".lock"}) fs::remove(to.string() + s);
  fs::copy_file(from, to);
  fs::permissions(to, fs::perms::owner_read | fs::perms::owner_write, fs::perm_options::add);
  return to.string();
}

}  // namespace

TEST_CASE("Every shipped and test study keeps its stored normalised text to the byte", "[study][golden]") {
  const std::vector<fs::path> studies = studies_with_goldens();
  REQUIRE(studies.size() >= 12);
  int compared = 0;
  for (const fs::path& study : studies) {
    const std::string text = identity_text(study);
    const fs::path golden = golden_of(study);
    if (std::getenv("SDEM_RECORD_GOLDEN")) {
      fs::create_directories(golden.parent_path());
      std::ofstream(golden, std::ios::binary) << text;
    }
    INFO(study.string() << " against " << golden.string());
    REQUIRE(fs::exists(golden));
    CHECK(text == slurp(golden));
    ++compared;
  }
  CHECK(compared == static_cast<int>(studies.size()));
  // No golden is left without its study (a renamed study would otherwise keep a stale copy).
  int goldens = 0;
  for (const auto& e : fs::directory_iterator(SDEM_TEST_DATA "/golden/normalised"))
    goldens += e.path().extension() == ".txt";
  CHECK(goldens == compared);
}

TEST_CASE("A database written by an earlier main reads in every command and resumes as finished",
          "[store][golden][cli]") {
  const fs::path fixture = SDEM_TEST_DATA "/fixtures/smoke-main.sqlite";
  const fs::path study = SDEM_TEST_DATA "/fixtures/smoke-main.json";
  const std::string db = temp_copy(fixture, "smoke.sqlite");
  for (const std::string& command :
       {"summary --db " + db, "summary --db " + db + " --format json", "bands --db " + db + " --quantity porosity",
        "bands --db " + db + " --quantity case_III_share --kind simultaneous --format json",
        "compare --db " + db + " --quantity porosity_initial --case 0 --case 1",
        "plan --db " + db + " --quantity porosity_initial --relative-half-width 0.01",
        "report --db " + db + " --out " + db + ".html",
        "plot --db " + db + " --quantity porosity --out " + db + ".png"}) {
    const test::CliResult r = test::run_sdem(command);
    INFO(command << "\n" << r.out);
    CHECK(r.code == 0);
  }
  // Merged into a new database, it gives its 6 realisations, once, and a run of its study finds
  // it finished, while the fixture has this build's physics identity; once the physics has
  // changed on purpose, both are refused, naming the identities (the results would mix).
  const int physics = [&] {
    auto h = open_results(db);
    sql::Statement q(*h, "SELECT physics FROM study");
    REQUIRE(q.step());
    return static_cast<int>(q.column_int(0));
  }();
  const std::string merged = db + ".merged";
  for (const char* suffix : {"", "-wal", "-shm", ".lock"}) fs::remove(merged + suffix);
  const test::CliResult m = test::run_sdem("merge " + merged + " " + db);
  const test::CliResult run = test::run_sdem("run " + study.string() + " --db " + db);
  INFO(m.out << "\n" << run.out);
  if (physics == kPhysicsVersion) {
    CHECK(m.code == 0);
    CHECK(m.out.find("6 realisation(s) added, 0 already there") != std::string::npos);
    CHECK(run.code == 0);
    CHECK(run.out.find("0 to run") != std::string::npos);
  } else {
    const std::string identities =
        "physics identity " + std::to_string(physics) + ", this build has " + std::to_string(kPhysicsVersion);
    CHECK(m.code == 2);
    CHECK(m.out.find(identities) != std::string::npos);
    CHECK(run.code == 2);
    CHECK(run.out.find(identities) != std::string::npos);
  }
}

TEST_CASE("A database of another physics identity is refused by a resume with the physics message",
          "[store][golden][cli]") {
  const std::string db = temp_copy(SDEM_TEST_DATA "/fixtures/smoke-main.sqlite", "smoke-physics.sqlite");
  sqlite3* h = nullptr;
  REQUIRE(sqlite3_open(db.c_str(), &h) == SQLITE_OK);
  const std::string bump = "UPDATE study SET physics = " + std::to_string(kPhysicsVersion - 1);
  REQUIRE(sqlite3_exec(h, bump.c_str(), nullptr, nullptr, nullptr) == SQLITE_OK);
  sqlite3_close(h);
  const test::CliResult r =
      test::run_sdem("run " + std::string(SDEM_TEST_DATA "/fixtures/smoke-main.json") + " --db " + db + " --quiet");
  INFO(r.out);
  CHECK(r.code == 2);
  CHECK(r.out.find("physics") != std::string::npos);
  // The bands of the old results still read: only a resume is refused.
  CHECK(test::run_sdem("summary --db " + db).code == 0);
}
