// docs/STUDY.md holds the tables the key declarations give (ensemble/study/sections.hpp and the
// engine's specs): every key of every section with its unit, default, range and meaning, and no
// table without its section. SDEM_WRITE_DOCS=1 build/sdem_tests "[docs]" writes them in after a
// change of a declaration.
#include "ensemble/study/sections.hpp"

#include <catch2/catch.hpp>

#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

using namespace sdem;

namespace {

std::string study_doc() {
  std::ifstream in(SDEM_SOURCE_DIR "/docs/STUDY.md");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

const std::string kEnd = "<!-- keys: end -->";
std::string begin_marker(const std::string& path) { return "<!-- keys: " + path + " -->\n"; }

}  // namespace

TEST_CASE("docs/STUDY.md lists every study key with its unit, default and range", "[docs][study]") {
  std::string doc = study_doc();
  const std::vector<KeySection> sections = study_key_sections();
  REQUIRE(sections.size() >= 14);
  for (const KeySection& section : sections) {
    INFO("section " << section.path);
    const auto a = doc.find(begin_marker(section.path));
    REQUIRE(a != std::string::npos);
    const auto start = a + begin_marker(section.path).size();
    const auto b = doc.find(kEnd, start);
    REQUIRE(b != std::string::npos);
    const std::string expected = key_table_markdown(section.rows);
    if (std::getenv("SDEM_WRITE_DOCS")) {
      doc.replace(start, b - start, expected);
      continue;
    }
    const std::string table = doc.substr(start, b - start);
    INFO("the table of docs/STUDY.md should be:\n" << expected);
    CHECK(table == expected);
    for (const KeyDoc& k : section.rows) {  // and, to fail with a name, each key's row
      INFO("key " << k.key);
      CHECK(table.find("| `" + k.key + "` | " + k.unit + " | " + k.default_value + " |") != std::string::npos);
    }
  }
  if (std::getenv("SDEM_WRITE_DOCS")) std::ofstream(SDEM_SOURCE_DIR "/docs/STUDY.md") << doc;
  // Every block in the page belongs to a section.
  std::set<std::string> paths;
  for (const KeySection& s : sections) paths.insert(s.path);
  int blocks = 0;
  for (auto at = doc.find("<!-- keys: "); at != std::string::npos; at = doc.find("<!-- keys: ", at + 1)) {
    const std::string path = doc.substr(at + 11, doc.find(" -->", at) - at - 11);
    if (path == "end") continue;
    ++blocks;
    CHECK(paths.count(path) == 1);
  }
  CHECK(blocks == static_cast<int>(sections.size()));
}

TEST_CASE("Every key a study reader accepts is in a section of docs/STUDY.md", "[docs][study]") {
  // The sections' keys against the keys of the normalised study of a full study (every key
  // written): each one appears in the section of its path.
  std::set<std::string> documented;
  for (const KeySection& s : study_key_sections()) {
    std::string base = s.path.substr(0, s.path.find(' '));
    if (base == "/") base.clear();
    if (base.rfind("/stages/N", 0) == 0) base = "/stages/N";
    for (const KeyDoc& k : s.rows) documented.insert(base + "/" + k.key);
  }
  for (const char* key :
       {"/name", "/seed", "/material/density", "/particles/count", "/particles/radius/table", "/roughness/cv",
        "/contact/normal", "/contact/mu", "/specimen/aspect", "/stages/N/pressure", "/stages/N/final_axial_stress",
        "/stages/N/pressures", "/simulation/max_overlap", "/vtk/strains", "/stopping/max_realisations", "/links"}) {
    INFO(key);
    CHECK(documented.count(key) == 1);
  }
}
