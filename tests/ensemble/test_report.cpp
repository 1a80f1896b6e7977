// `sdem report`: the page's numbers against SQL computed here (the summary's means, the paired
// differences), one figure per recorded quantity in the database, nothing external, whole or
// nothing on bad input; and, where a headless Chromium is installed (scripts/install-deps
// --report), the smoke study's page opened in the browser: its DOM has the tables and drawn
// plots, it loads no resource, logs nothing to the console, and a screenshot is taken.
#include "ensemble/report/report.hpp"
#include "ensemble/store/store.hpp"

#include "tests/cli_support.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
// GCC 12 at -O1 with the sanitizers warns -Wmaybe-uninitialized inside libstdc++'s <regex> (its
// NFA states' std::function members, a false positive): silenced for that header alone.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <regex>
#pragma GCC diagnostic pop
#include <sstream>
#include <string>
#include <vector>

using namespace sdem;
namespace fs = std::filesystem;

namespace {

const std::string kTinyReport = std::string(SDEM_TEST_DATA "/studies/tiny.json");
const std::string kSmokeReport = std::string(SDEM_SOURCE_DIR "/studies/smoke.json");

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("sdem_report_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::size_t count_of(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + what.size())) ++n;
  return n;
}

double sql_number(const std::string& db, const std::string& query) {
  auto h = open_results(db);
  sql::Statement q(*h, query);
  REQUIRE(q.step());
  return q.column_double(0);
}

// The cell after the row header `name` in the table whose opening tag contains `table_attr`.
std::vector<std::string> row_cells(const std::string& html, const std::string& table_attr, const std::string& name) {
  const auto t = html.find(table_attr);
  REQUIRE(t != std::string::npos);
  const auto end = html.find("</table>", t);
  const std::string table = html.substr(t, end - t);
  const auto r = table.find("<tr><td>" + name + "</td>");
  REQUIRE(r != std::string::npos);
  const std::string row = table.substr(r, table.find("</tr>", r) - r);
  std::vector<std::string> cells;
  const std::regex cell("<td>(.*?)</td>");
  for (auto it = std::sregex_iterator(row.begin(), row.end(), cell); it != std::sregex_iterator(); ++it)
    cells.push_back((*it)[1]);
  return cells;
}

std::string g6(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// A program on PATH, or "".
std::string find_program(const std::vector<std::string>& names) {
  const char* path = std::getenv("PATH");
  if (!path) return "";
  for (const std::string& n : names) {
    std::stringstream dirs(path);
    for (std::string d; std::getline(dirs, d, ':');) {
      const fs::path p = fs::path(d) / n;
      if (fs::exists(p) && ::access(p.c_str(), X_OK) == 0) return p.string();
    }
  }
  return "";
}

// Runs a shell command; its stdout and stderr.
std::string shell(const std::string& command) { return test::run_shell(command + " 2>&1").out; }

// The page under test inside a same-origin frame; the script reports what the browser built and
// laid out (file access between local files is allowed by the flag the test passes).
const char* kProbe = R"HTML(<!DOCTYPE html>
<html><body><iframe id="f" src="report.html" style="width:1200px;height:900px"></iframe><pre id="out">pending</pre>
<script>
document.getElementById('f').addEventListener('load', function () {
  const d = this.contentDocument, w = this.contentWindow;
  const svgs = Array.from(d.querySelectorAll('figure.plot svg'));
  const drawn = svgs.filter(s => { const b = s.getBoundingClientRect(); return b.width > 300 && b.height > 150; });
  const r = {tables: d.querySelectorAll('table').length, summary: d.querySelectorAll('table.summary').length,
    runs: d.querySelectorAll('table.runs tbody tr').length,
    figures: d.querySelectorAll('figure.plot').length, svgs: svgs.length, drawn: drawn.length,
    curves: d.querySelectorAll('figure.plot svg path').length,
    sections: Array.from(d.querySelectorAll('section')).map(s => s.id),
    scripts: d.querySelectorAll('script').length,
    resources: w.performance.getEntriesByType('resource').map(e => e.name)};
  document.getElementById('out').textContent = 'RESULT ' + JSON.stringify(r) + ' END';
});
</script></body></html>
)HTML";

}  // namespace

TEST_CASE("Report helpers: HTML escaping, and gnuplot's SVG made fit to sit inline", "[report]") {
  CHECK(html_escape("a<b>&\"c'") == "a&lt;b&gt;&amp;&quot;c&#39;");
  const std::string svg =
      "<?xml version=\"1.0\"?>\n<svg viewBox='0 0 10 10'>\n<title>Gnuplot</title>\n<defs><path id='gpPt0' d='M0,0'/>"
      "<use xlink:href='#gpPt0' id=\"gpPt1\"/></defs><g id=\"gnuplot_canvas\" clip-path=\"url(#clip1)\"></g></svg>\n";
  CHECK(inline_svg(svg, "p7_", "a <title>") ==
        "<svg viewBox='0 0 10 10'>\n<title>a &lt;title&gt;</title>\n<defs><path id='p7_gpPt0' d='M0,0'/>"
        "<use xlink:href='#p7_gpPt0' id=\"p7_gpPt1\"/></defs><g id=\"p7_gnuplot_canvas\" "
        "clip-path=\"url(#p7_clip1)\"></g></svg>\n");
  CHECK_THROWS_WITH(inline_svg("no svg here", "p_", "t"), Catch::Contains("no SVG"));
}

TEST_CASE("sdem report: the summary's and the paired differences' numbers, a figure per recorded quantity",
          "[report][ensemble]") {
  const fs::path dir = fresh_dir("tiny");
  const std::string db = (dir / "tiny.db").string(), page = (dir / "tiny.html").string();
  REQUIRE(test::run_sdem("run " + kTinyReport + " --db " + db + " --quiet").code == 0);
  const test::CliResult r = test::run_sdem("report --db " + db + " --out " + page);
  INFO(r.out);
  REQUIRE(r.code == 0);
  CHECK_THAT(r.out, Catch::Contains("report: " + page));
  const std::string html = read_text(page);
  CHECK_FALSE(fs::exists(page + ".part"));

  // Self-contained: no script, nothing loaded from elsewhere.
  CHECK(count_of(html, "<script") == 0);
  CHECK(count_of(html, " src=") == 0);
  CHECK(count_of(html, "<link") == 0);
  CHECK(count_of(html, "<?xml") == 0);  // the SVGs' prologues are gone

  // One band figure per quantity the database records, one case-share figure per case (the law
  // is rough-gw), the two histograms.
  const int quantities = static_cast<int>(sql_number(db, "SELECT COUNT(DISTINCT quantity) FROM records"));
  const int cases = static_cast<int>(sql_number(db, "SELECT COUNT(*) FROM cases"));
  CHECK(count_of(html, "<figure class=\"plot\"") == static_cast<std::size_t>(quantities + cases + 2));
  // And a trend figure per scalar the database has against the one swept parameter.
  const int scalars = static_cast<int>(sql_number(db, "SELECT COUNT(DISTINCT name) FROM scalars"));
  CHECK(count_of(html, "<figure class=\"plot trend\"") == static_cast<std::size_t>(scalars));
  CHECK(count_of(html, "<svg") == count_of(html, "<figure class=\"plot"));
  CHECK(count_of(html, "data-quantity=\"porosity\"") == 1);
  for (const char* section : {"study", "provenance", "summary", "bands", "shares", "histograms", "trends"})
    CHECK(count_of(html, std::string("<section id=\"") + section + "\"") == 1);

  // The summary, one table with the cases as columns: the mean of a scalar over its replicates, by
  // SQL, and beside case 1 its paired difference against case 0, replicate by replicate, by SQL.
  CHECK(count_of(html, "<table class=\"summary\"") == 1);
  const auto cells = row_cells(html, "class=\"summary\"", "porosity_initial <span class=\"muted\">[-]</span>");
  REQUIRE(cells.size() == static_cast<std::size_t>(1 + cases + (cases - 1)));
  for (int c = 0; c < cases; ++c) {
    const double mean = sql_number(
        db, "SELECT AVG(value) FROM scalars WHERE name = 'porosity_initial' AND case_index = " + std::to_string(c));
    CHECK_THAT(cells[c == 0 ? 1 : 2 * c], Catch::StartsWith(g6(mean) + " ["));
  }
  const double diff = sql_number(db,
                                 "SELECT AVG(b.value - a.value) FROM scalars a JOIN scalars b ON a.replicate = "
                                 "b.replicate AND a.name = b.name WHERE a.name = 'final_porosity' AND a.case_index = 0 "
                                 "AND b.case_index = 1");
  const auto paired = row_cells(html, "class=\"summary\"", "final_porosity <span class=\"muted\">[-]</span>");
  REQUIRE(paired.size() == cells.size());
  CHECK_THAT(paired[3], Catch::Contains(g6(diff) + " ["));
  // Stresses in the unit their values call for (the tiny study reaches ~1e5 Pa: kPa), cases by name.
  const double stress = sql_number(db, "SELECT MAX(ABS(value)) FROM scalars WHERE name = 'final_axial_stress'");
  const std::string unit = stress >= 1e9 ? "GPa" : stress >= 1e6 ? "MPa" : stress >= 1e3 ? "kPa" : "Pa";
  CHECK_THAT(html, Catch::Contains("final_axial_stress <span class=\"muted\">[" + unit + "]</span>"));
  CHECK_THAT(html, Catch::Contains("axial_stress [" + unit));
  CHECK_THAT(html, Catch::Contains("sigma_r = 0.005"));
  // No case named by its JSON but in the study's table of cases, which gives it exactly.
  CHECK(count_of(html, "{&quot;/roughness/relative&quot;") == static_cast<std::size_t>(cases));
  // The trend of the case shares (Table 4): one row per case, every interval inside [0, 1].
  const auto start = html.find("<table class=\"trend-shares\"");
  REQUIRE(start != std::string::npos);
  const std::string shares = html.substr(start, html.find("</table>", start) - start);
  CHECK(count_of(shares, "<tr>") == static_cast<std::size_t>(cases + 1));
  int intervals = 0;
  for (std::size_t at = shares.find('['); at != std::string::npos; at = shares.find('[', at + 1)) {
    const double lo = std::stod(shares.substr(at + 1));
    const double hi = std::stod(shares.substr(shares.find(", ", at) + 2));
    INFO(shares.substr(at, 40));
    CHECK(lo >= 0.0);
    CHECK(hi <= 1.0);
    ++intervals;
  }
  CHECK(intervals > 0);
  // The study's labels name the cases; they are not part of its identity (no realisation runs).
  {
    std::ifstream in(kTinyReport);
    nlohmann::json doc = nlohmann::json::parse(in);
    doc["labels"] = {{"/roughness/relative", {{"0", "smooth"}, {"0.005", "rough"}}}};
    std::ofstream((dir / "labelled.json").string()) << doc.dump(2);
  }
  const test::CliResult relabel = test::run_sdem("run " + (dir / "labelled.json").string() + " --db " + db);
  INFO(relabel.out);
  REQUIRE(relabel.code == 0);
  CHECK_THAT(relabel.out, Catch::Contains("labels edited"));
  const std::string labelled = (dir / "labelled.html").string();
  REQUIRE(test::run_sdem("report --db " + db + " --out " + labelled).code == 0);
  const std::string lh = read_text(labelled);
  CHECK(count_of(lh, "smooth") >= 3);  // the case list, the summary's column, the legends
  CHECK(count_of(lh, "sigma_r = 0.005") == 0);
  // Provenance: the run that wrote it.
  CHECK(count_of(html, "<table class=\"runs\"") == 1);
  CHECK_THAT(html, Catch::Contains(html_escape(std::string(SDEM_BINARY " run ") + kTinyReport)));

  // --quantity restricts the band plots.
  const std::string one = (dir / "one.html").string();
  REQUIRE(test::run_sdem("report --db " + db + " --out " + one + " --quantity porosity --quantity mean_stress").code ==
          0);
  const std::string h1 = read_text(one);
  CHECK(count_of(h1, "data-quantity=") == 2);
  CHECK(count_of(h1, "data-quantity=\"mean_stress\"") == 1);
}

TEST_CASE("sdem report of a study whose every realisation failed: the reasons, no plots, no empty tables",
          "[report][failure]") {
  const fs::path dir = fresh_dir("failing");
  const std::string study = (dir / "failing.json").string(), db = (dir / "failing.db").string(),
                    page = (dir / "failing.html").string();
  // max_steps 100 cannot bring the cloud to equilibrium: every isotropic stage fails.
  std::ofstream(study) << R"({"name": "failing", "realisations": 2, "material": {"youngs_modulus": 5e8},
      "particles": {"count": 40, "radius": {"mean": 0.005, "relative_sd": 0.1}},
      "stages": [{"type": "isotropic", "pressure": 1e5, "max_steps": 100}],
      "sweep": {"/material/friction": [0.1, 0.3]}})";
  REQUIRE(test::run_sdem("run " + study + " --db " + db + " --quiet").code == 1);
  const test::CliResult r = test::run_sdem("report --db " + db + " --out " + page);
  INFO(r.out);
  REQUIRE(r.code == 0);
  const std::string html = read_text(page);
  CHECK(count_of(html, "<figure") == 0);
  CHECK(count_of(html, "No recorded quantities") == 1);
  CHECK(count_of(html, "<table class=\"summary\"") == 0);
  CHECK(count_of(html, "<table class=\"paired\"") == 0);
  CHECK(count_of(html, "No realisation of any case is done.") == 1);
  // Every failure with its reason, as the database has them.
  const int failed = static_cast<int>(sql_number(db, "SELECT COUNT(*) FROM realisations WHERE status = 'failed'"));
  CHECK(failed == 4);
  CHECK(count_of(html, "isotropic: not in equilibrium after 100 steps") == static_cast<std::size_t>(failed));
  CHECK_THAT(html, Catch::Contains("failures (exit 1)"));  // the run's row
}

TEST_CASE("sdem report refuses bad input with exit 2 and writes nothing", "[report][input]") {
  const fs::path dir = fresh_dir("bad");
  const std::string db = (dir / "tiny.db").string(), page = (dir / "page.html").string();
  REQUIRE(test::run_sdem("run " + kTinyReport + " --db " + db + " --quiet").code == 0);
  test::expect_bad_input("report --db " + db + " --out " + page + " --quantity porosityy", "porosityy");
  test::expect_bad_input("report --db " + (dir / "missing.db").string() + " --out " + page, "no such database");
  test::expect_bad_input("report --db " + db + " --out " + (dir / "no" / "page.html").string(), "does not exist");
  test::expect_bad_input("report --db " + db + " --out " + page + " --level 1.5", "--level");
  test::expect_bad_input("report --db " + db + " --out " + page + " --kind widest", "--kind");
  CHECK_FALSE(fs::exists(page));
  CHECK_FALSE(fs::exists(page + ".part"));
}

TEST_CASE("The smoke study's report in a headless browser: tables, drawn plots, no console error, a screenshot",
          "[report][browser][slow]") {
  const std::string browser = find_program({"chromium-headless-shell", "chromium", "chromium-browser"});
  if (browser.empty()) {
    test::skip(
        "no headless Chromium on PATH: the browser check is skipped (scripts/install-deps --report installs "
        "Debian's chromium-headless-shell)");
    return;
  }
  const fs::path dir = fresh_dir("browser");
  const std::string db = (dir / "smoke.db").string(), page = (dir / "report.html").string();
  REQUIRE(test::run_sdem("run " + kSmokeReport + " --db " + db + " --threads 2 --quiet").code == 0);
  REQUIRE(test::run_sdem("report --db " + db + " --out " + page).code == 0);
  std::ofstream(dir / "probe.html") << kProbe;
  // Headless, no GPU, no sandbox (CI runs as root); the crash reporter and first-run UI off.
  const std::string flags =
      " --headless --no-sandbox --disable-gpu --no-first-run --disable-breakpad "
      "--user-data-dir=" +
      (dir / "profile").string() + " --enable-logging=stderr --v=0 ";

  // The DOM the browser built and laid out.
  const std::string probe = shell(browser + flags +
                                  "--allow-file-access-from-files --virtual-time-budget=20000 "
                                  "--dump-dom 'file://" +
                                  (dir / "probe.html").string() + "'");
  const auto a = probe.find("RESULT "), b = probe.find(" END");
  INFO(probe);
  REQUIRE(a != std::string::npos);
  REQUIRE(b != std::string::npos);
  const nlohmann::json dom = nlohmann::json::parse(probe.substr(a + 7, b - a - 7));
  INFO(dom.dump());
  const int cases = static_cast<int>(sql_number(db, "SELECT COUNT(*) FROM cases"));
  const int quantities = static_cast<int>(sql_number(db, "SELECT COUNT(DISTINCT quantity) FROM records"));
  const int summary_tables = cases <= 4 ? 1 : 1 + (cases - 4 + 2) / 3;  // 4 cases per table, the first in each
  CHECK(dom.at("summary").get<int>() == summary_tables);
  CHECK(dom.at("runs").get<int>() == 1);
  CHECK(dom.at("figures").get<int>() >= quantities);
  CHECK(dom.at("svgs") == dom.at("figures"));
  CHECK(dom.at("drawn") == dom.at("figures"));           // every plot has a laid-out size
  CHECK(dom.at("curves").get<int>() > 10 * quantities);  // and lines in it
  CHECK(dom.at("scripts").get<int>() == 0);
  CHECK(dom.at("resources").empty());  // nothing fetched: no network, no other file
  for (const char* s : {"study", "provenance", "summary", "bands"})
    CHECK(std::find(dom.at("sections").begin(), dom.at("sections").end(), s) != dom.at("sections").end());

  // The page alone: no console message at all (it has no script; a parse or load problem would
  // log one). The same check on a page that logs an error proves the check sees errors.
  const std::string alone = shell(browser + flags + "--dump-dom 'file://" + page + "'");
  CHECK(count_of(alone, "CONSOLE") == 0);
  CHECK(count_of(alone, "<table class=\"summary\"") == static_cast<std::size_t>(summary_tables));
  std::ofstream(dir / "bad.html")
      << "<!DOCTYPE html><html><body><script>console.error('marker');</script></body></html>";
  const std::string bad = shell(browser + flags + "--dump-dom 'file://" + (dir / "bad.html").string() + "'");
  CHECK(count_of(bad, "CONSOLE") == 1);

  // A screenshot of the top of the page.
  const fs::path shot = fs::temp_directory_path() / ("sdem_report_smoke_" + std::to_string(::getpid()) + ".png");
  fs::remove(shot);
  shell(browser + flags + "--window-size=1200,2400 --screenshot=" + shot.string() + " 'file://" + page + "'");
  REQUIRE(fs::exists(shot));
  CHECK(read_text(shot).substr(1, 3) == "PNG");
  CHECK(fs::file_size(shot) > 20000);  // a blank page's screenshot is a few kB
  std::printf("sdem report test: screenshot of the smoke study's report: %s\n", shot.c_str());
}
