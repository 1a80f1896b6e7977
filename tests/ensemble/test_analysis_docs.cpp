// docs/ANALYSIS.md's examples run as they stand (issue 36, item 5): each Python block marked
// `<!-- example: NAME -->` is run by Debian's python3 in a directory holding the databases and
// exports the page's commands make, from smaller copies of its studies. A block whose packages are
// absent is skipped (CTest shows it as skipped), never passed.
#include "tests/cli_support.hpp"

#include <nlohmann/json.hpp>

#include <catch2/catch.hpp>

#include <fstream>
#include <regex>
#include <sstream>
#include <string>

using namespace sdem;
using nlohmann::json;

namespace {

std::string example(const std::string& name) {
  std::ifstream in(SDEM_SOURCE_DIR "/docs/ANALYSIS.md");
  std::stringstream s;
  s << in.rdbuf();
  const std::string text = s.str();
  const std::string marker = "<!-- example: " + name + " -->\n```python\n";
  const auto start = text.find(marker);
  REQUIRE(start != std::string::npos);
  const auto body = start + marker.size();
  const auto end = text.find("```", body);
  REQUIRE(end != std::string::npos);
  return text.substr(body, end - body);
}

bool have(const std::string& modules) {
  return test::run_shell("/usr/bin/python3 -c 'import " + modules + "' 2>/dev/null").code == 0;
}

json read_json(const std::string& path) {
  std::ifstream in(path);
  return json::parse(in);
}

// The page's `sdem run` and `sdem export` into dir: quick.db / quick.csv (studies/quick.json at 100
// spheres) or design.db / design.csv (the tiny test study over the Sobol' design of
// studies/calibration-sobol.json, 16 points x 2 realisations).
void make_inputs(const std::string& dir, bool design) {
  json doc;
  if (design) {
    doc = read_json(SDEM_TEST_DATA "/studies/tiny.json");
    doc.erase("sweep");
    doc["contact"]["mu"] = 10;
    doc["design"] = read_json(SDEM_SOURCE_DIR "/studies/calibration-sobol.json").at("design");
  } else {
    doc = read_json(SDEM_SOURCE_DIR "/studies/quick.json");
    doc["particles"]["count"] = 100;
    doc["realisations"] = 3;
  }
  doc.erase("database");
  const std::string name = design ? "design" : "quick";
  std::ofstream(dir + "/" + name + ".json") << doc.dump(2);
  REQUIRE(test::run_sdem("run " + dir + "/" + name + ".json --db " + dir + "/" + name + ".db --quiet").code == 0);
  const std::string at = design ? "" : " --at 0.02 --at 0.05";
  REQUIRE(
      test::run_shell(SDEM_BINARY " export --db " + dir + "/" + name + ".db" + at + " > " + dir + "/" + name + ".csv")
          .code == 0);
}

void run_example(const std::string& name, const std::string& modules, bool design) {
  if (!have(modules)) {
    test::skip("the example " + name + " of docs/ANALYSIS.md: python3 lacks " + modules +
               " (scripts/install-deps --analysis installs them)");
    return;
  }
  const std::string dir = test::scratch_dir("analysis", name);
  make_inputs(dir, design);
  std::ofstream(dir + "/example.py") << example(name);
  const test::CliResult r = test::run_shell("cd " + dir + " && SDEM=" SDEM_BINARY " /usr/bin/python3 example.py 2>&1");
  INFO(r.out);
  CHECK(r.code == 0);
}

}  // namespace

TEST_CASE("docs/ANALYSIS.md: a trend table with pandas equals sdem trend", "[docs][analysis][slow]") {
  run_example("trend-table", "pandas, scipy", false);
}

TEST_CASE("docs/ANALYSIS.md: a pivot of the case shares from the views", "[docs][analysis][slow]") {
  run_example("share-pivot", "pandas", false);
}

TEST_CASE("docs/ANALYSIS.md: OpenTURNS metamodel and Sobol' indices on a design's export", "[docs][analysis][slow]") {
  run_example("openturns-sobol", "openturns, pandas", true);
}
